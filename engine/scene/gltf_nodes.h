// What both glTF readers (the mesh reader, mesh_gltf.cpp, and the textured
// model reader, textured_model_read.cpp) need of the node hierarchy: a node's
// local transform and glTF's axis convention.
#pragma once

#include <cstddef>
#include <string>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <tiny_gltf.h>

namespace vktex::gltf_read {

// The node's matrix, or T * R * S from its translation, rotation (x, y, z, w)
// and scale. Throws vktex::Error naming `file` and node `index` when an array
// has the wrong number of values.
glm::dmat4 nodeTransform(const tinygltf::Node& node, size_t index, const std::string& file);

// glTF Y-up (x, y, z) -> the world's Z-up (x, -z, y).
inline glm::dvec3 yUpToZUp(const glm::dvec3& v) { return {v.x, -v.z, v.y}; }

}  // namespace vktex::gltf_read
