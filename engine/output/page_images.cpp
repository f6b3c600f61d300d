#include "output/page_images.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <string>
#include <thread>

#include "core/error.h"
#include "image/jpeg_encode.h"
#include "image/png_encode.h"

namespace vktex::detail {
namespace {

// PNG pages: atlas pages are large (16 MP and more) and mostly photographic.
// Measured on 16 MP pages tiled from the test photos, zlib level 3 with the
// "Up" row filter alone (image/png_encode.h) encodes 1.3x (noisy photos) to
// 2.7x (clean renders) faster than libpng's default adaptive filtering, for
// files 2-6% larger; level 6 costs 2.5x the time of level 3 for 5% less.
// Level 1 against 3 on sceaux 175k's pages (2-core machine): output stage
// 605-610 -> 476-502 ms for a GLB 2.7% larger (26.1 -> 26.8 MB).
constexpr int kPngCompressionLevel = 1;
constexpr int kMinJpegQuality = 1, kMaxJpegQuality = 100;
constexpr int kChannels = 3;

std::vector<unsigned char> encodePage(const RgbImage& page, size_t index, const ModelWriteOptions& options,
                                      int png_threads) {
    try {
        if (options.format == AtlasFormat::Png) {
            PngEncodeOptions png;
            png.level = kPngCompressionLevel;
            png.threads = png_threads;
            return encodePng(page.rgb.data(), page.width, page.height, kChannels, 8, png);
        }
        return encodeJpeg(page.rgb.data(), page.width, page.height, kChannels, options.jpeg_quality);
    } catch (const Error& e) {
        throw Error(cat("page ", index, ": cannot encode: ", e.what()));
    }
}

}  // namespace

const char* pageMimeType(AtlasFormat format) { return format == AtlasFormat::Png ? "image/png" : "image/jpeg"; }
const char* pageExtension(AtlasFormat format) { return format == AtlasFormat::Png ? ".png" : ".jpg"; }

std::vector<std::vector<unsigned char>> encodePages(const std::vector<RgbImage>& pages,
                                                    const ModelWriteOptions& options) {
    if (options.format == AtlasFormat::Jpeg &&
        (options.jpeg_quality < kMinJpegQuality || options.jpeg_quality > kMaxJpegQuality))
        throw Error(cat("JPEG quality must be ", kMinJpegQuality, "..", kMaxJpegQuality, ", got ",
                        options.jpeg_quality));
    std::vector<std::vector<unsigned char>> encoded(pages.size());
    std::vector<std::exception_ptr> failures(pages.size());
    // Pages side by side, and the cores left over for the bands of each PNG
    // (its encoder's output does not depend on its thread count either).
    const size_t hardware = std::max(1u, std::thread::hardware_concurrency());
    const size_t threads = std::min<size_t>(pages.size(), hardware);
    const int png_threads = static_cast<int>(std::max<size_t>(1, hardware / std::max<size_t>(1, threads)));
    std::atomic<size_t> next{0};
    auto work = [&] {
        for (size_t i = next.fetch_add(1); i < pages.size(); i = next.fetch_add(1)) {
            try {
                encoded[i] = encodePage(pages[i], i, options, png_threads);
            } catch (...) {
                failures[i] = std::current_exception();
            }
        }
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    // The first failing page by index, whichever thread met it first.
    for (const std::exception_ptr& f : failures)
        if (f) std::rethrow_exception(f);
    return encoded;
}

}  // namespace vktex::detail
