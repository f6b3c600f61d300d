#include "scene/photo.h"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <memory>
#include <string>
#include <system_error>

#include "core/error.h"
#include "scene/jpeg_decode.h"

namespace vktex {
namespace {

constexpr int kOutputChannels = 4;  // Photo is always RGBA

// OpenImageIO premultiplies straight-alpha files (PNG, most TIFF) on read and
// divides by alpha on write unless told the pixels are unassociated. The engine
// wants the stored samples untouched both ways, so this hint is always set.
constexpr const char* kUnassociatedAlpha = "oiio:UnassociatedAlpha";

// OpenImageIO error strings may carry trailing newlines (several appended
// errors); the engine's messages are single lines.
std::string tidy(std::string reason) {
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == ' '))
        reason.pop_back();
    for (char& c : reason)
        if (c == '\n') c = ';';
    return reason.empty() ? std::string("unknown OpenImageIO error") : reason;
}

// Opens a file for reading or throws naming it. The global error is the only
// place OpenImageIO reports why open() failed.
std::unique_ptr<OIIO::ImageInput> openInput(const std::filesystem::path& file) {
    OIIO::ImageSpec config;
    config.attribute(kUnassociatedAlpha, 1);
    auto in = OIIO::ImageInput::open(file.string(), &config);
    if (!in) throw Error(cat(file.string(), ": cannot read image: ", tidy(OIIO::geterror())));
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw Error(cat(file.string(), ": expected an image with positive size and channels, got ",
                        spec.width, "x", spec.height, " with ", spec.nchannels, " channels"));
    return in;
}

// Expands `n` channels per pixel (1..4) stored at the front of `buf` into RGBA
// in place, walking backwards so no source sample is overwritten before use.
template <class T>
void expandToRgba(std::vector<T>& buf, size_t pixels, int n) {
    const T opaque = std::numeric_limits<T>::max();
    for (size_t i = pixels; i-- > 0;) {
        const T* src = buf.data() + i * static_cast<size_t>(n);
        T px[kOutputChannels];
        switch (n) {
            case 1: px[0] = px[1] = px[2] = src[0]; px[3] = opaque; break;
            case 2: px[0] = px[1] = px[2] = src[0]; px[3] = src[1]; break;
            case 3: px[0] = src[0]; px[1] = src[1]; px[2] = src[2]; px[3] = opaque; break;
            default: std::copy(src, src + kOutputChannels, px); break;
        }
        std::copy(px, px + kOutputChannels, buf.data() + i * kOutputChannels);
    }
}

template <class T>
std::vector<T> readRgba(OIIO::ImageInput& in, const std::filesystem::path& file, OIIO::TypeDesc type) {
    const OIIO::ImageSpec& spec = in.spec();
    const int n = std::min(spec.nchannels, kOutputChannels);
    const size_t pixels = static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height);
    // Read the (at most 4) leading channels tightly packed, then widen to RGBA.
    // OpenImageIO converts to `type` itself; its thread fan-out only splits that
    // conversion by scanline ranges, so the result is independent of the
    // "threads" setting and the default is kept.
    std::vector<T> buf(pixels * kOutputChannels);
    if (!in.read_image(0, 0, 0, n, type, buf.data()) || in.has_error())
        throw Error(cat(file.string(), ": cannot decode image: ", tidy(in.geterror())));
    expandToRgba(buf, pixels, n);
    return buf;
}

bool isEightBit(OIIO::TypeDesc format) {
    return format.basetype == OIIO::TypeDesc::UINT8 || format.basetype == OIIO::TypeDesc::INT8;
}

// A per-process unique temporary name beside `file`, hidden, keeping nothing
// of the extension (the writer is chosen from the final name, not this one).
std::filesystem::path tempNameFor(const std::filesystem::path& file) {
    static std::atomic<unsigned> counter{0};
    const std::string name =
        cat(".", file.filename().string(), ".tmp-", ::getpid(), "-", counter.fetch_add(1));
    return file.parent_path() / name;
}

}  // namespace

PhotoHeader readPhotoHeader(const std::filesystem::path& file) {
    auto in = openInput(file);
    const OIIO::ImageSpec& spec = in->spec();
    PhotoHeader h;
    h.width = spec.width;
    h.height = spec.height;
    h.channels = spec.nchannels;
    // "oiio:BitsPerSample" holds the true depth where it differs from the
    // container type (e.g. 12-bit JPEG or 10-bit TIFF); otherwise the type size.
    h.bits_per_channel =
        spec.get_int_attribute("oiio:BitsPerSample", static_cast<int>(spec.format.size() * 8));
    return h;
}

Photo loadPhoto(const std::filesystem::path& file) {
    Photo p;
    loadPhotoInto(file, p);
    return p;
}

void loadPhotoInto(const std::filesystem::path& file, Photo& p) {
    if (decodeJpegRgba(file, p.rgba8, p.width, p.height) == JpegDecode::Done) {
        p.bits = 8;
        p.rgba16.clear();
        return;
    }
    auto in = openInput(file);
    p.width = in->spec().width;
    p.height = in->spec().height;
    if (isEightBit(in->spec().format)) {
        p.bits = 8;
        p.rgba8 = readRgba<uint8_t>(*in, file, OIIO::TypeDesc::UINT8);
        p.rgba16.clear();
    } else {
        p.bits = 16;
        p.rgba16 = readRgba<uint16_t>(*in, file, OIIO::TypeDesc::UINT16);
        p.rgba8.clear();
    }
    in->close();
}

void writeImageFile(const std::filesystem::path& file, int width, int height, int channels,
                    int bits, const void* data) {
    if (width <= 0 || height <= 0 || channels < 1 || channels > kOutputChannels ||
        (bits != 8 && bits != 16) || data == nullptr)
        throw Error(cat(file.string(), ": cannot write image: expected positive size, 1..4 channels, "
                        "8 or 16 bits and pixel data, got ", width, "x", height, ", ", channels,
                        " channels, ", bits, " bits", data ? "" : ", no data"));
    // The writer is picked from the final name's extension; the pixels go to a
    // temporary file first so `file` is only ever replaced by a complete image.
    auto out = OIIO::ImageOutput::create(file.string());
    if (!out)
        throw Error(cat(file.string(), ": cannot write image: ", tidy(OIIO::geterror())));
    const OIIO::TypeDesc type = bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
    OIIO::ImageSpec spec(width, height, channels, type);
    spec.attribute(kUnassociatedAlpha, 1);
    const std::filesystem::path temp = tempNameFor(file);
    auto fail = [&](const std::string& reason) {
        std::error_code ignored;
        std::filesystem::remove(temp, ignored);
        return Error(cat(file.string(), ": cannot write image: ", reason));
    };
    if (!out->open(temp.string(), spec)) throw fail(tidy(out->geterror()));
    if (!out->write_image(type, data)) {
        out->close();
        throw fail(tidy(out->geterror()));
    }
    if (!out->close()) throw fail(tidy(out->geterror()));
    std::error_code ec;
    std::filesystem::rename(temp, file, ec);
    if (ec) throw fail(cat("cannot rename temporary file ", temp.string(), ": ", ec.message()));
}

}  // namespace vktex
