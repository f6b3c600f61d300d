// Reading a textured model back (for `vktex render` and tests): glTF 2.0 (.glb,
// .gltf with embedded or external images) as vktex writes it and as other tools
// commonly do. Every triangle primitive of every mesh instanced by the default
// scene's nodes is read, node transforms applied; each primitive's material's
// baseColorTexture becomes one page (pages are shared when primitives use the
// same image). A primitive without TEXCOORD_0 or without a base colour texture
// is kept with UVs (0, 0) into a 1x1 page of its baseColorFactor (white when
// absent). glTF's Y-up frame becomes the world's Z-up (x, -z, y), as in
// loadMesh. Images are decoded by the engine's PNG and JPEG decoders (image/); alpha is dropped;
// a base colour factor other than white multiplies the texture (in linear
// light). The result has one primitive per page (glTF primitives and instances
// drawing from the same page are merged); primitives naming the same vertex
// accessors share their vertices. The origin is the centre of the bounding box;
// missing or zero normals are computed (area-weighted from the triangles).
// Throws vktex::Error naming the file (and the mesh/primitive/accessor index)
// on anything malformed or unsupported.
#pragma once

#include <filesystem>

#include "scene/textured_model.h"

namespace vktex {

TexturedModel readTexturedModel(const std::filesystem::path& path);

}  // namespace vktex
