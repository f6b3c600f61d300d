// JPEG encoding with libjpeg-turbo into memory: atlas pages with
// --atlas-format jpg and .jpg image files. Baseline, libjpeg's default 2x2
// chroma subsampling, optimized Huffman tables.
#pragma once

#include <cstdint>
#include <vector>

namespace vktex {

// `width` x `height` 8-bit pixels of `channels` (1 grey or 3 RGB) samples,
// row-major, top row first, tightly packed; `quality` 1..100. Throws
// vktex::Error naming the problem.
std::vector<uint8_t> encodeJpeg(const uint8_t* pixels, int width, int height, int channels, int quality);

}  // namespace vktex
