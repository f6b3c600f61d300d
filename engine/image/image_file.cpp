#include "image/image_file.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "core/error.h"
#include "image/jpeg_decode.h"
#include "image/jpeg_encode.h"
#include "image/oiio_plugin.h"
#include "image/png_decode.h"
#include "image/png_encode.h"

namespace vktex {
namespace {

constexpr int kMaxChannels = 4;
constexpr int kJpegFileQuality = 98;  // what OpenImageIO wrote .jpg files at before the engine had its own encoder

std::string lowerExtension(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

// A per-process unique temporary name beside `file`, hidden, keeping nothing
// of the extension (the writer is chosen from the final name, not this one).
std::filesystem::path tempNameFor(const std::filesystem::path& file) {
    static std::atomic<unsigned> counter{0};
    const std::string name = cat(".", file.filename().string(), ".tmp-", ::getpid(), "-", counter.fetch_add(1));
    return file.parent_path() / name;
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

// Writes `bytes` to `temp`; the reason on failure, empty on success.
std::string writeBytes(const std::filesystem::path& temp, const std::vector<uint8_t>& bytes) {
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(temp.c_str(), "wb"));
    if (!f) return cat("cannot create ", temp.string(), ": ", std::strerror(errno));
    if (std::fwrite(bytes.data(), 1, bytes.size(), f.get()) != bytes.size())
        return cat("cannot write ", temp.string(), ": ", std::strerror(errno));
    if (std::fclose(f.release()) != 0) return cat("cannot write ", temp.string(), ": ", std::strerror(errno));
    return {};
}

// The leading `keep` of `channels` 8-bit samples per pixel (JPEG has no alpha).
std::vector<uint8_t> dropAlpha(const uint8_t* data, size_t pixels, int channels, int keep) {
    std::vector<uint8_t> out(pixels * size_t(keep));
    for (size_t i = 0; i < pixels; ++i)
        for (int c = 0; c < keep; ++c) out[i * size_t(keep) + size_t(c)] = data[i * size_t(channels) + size_t(c)];
    return out;
}

}  // namespace

ImageHeader readImageHeader(const std::filesystem::path& file) {
    ImageHeader header;
    if (readPngHeader(file, header) == PngDecode::Done) return header;
    if (readJpegHeader(file, header) == JpegDecode::Done) return header;
    const std::string reason = oiioPlugin(cat(file.string(), ": cannot read image")).read_header(file.string(), header);
    if (!reason.empty()) throw Error(cat(file.string(), ": ", reason));
    return header;
}

void readImageInto(const std::filesystem::path& file, RgbaImage& image) {
    if (decodeJpegRgba(file, image.rgba8, image.width, image.height) == JpegDecode::Done) {
        image.bits = 8;
        image.rgba16.clear();
        return;
    }
    if (decodePng(file, image) == PngDecode::Done) return;
    const std::string reason = oiioPlugin(cat(file.string(), ": cannot read image")).read_rgba(file.string(), image);
    if (!reason.empty()) throw Error(cat(file.string(), ": ", reason));
}

void writeImageFile(const std::filesystem::path& file, int width, int height, int channels, int bits,
                    const void* data) {
    if (width <= 0 || height <= 0 || channels < 1 || channels > kMaxChannels || (bits != 8 && bits != 16) ||
        data == nullptr)
        throw Error(cat(file.string(), ": cannot write image: expected positive size, 1..4 channels, "
                        "8 or 16 bits and pixel data, got ", width, "x", height, ", ", channels,
                        " channels, ", bits, " bits", data ? "" : ", no data"));
    const std::filesystem::path temp = tempNameFor(file);
    auto fail = [&](const std::string& reason) {
        std::error_code ignored;
        std::filesystem::remove(temp, ignored);
        return Error(cat(file.string(), ": cannot write image: ", reason));
    };
    const std::string ext = lowerExtension(file);
    const bool png = ext == ".png";
    const bool jpeg = (ext == ".jpg" || ext == ".jpeg") && bits == 8;
    if (png || jpeg) {
        std::vector<uint8_t> bytes;
        try {
            if (png) {
                bytes = encodePng(data, width, height, channels, bits);
            } else {
                const auto* px = static_cast<const uint8_t*>(data);
                const int keep = channels < 3 ? 1 : 3;
                if (keep == channels) {
                    bytes = encodeJpeg(px, width, height, channels, kJpegFileQuality);
                } else {
                    const std::vector<uint8_t> opaque = dropAlpha(px, size_t(width) * size_t(height), channels, keep);
                    bytes = encodeJpeg(opaque.data(), width, height, keep, kJpegFileQuality);
                }
            }
        } catch (const Error& e) {
            throw fail(e.what());
        }
        if (const std::string reason = writeBytes(temp, bytes); !reason.empty()) throw fail(reason);
    } else {
        const oiio::PluginApi& plugin = oiioPlugin(cat(file.string(), ": cannot write image"));
        const std::string reason = plugin.write(file.string(), temp.string(), width, height, channels, bits, data);
        if (!reason.empty()) {
            std::error_code ignored;
            std::filesystem::remove(temp, ignored);
            throw Error(cat(file.string(), ": ", reason));
        }
    }
    std::error_code ec;
    std::filesystem::rename(temp, file, ec);
    if (ec) throw fail(cat("cannot rename temporary file ", temp.string(), ": ", ec.message()));
}

}  // namespace vktex
