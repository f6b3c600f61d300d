// libvktex_oiio.so: the image formats the engine has no codec of its own for,
// through OpenImageIO (image/oiio_plugin_api.h says why this is a module).
// Only the engine opens it (image/oiio_plugin.cpp); nothing here throws across
// the boundary.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "image/oiio_plugin_api.h"

namespace {

using vktex::ImageHeader;
using vktex::RgbaImage;

constexpr int kOutputChannels = 4;  // decoded images are always RGBA

// OpenImageIO premultiplies straight-alpha files (PNG, most TIFF) on read and
// divides by alpha on write unless told the pixels are unassociated. The engine
// wants the stored samples untouched both ways, so this hint is always set.
constexpr const char* kUnassociatedAlpha = "oiio:UnassociatedAlpha";

// OpenImageIO error strings may carry trailing newlines (several appended
// errors); the engine's messages are single lines.
std::string tidy(std::string reason) {
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == ' ')) reason.pop_back();
    for (char& c : reason)
        if (c == '\n') c = ';';
    return reason.empty() ? std::string("unknown OpenImageIO error") : reason;
}

// Opens a file for reading; null with `reason` set on failure. The global
// error is the only place OpenImageIO reports why open() failed.
std::unique_ptr<OIIO::ImageInput> openInput(const std::string& file, std::string& reason) {
    OIIO::ImageSpec config;
    config.attribute(kUnassociatedAlpha, 1);
    auto in = OIIO::ImageInput::open(file, &config);
    if (!in) {
        reason = "cannot read image: " + tidy(OIIO::geterror());
        return nullptr;
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
        reason = "expected an image with positive size and channels, got " + std::to_string(spec.width) + "x" +
                 std::to_string(spec.height) + " with " + std::to_string(spec.nchannels) + " channels";
        return nullptr;
    }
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

// Reads the (at most 4) leading channels tightly packed, then widens to RGBA.
// OpenImageIO converts to `type` itself; its thread fan-out only splits that
// conversion by scanline ranges, so the result is independent of the
// "threads" setting and the default is kept.
template <class T>
std::string readRgba(OIIO::ImageInput& in, OIIO::TypeDesc type, std::vector<T>& buf) {
    const OIIO::ImageSpec& spec = in.spec();
    const int n = std::min(spec.nchannels, kOutputChannels);
    const size_t pixels = static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height);
    buf.assign(pixels * kOutputChannels, 0);
    if (!in.read_image(0, 0, 0, n, type, buf.data()) || in.has_error())
        return "cannot decode image: " + tidy(in.geterror());
    expandToRgba(buf, pixels, n);
    return {};
}

std::string readHeader(const std::string& path, ImageHeader& h) {
    try {
        std::string reason;
        auto in = openInput(path, reason);
        if (!in) return reason;
        const OIIO::ImageSpec& spec = in->spec();
        h.width = spec.width;
        h.height = spec.height;
        h.channels = spec.nchannels;
        // "oiio:BitsPerSample" holds the true depth where it differs from the
        // container type (e.g. 12-bit JPEG or 10-bit TIFF); otherwise the type size.
        h.bits_per_channel = spec.get_int_attribute("oiio:BitsPerSample", static_cast<int>(spec.format.size() * 8));
        return {};
    } catch (const std::exception& e) {
        return std::string("cannot read image: ") + e.what();
    }
}

std::string read(const std::string& path, RgbaImage& image) {
    try {
        std::string reason;
        auto in = openInput(path, reason);
        if (!in) return reason;
        const OIIO::TypeDesc format = in->spec().format;
        image.width = in->spec().width;
        image.height = in->spec().height;
        if (format.basetype == OIIO::TypeDesc::UINT8 || format.basetype == OIIO::TypeDesc::INT8) {
            image.bits = 8;
            reason = readRgba<uint8_t>(*in, OIIO::TypeDesc::UINT8, image.rgba8);
            image.rgba16.clear();
        } else {
            image.bits = 16;
            reason = readRgba<uint16_t>(*in, OIIO::TypeDesc::UINT16, image.rgba16);
            image.rgba8.clear();
        }
        in->close();
        return reason;
    } catch (const std::exception& e) {
        return std::string("cannot decode image: ") + e.what();
    }
}

std::string write(const std::string& final_name, const std::string& temp_path, int width, int height, int channels,
                  int bits, const void* data) {
    try {
        // The writer is picked from the final name's extension.
        auto out = OIIO::ImageOutput::create(final_name);
        if (!out) return "cannot write image: " + tidy(OIIO::geterror());
        const OIIO::TypeDesc type = bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
        OIIO::ImageSpec spec(width, height, channels, type);
        spec.attribute(kUnassociatedAlpha, 1);
        if (!out->open(temp_path, spec)) return "cannot write image: " + tidy(out->geterror());
        if (!out->write_image(type, data)) {
            const std::string reason = tidy(out->geterror());
            out->close();
            return "cannot write image: " + reason;
        }
        if (!out->close()) return "cannot write image: " + tidy(out->geterror());
        return {};
    } catch (const std::exception& e) {
        return std::string("cannot write image: ") + e.what();
    }
}

const vktex::oiio::PluginApi kApi{vktex::oiio::kPluginApiVersion, readHeader, read, write};

}  // namespace

extern "C" __attribute__((visibility("default"))) const vktex::oiio::PluginApi* vktex_oiio_plugin() { return &kApi; }
