#include "output/page_images.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <string>
#include <thread>

#include "core/error.h"

namespace vktex::detail {
namespace {

// PNG pages: atlas pages are large (16 MP and more) and mostly photographic.
// Measured on 16 MP pages tiled from the test photos, zlib level 3 with the
// "Up" row filter alone encodes 1.3x (noisy photos) to 2.7x (clean renders)
// faster than libpng's default adaptive filtering, for files 2-6% larger;
// level 6 costs 2.5x the time of level 3 for 5% less.
constexpr int kPngCompressionLevel = 3;
constexpr int kPngFilterUp = 0x20;  // libpng's PNG_FILTER_UP (png.h is not included for one constant)
constexpr int kMinJpegQuality = 1, kMaxJpegQuality = 100;
constexpr int kChannels = 3;

// OpenImageIO error strings may hold several newline-separated messages.
std::string tidy(std::string reason) {
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == ' ')) reason.pop_back();
    for (char& c : reason)
        if (c == '\n') c = ';';
    return reason.empty() ? std::string("unknown OpenImageIO error") : reason;
}

std::vector<unsigned char> encodePage(const RgbImage& page, size_t index, const ModelWriteOptions& options) {
    // The name only picks the encoder; the bytes go to `bytes` through the proxy.
    const std::string name = cat("page", pageExtension(options.format));
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    auto out = OIIO::ImageOutput::create(name);
    if (!out)
        throw Error(cat("page ", index, ": no ", pageMimeType(options.format), " encoder: ", tidy(OIIO::geterror())));
    if (!out->supports("ioproxy") || !out->set_ioproxy(&proxy))
        throw Error(cat("page ", index, ": the ", pageMimeType(options.format),
                        " encoder cannot write to memory (OpenImageIO without I/O proxy support)"));
    OIIO::ImageSpec spec(page.width, page.height, kChannels, OIIO::TypeDesc::UINT8);
    if (options.format == AtlasFormat::Png) {
        spec.attribute("png:compressionLevel", kPngCompressionLevel);
        spec.attribute("png:filter", kPngFilterUp);
    } else {
        spec.attribute("Compression", cat("jpeg:", options.jpeg_quality));
    }
    if (!out->open(name, spec)) throw Error(cat("page ", index, ": cannot encode: ", tidy(out->geterror())));
    if (!out->write_image(OIIO::TypeDesc::UINT8, page.rgb.data())) {
        const std::string reason = tidy(out->geterror());
        out->close();
        throw Error(cat("page ", index, ": cannot encode: ", reason));
    }
    if (!out->close()) throw Error(cat("page ", index, ": cannot encode: ", tidy(out->geterror())));
    return bytes;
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
    std::atomic<size_t> next{0};
    auto work = [&] {
        for (size_t i = next.fetch_add(1); i < pages.size(); i = next.fetch_add(1)) {
            try {
                encoded[i] = encodePage(pages[i], i, options);
            } catch (...) {
                failures[i] = std::current_exception();
            }
        }
    };
    const size_t threads = std::min<size_t>(pages.size(), std::max(1u, std::thread::hardware_concurrency()));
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
