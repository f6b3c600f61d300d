#include "scene/gltf_pages.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "image/jpeg_decode.h"
#include "image/png_decode.h"
#include "scene/gltf_accessors.h"

namespace vktex::gltf_read {
namespace {

// Images larger than this are refused rather than allocated: 2^28 pixels
// (16384 x 16384) is four times the largest atlas page the engine writes.
constexpr size_t kMaxImagePixels = size_t{1} << 28;
constexpr int kRgb = 3;
constexpr size_t kLevels = 256;  // 8-bit samples

// Decodes PNG or JPEG bytes to 8-bit RGB (alpha dropped, grey expanded,
// 16-bit samples rounded to 8); false with `reason` on failure.
bool decode(const unsigned char* bytes, size_t size, RgbImage& out, std::string& reason) {
    if (!hasPngMagic(bytes, size) && !hasJpegMagic(bytes, size)) {
        reason = "expected a PNG or JPEG image (other formats are not supported)";
        return false;
    }
    RgbaImage rgba;
    try {
        if (decodeJpegRgba(bytes, size, "image", rgba.rgba8, rgba.width, rgba.height) == JpegDecode::Done) {
            rgba.bits = 8;
        } else if (decodePng(bytes, size, "image", rgba) != PngDecode::Done) {
            reason = "cannot decode: a CMYK or 12-bit JPEG (not supported in glTF)";
            return false;
        }
    } catch (const Error& e) {
        reason = e.what();
        const std::string prefix = "image: ";
        if (reason.rfind(prefix, 0) == 0) reason = reason.substr(prefix.size());
        return false;
    }
    const size_t pixels = static_cast<size_t>(rgba.width) * static_cast<size_t>(rgba.height);
    if (rgba.width <= 0 || rgba.height <= 0 || pixels > kMaxImagePixels) {
        reason = cat("expected an image of 1 to ", kMaxImagePixels, " pixels, got ", rgba.width, "x", rgba.height);
        return false;
    }
    out.width = rgba.width;
    out.height = rgba.height;
    out.rgb.resize(pixels * kRgb);
    for (size_t i = 0; i < pixels; ++i)
        for (size_t c = 0; c < kRgb; ++c)
            out.rgb[kRgb * i + c] = rgba.bits == 8 ? rgba.rgba8[4 * i + c]
                                                   : static_cast<uint8_t>((rgba.rgba16[4 * i + c] * 255u + 32767u) / 65535u);
    return true;
}

// glTF's base colour factor is linear; pages hold sRGB-encoded samples like
// the photos they come from (IEC 61966-2-1 transfer functions).
double linearToSrgb(double c) {
    c = std::clamp(c, 0.0, 1.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}
double srgbToLinear(double s) { return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4); }
uint8_t toByte(double unit) { return static_cast<uint8_t>(std::lround(std::clamp(unit, 0.0, 1.0) * 255.0)); }

// Texture colour times the linear factor, in linear light: one table per channel.
void modulate(RgbImage& page, const std::array<double, kRgb>& factor) {
    std::array<std::array<uint8_t, kLevels>, kRgb> table;
    for (size_t c = 0; c < kRgb; ++c)
        for (size_t v = 0; v < kLevels; ++v)
            table[c][v] = toByte(linearToSrgb(srgbToLinear(double(v) / 255.0) * factor[c]));
    for (size_t i = 0; i < page.rgb.size(); ++i) page.rgb[i] = table[i % kRgb][page.rgb[i]];
}

double unitFactor(double f) { return std::isfinite(f) ? std::clamp(f, 0.0, 1.0) : 1.0; }

}  // namespace

bool decodeGltfImage(tinygltf::Image* image, int index, std::string* err, std::string*, int, int,
                     const unsigned char* bytes, int size, void*) {
    if (image->bufferView >= 0) return true;  // decoded by PageTable, once its view is checked
    RgbImage rgb;
    std::string reason = "no data";
    if (size <= 0 || !decode(bytes, static_cast<size_t>(size), rgb, reason)) {
        if (err) *err += cat("image ", index, ": ", reason, "\n");
        return false;
    }
    image->width = rgb.width;
    image->height = rgb.height;
    image->component = kRgb;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image = std::move(rgb.rgb);
    return true;
}

PageSource PageTable::sourceFor(int material, const std::string& where, int& texCoord) const {
    texCoord = -1;
    PageSource s;
    if (material < 0) return s;
    if (static_cast<size_t>(material) >= gltf_.materials.size())
        throw Error(cat(where, "material ", material, " does not exist (", gltf_.materials.size(), " materials)"));
    const tinygltf::PbrMetallicRoughness& pbr = gltf_.materials[size_t(material)].pbrMetallicRoughness;
    const std::vector<double>& f = pbr.baseColorFactor;
    if (f.size() >= kRgb) {
        s.r = unitFactor(f[0]);
        s.g = unitFactor(f[1]);
        s.b = unitFactor(f[2]);
    }
    const int texture = pbr.baseColorTexture.index;
    if (texture < 0) return s;
    if (static_cast<size_t>(texture) >= gltf_.textures.size())
        throw Error(cat(where, "material ", material, ": texture ", texture, " does not exist (",
                        gltf_.textures.size(), " textures)"));
    s.image = gltf_.textures[size_t(texture)].source;
    if (s.image < 0 || static_cast<size_t>(s.image) >= gltf_.images.size())
        throw Error(cat(where, "texture ", texture, ": source image ", s.image,
                        " does not exist (images given only by extensions, e.g. KTX2 or WebP, are not supported)"));
    texCoord = pbr.baseColorTexture.texCoord;
    return s;
}

uint32_t PageTable::page(const PageSource& source) {
    auto [it, inserted] = index_.try_emplace(source, static_cast<uint32_t>(sources_.size()));
    if (inserted) sources_.push_back(source);
    return it->second;
}

RgbImage& PageTable::pixels(int index) {
    if (decoded_.empty()) decoded_.resize(gltf_.images.size());
    RgbImage& out = decoded_[size_t(index)];
    if (!out.rgb.empty()) return out;
    tinygltf::Image& image = gltf_.images[size_t(index)];
    const std::string at = cat(file_, ": image ", index, ": ");
    if (image.bufferView >= 0) {
        const ByteRange view = checkedBufferView(gltf_, image.bufferView, at);
        std::string reason;
        if (!decode(view.data, view.size, out, reason)) throw Error(at + reason);
    } else {
        // tinygltf only warns when an external image file is missing.
        if (image.image.empty()) throw Error(cat(at, "'", image.uri, "' could not be loaded"));
        out.width = image.width;
        out.height = image.height;
        out.rgb = std::move(image.image);
    }
    return out;
}

std::vector<RgbImage> PageTable::build() {
    // An image's last page takes its pixels instead of copying them.
    std::vector<size_t> usesLeft(gltf_.images.size(), 0);
    for (const PageSource& s : sources_)
        if (s.image >= 0) ++usesLeft[size_t(s.image)];
    std::vector<RgbImage> pages;
    for (const PageSource& s : sources_) {
        RgbImage page;
        if (s.image < 0) {
            page.width = page.height = 1;
            page.rgb = {toByte(linearToSrgb(s.r)), toByte(linearToSrgb(s.g)), toByte(linearToSrgb(s.b))};
        } else {
            RgbImage& source = pixels(s.image);
            page = --usesLeft[size_t(s.image)] == 0 ? std::move(source) : source;
            if (s.r != 1.0 || s.g != 1.0 || s.b != 1.0) modulate(page, {s.r, s.g, s.b});
        }
        pages.push_back(std::move(page));
    }
    return pages;
}

}  // namespace vktex::gltf_read
