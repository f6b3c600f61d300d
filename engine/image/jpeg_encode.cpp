#include "image/jpeg_encode.h"

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <string>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include "core/error.h"

namespace vktex {
namespace {

struct ErrorManager {
    jpeg_error_mgr base{};
    std::jmp_buf jump{};
    char message[JMSG_LENGTH_MAX] = {};
};

void onError(j_common_ptr info) {
    auto* err = reinterpret_cast<ErrorManager*>(info->err);
    (*info->err->format_message)(info, err->message);
    std::longjmp(err->jump, 1);
}

// Everything libjpeg can fail in sits between setjmp and the destroy call and
// owns nothing a longjmp would skip; jpeg_mem_dest's buffer is malloc'ed by
// libjpeg and freed by the caller. Returns the error text, empty on success.
std::string compress(const uint8_t* pixels, int width, int height, int channels, int quality, unsigned char** buffer,
                     unsigned long* size) {
    jpeg_compress_struct info{};
    ErrorManager err;
    info.err = jpeg_std_error(&err.base);
    err.base.error_exit = onError;
    if (setjmp(err.jump)) {
        jpeg_destroy_compress(&info);
        return err.message;
    }
    jpeg_create_compress(&info);
    jpeg_mem_dest(&info, buffer, size);
    info.image_width = static_cast<JDIMENSION>(width);
    info.image_height = static_cast<JDIMENSION>(height);
    info.input_components = channels;
    info.in_color_space = channels == 1 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_set_defaults(&info);
    jpeg_set_quality(&info, quality, TRUE);
    info.optimize_coding = TRUE;
    jpeg_start_compress(&info, TRUE);
    const size_t row_bytes = size_t(width) * size_t(channels);
    while (info.next_scanline < info.image_height) {
        auto* row = const_cast<JSAMPROW>(pixels + row_bytes * info.next_scanline);
        jpeg_write_scanlines(&info, &row, 1);
    }
    jpeg_finish_compress(&info);
    jpeg_destroy_compress(&info);
    return {};
}

}  // namespace

std::vector<uint8_t> encodeJpeg(const uint8_t* pixels, int width, int height, int channels, int quality) {
    if (width <= 0 || height <= 0 || (channels != 1 && channels != 3) || !pixels || width > 65500 || height > 65500)
        throw Error(cat("JPEG encoder: expected 1 to 65500 pixels a side, 1 or 3 channels and pixel data, got ", width,
                        "x", height, ", ", channels, " channels", pixels ? "" : ", no data"));
    if (quality < 1 || quality > 100) throw Error(cat("JPEG encoder: quality must be 1..100, got ", quality));
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    const std::string reason = compress(pixels, width, height, channels, quality, &buffer, &size);
    std::vector<uint8_t> out;
    if (reason.empty()) out.assign(buffer, buffer + size);
    std::free(buffer);
    if (!reason.empty()) throw Error(cat("JPEG encoder: ", reason));
    return out;
}

}  // namespace vktex
