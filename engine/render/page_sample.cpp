#include "render/page_sample.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace vktex::render_detail {
namespace {

// Texel index of coordinate `s` (texel units, centres at i + 0.5) clamped into
// the page: the left one of the two neighbours and the weight of the right one.
struct Tap {
    int i0 = 0, i1 = 0;
    double w1 = 0;
};

Tap tap(double s, int size) {
    const double c = s - 0.5;  // texel-centre space
    if (!std::isfinite(c)) return {};
    const double f = std::floor(c);
    Tap t;
    t.w1 = c - f;
    // Clamp in double before converting: a uv far outside [0, 1] must not overflow int.
    const double last = size - 1;
    t.i0 = static_cast<int>(std::clamp(f, 0.0, last));
    t.i1 = static_cast<int>(std::clamp(f + 1.0, 0.0, last));
    return t;
}

}  // namespace

glm::u8vec3 sampleBilinear(const RgbImage& page, glm::dvec2 uv) {
    const Tap tx = tap(uv.x * page.width, page.width);
    const Tap ty = tap(uv.y * page.height, page.height);
    const auto at = [&](int x, int y, int ch) {
        return static_cast<double>(
            page.rgb[3 * (static_cast<size_t>(y) * static_cast<size_t>(page.width) + static_cast<size_t>(x)) +
                     static_cast<size_t>(ch)]);
    };
    glm::u8vec3 out;
    for (int ch = 0; ch < 3; ++ch) {
        const double top = (1.0 - tx.w1) * at(tx.i0, ty.i0, ch) + tx.w1 * at(tx.i1, ty.i0, ch);
        const double bottom = (1.0 - tx.w1) * at(tx.i0, ty.i1, ch) + tx.w1 * at(tx.i1, ty.i1, ch);
        const double v = (1.0 - ty.w1) * top + ty.w1 * bottom;
        out[ch] = static_cast<uint8_t>(std::clamp(std::floor(v + 0.5), 0.0, 255.0));
    }
    return out;
}

}  // namespace vktex::render_detail
