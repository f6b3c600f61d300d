#include "scene/jpeg_decode.h"

#include <csetjmp>
#include <cstdio>
#include <memory>
#include <string>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include "core/error.h"

namespace vktex {
namespace {

// libjpeg reports errors through a callback that must not return: it jumps
// back to decodeJpegRgba, which then throws. The first warning is kept too.
struct ErrorManager {
    jpeg_error_mgr base{};
    std::jmp_buf jump{};
    std::string message;
};

std::string formatMessage(j_common_ptr info) {
    char text[JMSG_LENGTH_MAX] = {};
    (*info->err->format_message)(info, text);
    return text;
}

void onError(j_common_ptr info) {
    auto* err = reinterpret_cast<ErrorManager*>(info->err);
    err->message = formatMessage(info);
    std::longjmp(err->jump, 1);
}

void onMessage(j_common_ptr info, int level) {
    // level -1: a warning (corrupt data, premature end of file); >= 0: trace.
    auto* err = reinterpret_cast<ErrorManager*>(info->err);
    if (level < 0 && err->message.empty()) err->message = formatMessage(info);
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

JpegDecode decodeJpegRgba(const std::filesystem::path& file, std::vector<uint8_t>& rgba, int& width, int& height) {
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(file.c_str(), "rb"));
    // Not readable or not a JPEG (no FF D8 FF start-of-image marker): the
    // caller's general reader names the reason.
    unsigned char magic[3] = {};
    if (!f || std::fread(magic, 1, 3, f.get()) != 3 || magic[0] != 0xFF || magic[1] != 0xD8 || magic[2] != 0xFF ||
        std::fseek(f.get(), 0, SEEK_SET) != 0)
        return JpegDecode::NotHandled;
    jpeg_decompress_struct info{};
    ErrorManager err;
    info.err = jpeg_std_error(&err.base);
    err.base.error_exit = onError;
    err.base.emit_message = onMessage;
    // Everything below that libjpeg can fail in sits between setjmp and
    // jpeg_destroy_decompress and owns nothing a longjmp would skip: the
    // message string, the file and the output vector live outside it.
    if (setjmp(err.jump)) {
        jpeg_destroy_decompress(&info);
        throw Error(cat(file.string(), ": cannot decode image: ", err.message));
    }
    jpeg_create_decompress(&info);
    jpeg_stdio_src(&info, f.get());
    jpeg_read_header(&info, TRUE);
    const J_COLOR_SPACE space = info.jpeg_color_space;
    if (space != JCS_GRAYSCALE && space != JCS_YCbCr && space != JCS_RGB) {
        jpeg_destroy_decompress(&info);
        return JpegDecode::NotHandled;
    }
    info.out_color_space = JCS_EXT_RGBA;  // grey, YCbCr and RGB all convert; alpha filled with 255
    jpeg_start_decompress(&info);
    const size_t row_bytes = size_t{info.output_width} * 4;
    rgba.resize(row_bytes * info.output_height);
    while (info.output_scanline < info.output_height) {
        JSAMPROW row = rgba.data() + row_bytes * info.output_scanline;
        jpeg_read_scanlines(&info, &row, 1);
    }
    jpeg_finish_decompress(&info);
    width = static_cast<int>(info.output_width);
    height = static_cast<int>(info.output_height);
    jpeg_destroy_decompress(&info);
    if (!err.message.empty()) throw Error(cat(file.string(), ": cannot decode image: ", err.message));
    return JpegDecode::Done;
}

}  // namespace vktex
