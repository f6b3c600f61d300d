// glTF 2.0 reader (.gltf with external or embedded buffers, and .glb), through
// tinygltf. Debian ships tinygltf as a shared library that already contains the
// implementation, so the header is included without TINYGLTF_IMPLEMENTATION.
//
// The mesh is the default scene flattened: every mesh instanced by a node gets
// that node's world transform (composed in double down the hierarchy). tinygltf
// parses the JSON; the accessor/bufferView/buffer ranges it leaves to the user
// are all checked here before any byte is read.
#include <bit>
#include <cctype>
#include <cstring>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>
#include <tiny_gltf.h>

#include "core/error.h"
#include "core/log.h"
#include "scene/gltf_nodes.h"
#include "scene/mesh_readers.h"

namespace vktex::detail {
namespace {

// Geometry only: images are neither needed nor decoded.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
    return true;
}

// tinygltf messages are newline-separated lines; one log/error line reads better.
std::string oneLine(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    for (char& c : s)
        if (c == '\n') c = ' ';
    return s;
}

// glTF binary data is little-endian whatever the host.
uint32_t loadLE32(const unsigned char* p) {
    return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}

// An accessor whose every element is known to lie inside its buffer.
struct CheckedAccessor {
    const unsigned char* first = nullptr;
    size_t stride = 0;
    size_t count = 0;
};

CheckedAccessor checkAccessor(const tinygltf::Model& model, int index, size_t elementBytes,
                              const std::string& where) {
    if (index < 0 || static_cast<size_t>(index) >= model.accessors.size())
        throw Error(cat(where, "accessor ", index, " does not exist (", model.accessors.size(),
                        " accessors)"));
    const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(index)];
    const std::string at = cat(where, "accessor ", index, ": ");
    if (a.sparse.isSparse) throw Error(cat(at, "sparse accessors are not supported"));
    if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model.bufferViews.size())
        throw Error(cat(at, "bufferView ", a.bufferView, " does not exist (",
                        model.bufferViews.size(), " bufferViews)"));
    const tinygltf::BufferView& v = model.bufferViews[static_cast<size_t>(a.bufferView)];
    if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= model.buffers.size())
        throw Error(cat(at, "bufferView ", a.bufferView, " names buffer ", v.buffer,
                        ", which does not exist"));
    const size_t bufferBytes = model.buffers[static_cast<size_t>(v.buffer)].data.size();
    if (v.byteOffset > bufferBytes || v.byteLength > bufferBytes - v.byteOffset)
        throw Error(cat(at, "bufferView ", a.bufferView, " (offset ", v.byteOffset, ", length ",
                        v.byteLength, ") exceeds buffer ", v.buffer, " (", bufferBytes, " bytes)"));
    CheckedAccessor c;
    c.stride = v.byteStride != 0 ? v.byteStride : elementBytes;
    c.count = a.count;
    if (c.stride < elementBytes)
        throw Error(cat(at, "byteStride ", c.stride, " is smaller than an element (",
                        elementBytes, " bytes)"));
    if (c.count == 0) return c;
    // The last element must end inside the view: offset + stride*(count-1) + size.
    const bool fits = a.byteOffset <= v.byteLength && elementBytes <= v.byteLength - a.byteOffset &&
                      c.count - 1 <= (v.byteLength - a.byteOffset - elementBytes) / c.stride;
    if (!fits)
        throw Error(cat(at, "offset ", a.byteOffset, " + ", c.count, " elements of stride ",
                        c.stride, " exceed bufferView ", a.bufferView, " (", v.byteLength,
                        " bytes)"));
    c.first = model.buffers[static_cast<size_t>(v.buffer)].data.data() + v.byteOffset +
              a.byteOffset;
    return c;
}

// One glTF mesh in its own frame: positions and triangles (indices into them,
// kInvalidIndex where the file's index is out of range).
struct MeshGeometry {
    bool decoded = false;
    std::vector<glm::dvec3> positions;
    std::vector<uint32_t> corners;  // 3 per triangle
    size_t skippedPrimitives = 0;
};

void decodePrimitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                     const std::string& where, MeshGeometry& geometry) {
    if (prim.extensions.count("KHR_draco_mesh_compression"))
        throw Error(cat(where, "Draco-compressed primitives are not supported"));
    auto pos = prim.attributes.find("POSITION");
    const bool triangles = prim.mode == TINYGLTF_MODE_TRIANGLES ||
                           prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
                           prim.mode == TINYGLTF_MODE_TRIANGLE_FAN;
    if (pos == prim.attributes.end() || !triangles) {  // points, lines, or nothing to place
        ++geometry.skippedPrimitives;
        return;
    }
    const tinygltf::Accessor* pa = nullptr;
    if (pos->second >= 0 && static_cast<size_t>(pos->second) < model.accessors.size())
        pa = &model.accessors[static_cast<size_t>(pos->second)];
    if (pa && (pa->componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || pa->type != TINYGLTF_TYPE_VEC3))
        throw Error(cat(where, "POSITION accessor ", pos->second, " must be float VEC3"));
    constexpr size_t kPositionBytes = 3 * sizeof(float);
    const CheckedAccessor positions =
        checkAccessor(model, pos->second, kPositionBytes, cat(where, "POSITION "));

    const size_t base = geometry.positions.size();
    for (size_t i = 0; i < positions.count; ++i) {
        const unsigned char* p = positions.first + i * positions.stride;
        const glm::dvec3 xyz(static_cast<double>(std::bit_cast<float>(loadLE32(p))),
                             static_cast<double>(std::bit_cast<float>(loadLE32(p + 4))),
                             static_cast<double>(std::bit_cast<float>(loadLE32(p + 8))));
        if (!isFinite(xyz))
            throw Error(cat(where, "POSITION accessor ", pos->second, ": ",
                            nonFiniteVertexMessage(i, xyz)));
        geometry.positions.push_back(xyz);
    }

    CheckedAccessor indices;
    size_t indexBytes = 0;
    if (prim.indices >= 0) {
        if (static_cast<size_t>(prim.indices) < model.accessors.size()) {
            const tinygltf::Accessor& ia = model.accessors[static_cast<size_t>(prim.indices)];
            indexBytes = ia.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                         : ia.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                         : ia.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                                      : 0;
            if (indexBytes == 0 || ia.type != TINYGLTF_TYPE_SCALAR)
                throw Error(cat(where, "indices accessor ", prim.indices,
                                " must be unsigned byte, short or int SCALAR"));
        }
        indices = checkAccessor(model, prim.indices, indexBytes, cat(where, "indices "));
    }
    const size_t n = prim.indices >= 0 ? indices.count : positions.count;
    auto corner = [&](size_t i) -> uint32_t {
        size_t v = i;
        if (prim.indices >= 0) {
            const unsigned char* p = indices.first + i * indices.stride;
            v = indexBytes == 1 ? p[0] : indexBytes == 2 ? size_t{p[0]} | size_t{p[1]} << 8 : loadLE32(p);
        }
        return v < positions.count ? static_cast<uint32_t>(base + v) : kInvalidIndex;
    };
    auto emit = [&](size_t a, size_t b, size_t c) {
        geometry.corners.insert(geometry.corners.end(), {corner(a), corner(b), corner(c)});
    };
    // Triangle orders as the glTF 2.0 specification defines them (3.7.2.1).
    if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < n; i += 3) emit(i, i + 1, i + 2);
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t i = 0; i + 2 < n; ++i)
            emit(i, i + 1 + i % 2, i + 2 - i % 2);
    } else {
        for (size_t i = 0; i + 2 < n; ++i) emit(i + 1, i + 2, 0);
    }
}

const MeshGeometry& meshGeometry(const tinygltf::Model& model, int meshIndex,
                                 std::vector<MeshGeometry>& cache, const std::string& file) {
    MeshGeometry& g = cache[static_cast<size_t>(meshIndex)];
    if (g.decoded) return g;
    const tinygltf::Mesh& mesh = model.meshes[static_cast<size_t>(meshIndex)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
        decodePrimitive(model, mesh.primitives[p],
                        cat(file, ": mesh ", meshIndex, " primitive ", p, ": "), g);
    g.decoded = true;
    return g;
}

struct Flattener {
    const tinygltf::Model& model;
    const std::string& file;
    const MeshLoadOptions& options;
    PolygonSoup& soup;
    std::vector<MeshGeometry> cache;
    std::vector<bool> visited;

    void visit(int index, const glm::dmat4& parent) {
        if (index < 0 || static_cast<size_t>(index) >= model.nodes.size())
            throw Error(cat(file, ": node ", index, " does not exist (", model.nodes.size(), " nodes)"));
        const size_t i = static_cast<size_t>(index);
        if (visited[i])  // also catches cycles, which would never end
            throw Error(cat(file, ": node ", index, " is reached twice; glTF nodes must form a tree"));
        visited[i] = true;
        const tinygltf::Node& node = model.nodes[i];
        const glm::dmat4 world = parent * gltf_read::nodeTransform(node, i, file);
        if (node.mesh >= 0) {
            if (static_cast<size_t>(node.mesh) >= model.meshes.size())
                throw Error(cat(file, ": node ", index, ": mesh ", node.mesh, " does not exist"));
            instance(meshGeometry(model, node.mesh, cache, file), world, index);
        }
        for (int child : node.children) visit(child, world);
    }

    void instance(const MeshGeometry& g, const glm::dmat4& world, int node) {
        const size_t base = soup.positions.size();
        for (const glm::dvec3& p : g.positions) {
            const glm::dvec3 w(world * glm::dvec4(p, 1.0));
            const glm::dvec3 out = options.gltf_y_up_to_z_up ? gltf_read::yUpToZUp(w) : w;
            if (!isFinite(out))
                throw Error(cat(file, ": node ", node, " transforms a vertex to a non-finite position"));
            soup.positions.push_back(out);
        }
        // A mirroring transform turns the triangles' facing inside out; swapping
        // two corners keeps each face pointing the way the file meant it to.
        const bool mirrored = glm::determinant(glm::dmat3(world)) < 0.0;
        for (size_t t = 0; t + 2 < g.corners.size(); t += 3) {
            const uint32_t c[3] = {g.corners[t], g.corners[t + 1], g.corners[t + 2]};
            auto shift = [&](uint32_t v) {
                return v == kInvalidIndex ? kInvalidIndex : static_cast<uint32_t>(base + v);
            };
            soup.corners.insert(soup.corners.end(),
                                {shift(c[0]), shift(mirrored ? c[2] : c[1]), shift(mirrored ? c[1] : c[2])});
            soup.cornerCounts.push_back(3);
        }
    }
};

}  // namespace

PolygonSoup readGltf(const std::filesystem::path& path, const MeshLoadOptions& options) {
    const std::string file = path.string();
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skipImage, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    std::string ext = path.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, file)
                                  : loader.LoadASCIIFromFile(&model, &err, &warn, file);
    if (!warn.empty()) log::warn(cat(file, ": glTF: ", oneLine(warn)));
    if (!ok) throw Error(cat(file, ": cannot read glTF: ", err.empty() ? "unknown error" : oneLine(err)));

    std::vector<int> roots;
    if (model.defaultScene >= 0 || !model.scenes.empty()) {
        const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
        if (static_cast<size_t>(scene) >= model.scenes.size())
            throw Error(cat(file, ": default scene ", scene, " does not exist"));
        roots = model.scenes[static_cast<size_t>(scene)].nodes;
    } else {  // no scene: every node that is nobody's child
        std::vector<bool> isChild(model.nodes.size(), false);
        for (const tinygltf::Node& n : model.nodes)
            for (int c : n.children)
                if (c >= 0 && static_cast<size_t>(c) < isChild.size()) isChild[static_cast<size_t>(c)] = true;
        for (size_t i = 0; i < model.nodes.size(); ++i)
            if (!isChild[i]) roots.push_back(static_cast<int>(i));
    }

    PolygonSoup soup;
    Flattener f{model, file, options, soup, std::vector<MeshGeometry>(model.meshes.size()),
                std::vector<bool>(model.nodes.size(), false)};
    for (int root : roots) f.visit(root, glm::dmat4(1.0));
    size_t skipped = 0;
    for (const MeshGeometry& g : f.cache) skipped += g.skippedPrimitives;
    if (skipped > 0)
        log::warn(cat(file, ": skipped ", skipped,
                      " glTF primitives that are not triangles or have no POSITION"));
    return soup;
}

}  // namespace vktex::detail
