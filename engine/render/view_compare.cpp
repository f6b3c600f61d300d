#include <cmath>
#include <cstdlib>
#include <limits>

#include "core/error.h"
#include "render/model_render.h"

namespace vktex {
namespace {

// 16-bit samples are compared at 8 bits: round(v * 255 / 65535), in integers.
constexpr uint32_t kMax16 = 65535;
constexpr uint32_t kMax8 = 255;
constexpr double kPeak = 255.0;  // PSNR peak signal of 8-bit samples

uint8_t to8(uint16_t v) { return static_cast<uint8_t>((v * kMax8 + kMax16 / 2) / kMax16); }

}  // namespace

ViewComparison compareWithPhoto(const RenderedView& render, const Photo& photo, const std::vector<uint8_t>& mask) {
    if (render.width != photo.width || render.height != photo.height)
        throw Error(cat("render is ", render.width, "x", render.height, " but the photo is ", photo.width, "x",
                        photo.height, "; expected the same size"));
    const size_t pixels = static_cast<size_t>(render.width) * static_cast<size_t>(render.height);
    if (render.rgb.size() != 3 * pixels || render.covered.size() != pixels)
        throw Error(cat("render of ", render.width, "x", render.height, " has ", render.rgb.size(), " RGB samples and ",
                        render.covered.size(), " coverage flags; expected ", 3 * pixels, " and ", pixels));
    const bool wide = photo.bits == 16;
    const size_t samples = wide ? photo.rgba16.size() : photo.rgba8.size();
    if ((photo.bits != 8 && photo.bits != 16) || samples != 4 * pixels)
        throw Error(cat("photo of ", photo.width, "x", photo.height, " at ", photo.bits, " bits has ", samples,
                        " samples; expected 8 or 16 bits and ", 4 * pixels, " samples"));
    if (!mask.empty() && mask.size() != pixels)
        throw Error(cat("mask has ", mask.size(), " pixels but the photo is ", photo.width, "x", photo.height,
                        " (", pixels, " pixels); expected the same size"));

    size_t allowed = 0, compared = 0;
    double sum_sq = 0, sum_abs = 0;
    for (size_t i = 0; i < pixels; ++i) {
        if (!mask.empty() && mask[i] == 0) continue;
        ++allowed;
        if (!render.covered[i]) continue;
        ++compared;
        for (size_t ch = 0; ch < 3; ++ch) {
            const int p = wide ? to8(photo.rgba16[4 * i + ch]) : photo.rgba8[4 * i + ch];
            const int d = static_cast<int>(render.rgb[3 * i + ch]) - p;
            sum_sq += static_cast<double>(d * d);
            sum_abs += static_cast<double>(std::abs(d));
        }
    }
    ViewComparison result;
    result.pixels = compared;
    result.coverage = allowed ? static_cast<double>(compared) / static_cast<double>(allowed) : 0.0;
    if (compared == 0) {
        result.psnr_db = std::numeric_limits<double>::quiet_NaN();
        return result;
    }
    const double channels = 3.0 * static_cast<double>(compared);
    result.rmse = std::sqrt(sum_sq / channels);
    result.mean_abs = sum_abs / channels;
    result.psnr_db = result.rmse > 0.0 ? 20.0 * std::log10(kPeak / result.rmse)
                                       : std::numeric_limits<double>::infinity();
    return result;
}

}  // namespace vktex
