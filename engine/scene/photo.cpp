#include "scene/photo.h"

#include <algorithm>
#include <utility>
#include <vector>

namespace vktex {

PhotoHeader readPhotoHeader(const std::filesystem::path& file) { return readImageHeader(file); }

Photo loadPhoto(const std::filesystem::path& file) {
    Photo p;
    readImageInto(file, p);
    return p;
}

void loadPhotoInto(const std::filesystem::path& file, Photo& photo) { readImageInto(file, photo); }

void reducePhoto(Photo& photo) {
    const int w = photo.width, h = photo.height;
    const int rw = (w + 1) / 2, rh = (h + 1) / 2;
    const bool wide = photo.bits != 8;
    const auto sample = [&](int x, int y, int c) -> uint32_t {
        const size_t i = 4 * (static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)) + size_t(c);
        return wide ? (uint32_t(photo.rgba16[i]) + 128u) / 257u : photo.rgba8[i];
    };
    std::vector<uint8_t> out(4 * static_cast<size_t>(rw) * static_cast<size_t>(rh));
    for (int y = 0; y < rh; ++y)
        for (int x = 0; x < rw; ++x) {
            const int x1 = std::min(2 * x + 1, w - 1), y1 = std::min(2 * y + 1, h - 1);
            const uint32_t n = uint32_t((x1 - 2 * x + 1) * (y1 - 2 * y + 1));
            bool masked = false;
            uint32_t sum[3] = {0, 0, 0};
            for (int yy = 2 * y; yy <= y1; ++yy)
                for (int xx = 2 * x; xx <= x1; ++xx) {
                    masked = masked || sample(xx, yy, 3) == 0u;
                    for (int c = 0; c < 3; ++c) sum[c] += sample(xx, yy, c);
                }
            uint8_t* o = &out[4 * (static_cast<size_t>(y) * static_cast<size_t>(rw) + static_cast<size_t>(x))];
            for (int c = 0; c < 3; ++c) o[c] = static_cast<uint8_t>((sum[c] + n / 2) / n);
            o[3] = masked ? 0 : 255;
        }
    photo.width = rw;
    photo.height = rh;
    photo.bits = 8;
    photo.rgba8 = std::move(out);
    photo.rgba16.clear();
}

}  // namespace vktex
