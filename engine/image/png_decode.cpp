#include "image/png_decode.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "core/error.h"

namespace vktex {
namespace {

// More pixels than this are refused before anything is allocated: 2^30 is
// four times a 16384 x 16384 page.
constexpr size_t kMaxPixels = size_t{1} << 30;
constexpr size_t kSignatureBytes = 8;

// libpng's error callback must not return: it records the reason and jumps
// back to read(), which returns it. Warnings (an sRGB profile libpng
// dislikes, say) do not change the samples and are ignored.
struct ErrorState {
    std::jmp_buf jump{};
    char message[256] = {};
};

void onError(png_structp png, png_const_charp message) {
    auto* state = static_cast<ErrorState*>(png_get_error_ptr(png));
    std::snprintf(state->message, sizeof state->message, "%s", message ? message : "unknown libpng error");
    std::longjmp(state->jump, 1);
}

void onWarning(png_structp, png_const_charp) {}

struct MemoryReader {
    const unsigned char* bytes = nullptr;
    size_t size = 0;
    size_t offset = 0;
};

void readFromMemory(png_structp png, png_bytep out, size_t length) {
    auto* r = static_cast<MemoryReader*>(png_get_io_ptr(png));
    if (length > r->size - r->offset) png_error(png, "unexpected end of data");
    std::memcpy(out, r->bytes + r->offset, length);
    r->offset += length;
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// A file (its signature already read) or bytes in memory.
struct Source {
    std::FILE* file = nullptr;
    MemoryReader* memory = nullptr;
};

// Everything libpng can fail in sits between setjmp and the destroy call and
// owns nothing a longjmp would skip: the pixels and the row pointers belong to
// the caller. With `image` null only the header is read. Returns the error
// text, empty on success.
std::string read(const Source& source, ImageHeader& header, RgbaImage* image, std::vector<png_bytep>& rows) {
    ErrorState state;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, onError, onWarning);
    if (!png) return "cannot create a libpng reader";
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        return "cannot create a libpng reader";
    }
    if (setjmp(state.jump)) {
        png_destroy_read_struct(&png, &info, nullptr);
        return state.message;
    }
    if (source.file) {
        png_init_io(png, source.file);
    } else {
        png_set_read_fn(png, source.memory, readFromMemory);
    }
    png_set_sig_bytes(png, static_cast<int>(kSignatureBytes));
    png_read_info(png, info);
    png_uint_32 width = 0, height = 0;
    int depth = 0, colour = 0, interlace = 0;
    png_get_IHDR(png, info, &width, &height, &depth, &colour, &interlace, nullptr, nullptr);
    const bool palette = colour == PNG_COLOR_TYPE_PALETTE;
    const bool trns = png_get_valid(png, info, PNG_INFO_tRNS) != 0;
    header.width = static_cast<int>(width);
    header.height = static_cast<int>(height);
    header.channels = palette ? (trns ? 4 : 3) : png_get_channels(png, info) + (trns ? 1 : 0);
    header.bits_per_channel = palette ? 8 : depth;
    if (!image) {
        png_destroy_read_struct(&png, &info, nullptr);
        return {};
    }
    if (size_t{width} * height > kMaxPixels) png_error(png, "image too large (more than 2^30 pixels)");
    if (palette) png_set_palette_to_rgb(png);
    if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (trns) png_set_tRNS_to_alpha(png);
    if (!(colour & PNG_COLOR_MASK_COLOR)) png_set_gray_to_rgb(png);
    const bool wide = depth == 16;
    if (!(colour & PNG_COLOR_MASK_ALPHA) && !trns) png_set_filler(png, wide ? 0xffff : 0xff, PNG_FILLER_AFTER);
    if (wide) png_set_swap(png);  // PNG stores big-endian samples; the host's uint16_t is little-endian
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    const size_t row_bytes = size_t{width} * 4 * (wide ? 2 : 1);
    if (png_get_rowbytes(png, info) != row_bytes) png_error(png, "unexpected row layout after expansion to RGBA");
    image->width = static_cast<int>(width);
    image->height = static_cast<int>(height);
    image->bits = wide ? 16 : 8;
    unsigned char* base = nullptr;
    if (wide) {
        image->rgba16.resize(size_t{width} * height * 4);
        image->rgba8.clear();
        base = reinterpret_cast<unsigned char*>(image->rgba16.data());
    } else {
        image->rgba8.resize(size_t{width} * height * 4);
        image->rgba16.clear();
        base = image->rgba8.data();
    }
    rows.resize(height);
    for (png_uint_32 y = 0; y < height; ++y) rows[y] = base + row_bytes * y;
    png_read_image(png, rows.data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return {};
}

File openPng(const std::filesystem::path& file) {
    File f(std::fopen(file.c_str(), "rb"));
    unsigned char magic[kSignatureBytes] = {};
    if (!f || std::fread(magic, 1, kSignatureBytes, f.get()) != kSignatureBytes || !hasPngMagic(magic, kSignatureBytes))
        return nullptr;
    return f;  // positioned after the signature, as png_set_sig_bytes says
}

}  // namespace

bool hasPngMagic(const unsigned char* bytes, size_t size) {
    return size >= kSignatureBytes && png_sig_cmp(bytes, 0, kSignatureBytes) == 0;
}

PngDecode decodePng(const std::filesystem::path& file, RgbaImage& image) {
    const File f = openPng(file);
    if (!f) return PngDecode::NotHandled;
    ImageHeader header;
    std::vector<png_bytep> rows;
    const std::string reason = read(Source{f.get(), nullptr}, header, &image, rows);
    if (!reason.empty()) throw Error(cat(file.string(), ": cannot decode image: ", reason));
    return PngDecode::Done;
}

PngDecode readPngHeader(const std::filesystem::path& file, ImageHeader& header) {
    const File f = openPng(file);
    if (!f) return PngDecode::NotHandled;
    std::vector<png_bytep> rows;
    const std::string reason = read(Source{f.get(), nullptr}, header, nullptr, rows);
    if (!reason.empty()) throw Error(cat(file.string(), ": cannot read image: ", reason));
    return PngDecode::Done;
}

PngDecode decodePng(const unsigned char* bytes, size_t size, const std::string& what, RgbaImage& image) {
    if (!hasPngMagic(bytes, size)) return PngDecode::NotHandled;
    MemoryReader memory{bytes, size, kSignatureBytes};
    ImageHeader header;
    std::vector<png_bytep> rows;
    const std::string reason = read(Source{nullptr, &memory}, header, &image, rows);
    if (!reason.empty()) throw Error(cat(what, ": cannot decode image: ", reason));
    return PngDecode::Done;
}

}  // namespace vktex
