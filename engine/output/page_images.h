// Internal to the textured-model writers (gltf_writer.cpp, obj_writer.cpp): atlas
// pages encoded to PNG or JPEG in memory (image/png_encode.h, image/jpeg_encode.h). Not part of the
// engine's public API.
#pragma once

#include <vector>

#include "output/gltf_writer.h"
#include "scene/textured_model.h"

namespace vktex::detail {

// "image/png" or "image/jpeg".
const char* pageMimeType(AtlasFormat format);
// ".png" or ".jpg".
const char* pageExtension(AtlasFormat format);

// Encodes every page, in parallel over the cores (pages side by side, the
// bands of a PNG page too; the result does not depend on the thread count). Pages must be valid
// (validateTexturedModel). Throws vktex::Error ("page K: ..." without a file
// name: the caller adds it) when an encoder fails or options.jpeg_quality is
// outside 1..100.
std::vector<std::vector<unsigned char>> encodePages(const std::vector<RgbImage>& pages,
                                                    const ModelWriteOptions& options);

}  // namespace vktex::detail
