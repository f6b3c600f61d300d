// PNG encoding with zlib, deflating fixed bands of rows on all cores.
//
// Atlas pages are the largest images the engine writes (a 175k-face sceaux
// page is 4640 x 3824 RGB, 53 MB raw) and their encoding was the longest
// serial stage of a job. The rows are cut into bands of about 1 MiB of filtered
// data, a number that depends only on the image; each band is deflated on its
// own (raw deflate ending in a sync flush, the last one finished) and the bands
// are joined in order, with their Adler-32 sums combined, into one valid zlib
// stream (pigz does the same). The file is therefore the same bit for bit
// whatever the thread count. Every row uses the PNG "Up" filter, which on
// photographic pages encodes 1.3-2.7x faster than adaptive filtering for files
// 2-6 % larger (measured in session 3 on 16 MP pages); bands lose at most the
// 32 KiB window at their start.
#pragma once

#include <cstdint>
#include <vector>

namespace vktex {

struct PngEncodeOptions {
    int level = 3;    // zlib level 1..9: 3 is about 2.5x faster than 6 for 5 % more bytes on pages
    int threads = 0;  // 0: all hardware threads; the output does not depend on it
};

// `width` x `height` pixels of `channels` (1 grey, 2 grey + alpha, 3 RGB,
// 4 RGBA) samples of `bits` (8: uint8_t, 16: uint16_t in host order),
// row-major, top row first, tightly packed. Throws vktex::Error for a size or
// layout PNG cannot hold.
std::vector<uint8_t> encodePng(const void* pixels, int width, int height, int channels, int bits,
                               const PngEncodeOptions& options = {});

}  // namespace vktex
