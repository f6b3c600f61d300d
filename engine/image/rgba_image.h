// The two image records every codec in this folder fills: what a header says,
// and decoded pixels as 8- or 16-bit RGBA. scene/photo.h names them Photo and
// PhotoHeader; the rules stated here are the ones the codecs keep.
#pragma once

#include <cstdint>
#include <vector>

namespace vktex {

// What a file header says, without decoding any pixel.
struct ImageHeader {
    int width = 0;             // pixels, of the stored raster (no EXIF rotation)
    int height = 0;
    int channels = 0;          // as stored: 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA, ...
    int bits_per_channel = 0;  // significant bits per stored sample (8, 12, 16, 32 ...)
};

// Decoded pixels: always 4 channels RGBA, interleaved, row-major, top row first
// (row y starts at index 4 * width * y). Exactly one of the two vectors is
// filled, according to `bits`:
//   bits == 8  : rgba8,  4 * width * height samples (8-bit sources)
//   bits == 16 : rgba16, 4 * width * height samples (16-bit sources, and float /
//                other wide sources converted to [0, 65535] with clamping)
// Grey sources are expanded to R = G = B; a missing alpha is the maximum value
// (255 or 65535). Alpha is straight (not premultiplied): samples are as stored,
// never colour managed. Channels beyond the fourth are dropped.
struct RgbaImage {
    int width = 0, height = 0;
    int bits = 8;
    std::vector<uint8_t> rgba8;
    std::vector<uint16_t> rgba16;
};

}  // namespace vktex
