// Internal to the glTF readers (not part of the public API): bounds-checked
// access to tinygltf's buffer views and accessors. tinygltf parses the JSON but
// leaves every offset, length and stride unchecked; nothing here reads a byte
// that was not first shown to lie inside its buffer. Includes tiny_gltf.h, so
// only .cpp files include this.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <tiny_gltf.h>

namespace vktex::gltf_read {

// tinygltf and image decoder messages are newline-separated lines; errors are one line.
std::string oneLine(std::string s);

struct ByteRange {
    const unsigned char* data = nullptr;
    size_t size = 0;
};

// The bytes of buffer view `view`. Throws vktex::Error starting with `where`
// if the view or its buffer does not exist or the view exceeds the buffer.
ByteRange checkedBufferView(const tinygltf::Model& model, int view, const std::string& where);

// Reads the elements of one accessor, little-endian. Construction checks that
// the accessor exists, is not sparse, has a buffer view, a known component and
// element type, and that its last element ends inside the view.
class AccessorReader {
public:
    // Throws vktex::Error starting with `where` ("file: mesh 0 primitive 1: ")
    // and naming the accessor ("NORMAL accessor 4: ...") on any violation.
    AccessorReader(const tinygltf::Model& model, int index, const std::string& where, const std::string& role);

    size_t count() const { return count_; }
    int componentType() const { return componentType_; }
    int components() const { return components_; }  // 1 SCALAR ... 4 VEC4 (matrices refused)
    bool normalized() const { return normalized_; }
    // The name used in messages, e.g. "file: mesh 0 primitive 1: NORMAL accessor 4: ".
    const std::string& where() const { return where_; }

    // Component `c` of element `i` (both in range): floats as stored, integers
    // as their value, or mapped to [0, 1] (unsigned) / [-1, 1] (signed) when
    // the accessor is normalized (glTF 2.0, 3.11).
    double get(size_t i, int c) const;
    // Element `i` of an unsigned integer SCALAR accessor.
    uint32_t index(size_t i) const;

private:
    const unsigned char* first_ = nullptr;
    size_t stride_ = 0, count_ = 0, componentBytes_ = 0;
    int componentType_ = 0, components_ = 0;
    bool normalized_ = false;
    std::string where_;
};

}  // namespace vktex::gltf_read
