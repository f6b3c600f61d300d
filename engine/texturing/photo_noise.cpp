#include "texturing/photo_noise.h"

#include <cstdlib>
#include <vector>

namespace vktex {
namespace {
// |response| of the kernel is at most 16 * 255.
constexpr int kMaxResponse = 16 * 255;
constexpr int kRowStep = 4;
// median |N(0, 1)| = 0.6745 (the normal's upper quartile), times the
// kernel's 6: a median response of m is sigma = m / 4.047.
constexpr double kMedianPerSigma = 6.0 * 0.674489750196;
}  // namespace

double estimatePhotoNoise(std::span<const uint32_t> rgba8, int width, int height) {
    if (width < 3 || height < 3 || rgba8.size() < size_t(width) * size_t(height)) return 0.0;
    std::vector<uint32_t> histogram(kMaxResponse + 1, 0);
    uint64_t count = 0;
    const auto green = [&](int x, int y) { return int((rgba8[size_t(y) * size_t(width) + size_t(x)] >> 8) & 255u); };
    const auto masked = [&](int x, int y) { return (rgba8[size_t(y) * size_t(width) + size_t(x)] >> 24) == 0u; };
    for (int y = 1; y + 1 < height; y += kRowStep)
        for (int x = 1; x + 1 < width; ++x) {
            bool skip = false;
            for (int dy = -1; dy <= 1 && !skip; ++dy)
                for (int dx = -1; dx <= 1 && !skip; ++dx) skip = masked(x + dx, y + dy);
            if (skip) continue;
            const int r = green(x - 1, y - 1) - 2 * green(x, y - 1) + green(x + 1, y - 1) - 2 * green(x - 1, y) +
                          4 * green(x, y) - 2 * green(x + 1, y) + green(x - 1, y + 1) - 2 * green(x, y + 1) +
                          green(x + 1, y + 1);
            ++histogram[size_t(std::abs(r))];
            ++count;
        }
    if (count == 0) return 0.0;
    // The lower median.
    const uint64_t rank = (count + 1) / 2;
    uint64_t seen = 0;
    for (int v = 0; v <= kMaxResponse; ++v) {
        seen += histogram[size_t(v)];
        if (seen >= rank) return double(v) / kMedianPerSigma;
    }
    return 0.0;
}

}  // namespace vktex
