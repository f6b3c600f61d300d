#include "scene/gltf_accessors.h"

#include <algorithm>
#include <bit>

#include "core/error.h"

namespace vktex::gltf_read {
namespace {

uint32_t loadLE16(const unsigned char* p) { return uint32_t{p[0]} | uint32_t{p[1]} << 8; }
uint32_t loadLE32(const unsigned char* p) {
    return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}

size_t componentBytes(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
        default: return 0;
    }
}

int elementComponents(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return 1;
        case TINYGLTF_TYPE_VEC2: return 2;
        case TINYGLTF_TYPE_VEC3: return 3;
        case TINYGLTF_TYPE_VEC4: return 4;
        default: return 0;
    }
}

}  // namespace

std::string oneLine(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    std::replace_if(s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    return s;
}

ByteRange checkedBufferView(const tinygltf::Model& model, int view, const std::string& where) {
    if (view < 0 || static_cast<size_t>(view) >= model.bufferViews.size())
        throw Error(cat(where, "bufferView ", view, " does not exist (", model.bufferViews.size(), " bufferViews)"));
    const tinygltf::BufferView& v = model.bufferViews[static_cast<size_t>(view)];
    if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= model.buffers.size())
        throw Error(cat(where, "bufferView ", view, " names buffer ", v.buffer, ", which does not exist (",
                        model.buffers.size(), " buffers)"));
    const std::vector<unsigned char>& buffer = model.buffers[static_cast<size_t>(v.buffer)].data;
    if (v.byteOffset > buffer.size() || v.byteLength > buffer.size() - v.byteOffset)
        throw Error(cat(where, "bufferView ", view, " (offset ", v.byteOffset, ", length ", v.byteLength,
                        ") exceeds buffer ", v.buffer, " (", buffer.size(), " bytes)"));
    return {buffer.data() + v.byteOffset, v.byteLength};
}

AccessorReader::AccessorReader(const tinygltf::Model& model, int index, const std::string& where,
                               const std::string& role) {
    where_ = cat(where, role, " accessor ", index, ": ");
    if (index < 0 || static_cast<size_t>(index) >= model.accessors.size())
        throw Error(cat(where_, "does not exist (", model.accessors.size(), " accessors)"));
    const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(index)];
    if (a.sparse.isSparse) throw Error(cat(where_, "sparse accessors are not supported"));
    if (a.bufferView < 0) throw Error(cat(where_, "accessors without a bufferView are not supported"));
    componentType_ = a.componentType;
    components_ = elementComponents(a.type);
    componentBytes_ = componentBytes(a.componentType);
    normalized_ = a.normalized;
    if (componentBytes_ == 0) throw Error(cat(where_, "unknown componentType ", a.componentType));
    if (components_ == 0) throw Error(cat(where_, "expected a SCALAR or VEC2..VEC4 type, got type ", a.type));
    const ByteRange view = checkedBufferView(model, a.bufferView, where_);
    const size_t elementBytes = componentBytes_ * static_cast<size_t>(components_);
    const size_t byteStride = model.bufferViews[static_cast<size_t>(a.bufferView)].byteStride;
    stride_ = byteStride != 0 ? byteStride : elementBytes;
    count_ = a.count;
    if (stride_ < elementBytes)
        throw Error(cat(where_, "byteStride ", stride_, " is smaller than an element (", elementBytes, " bytes)"));
    if (count_ == 0) return;
    // The last element must end inside the view: offset + stride * (count - 1) + size.
    const bool fits = a.byteOffset <= view.size && elementBytes <= view.size - a.byteOffset &&
                      count_ - 1 <= (view.size - a.byteOffset - elementBytes) / stride_;
    if (!fits)
        throw Error(cat(where_, "offset ", a.byteOffset, " + ", count_, " elements of stride ", stride_,
                        " exceed bufferView ", a.bufferView, " (", view.size, " bytes)"));
    first_ = view.data + a.byteOffset;
}

double AccessorReader::get(size_t i, int c) const {
    const unsigned char* p = first_ + i * stride_ + static_cast<size_t>(c) * componentBytes_;
    // Normalized integers: glTF 2.0 3.11, signed ones clamped at -1.
    switch (componentType_) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return double(std::bit_cast<float>(loadLE32(p)));
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized_ ? p[0] / 255.0 : double(p[0]);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return normalized_ ? loadLE16(p) / 65535.0 : double(loadLE16(p));
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return double(loadLE32(p));
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const auto v = static_cast<int8_t>(p[0]);
            return normalized_ ? std::max(v / 127.0, -1.0) : double(v);
        }
        default: {  // SHORT, the only type left after construction
            const auto v = static_cast<int16_t>(loadLE16(p));
            return normalized_ ? std::max(v / 32767.0, -1.0) : double(v);
        }
    }
}

uint32_t AccessorReader::index(size_t i) const {
    const unsigned char* p = first_ + i * stride_;
    return componentBytes_ == 1 ? p[0] : componentBytes_ == 2 ? loadLE16(p) : loadLE32(p);
}

}  // namespace vktex::gltf_read
