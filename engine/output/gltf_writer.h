// Writes a TexturedModel as binary glTF 2.0 (.glb), via tinygltf.
//  - One mesh, one node, one primitive per atlas page; each page its own
//    material (KHR_materials_unlit: the photos already hold the lighting;
//    doubleSided: real meshes have inconsistent winding) with the page as
//    baseColorTexture, sampler linear / linear-mipmap-linear, clamp to edge.
//  - Positions float relative to model.origin, which becomes the node's
//    translation (double in the JSON), so georeferenced models keep precision.
//  - Frame: world (x, y, z) -> glTF Y-up (x, z, -y); normals alike. The node
//    translation is the origin in the same frame.
//  - Attributes POSITION (with min/max), NORMAL, TEXCOORD_0; indices uint32.
//  - Images embedded in the binary chunk: PNG, or JPEG (quality
//    options.jpeg_quality) when options.format is Jpeg.
// Atomic: written to a temporary file next to `path`, then renamed; on any
// failure nothing is left at `path` (an older file there stays intact).
// Throws vktex::Error naming the file on failure, or if the model is invalid
// (index out of range, array sizes differ, page index out of range).
#pragma once

#include <filesystem>

#include "scene/textured_model.h"

namespace vktex {

enum class AtlasFormat { Png, Jpeg };

struct ModelWriteOptions {
    AtlasFormat format = AtlasFormat::Png;
    int jpeg_quality = 92;
};

void writeGlb(const std::filesystem::path& path, const TexturedModel& model, const ModelWriteOptions& options = {});

}  // namespace vktex
