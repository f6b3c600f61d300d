// Per-photo masks: which pixels of a photo may be used at all (sky, people,
// background, a pole in front of the facade). COLMAP's convention: a mask is an
// image of the photo's size, zero = ignore the pixel, anything else = use it.
// Applied by zeroing the alpha of the decoded photo, the one channel every
// later stage already checks (shaders/face_stats_shared.h maskedTexel).
#pragma once

#include <filesystem>

#include "scene/photo.h"

namespace vktex {

// Reads `mask` (PNG, JPEG or any format the OpenImageIO module reads, first channel used, any bit
// depth) and sets photo alpha to 0 wherever it is 0. Returns the number of
// pixels masked. Throws vktex::Error naming the mask if it cannot be read or
// its size differs from the photo's (naming both sizes).
size_t applyMask(Photo& photo, const std::filesystem::path& mask);

}  // namespace vktex
