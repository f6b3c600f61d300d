#include "image/jpeg_decode.h"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include "core/error.h"

namespace vktex {
namespace {

// libjpeg reports errors through a callback that must not return: it jumps
// back to decode(), which then throws. The first warning is kept too.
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
using File = std::unique_ptr<std::FILE, FileCloser>;

// A file (read from its start) or bytes in memory.
struct Source {
    std::FILE* file = nullptr;
    const unsigned char* bytes = nullptr;
    size_t size = 0;
};

// Opens `file` when it starts with a JPEG marker; null otherwise (the caller's
// general reader then names the reason).
File openJpeg(const std::filesystem::path& file) {
    File f(std::fopen(file.c_str(), "rb"));
    unsigned char magic[3] = {};
    if (!f || std::fread(magic, 1, 3, f.get()) != 3 || !hasJpegMagic(magic, 3) || std::fseek(f.get(), 0, SEEK_SET) != 0)
        return nullptr;
    return f;
}

// Everything libjpeg can fail in sits between setjmp and
// jpeg_destroy_decompress and owns nothing a longjmp would skip: the message
// string, the file and the output vector live outside it. With `rgba` null
// only the header is read (into `header`).
JpegDecode decode(const Source& source, const std::string& what, std::vector<uint8_t>* rgba, int& width, int& height,
                  ImageHeader* header, int reduce = 1) {
    jpeg_decompress_struct info{};
    ErrorManager err;
    info.err = jpeg_std_error(&err.base);
    err.base.error_exit = onError;
    err.base.emit_message = onMessage;
    if (setjmp(err.jump)) {
        jpeg_destroy_decompress(&info);
        throw Error(cat(what, ": cannot decode image: ", err.message));
    }
    jpeg_create_decompress(&info);
    if (source.file)
        jpeg_stdio_src(&info, source.file);
    else
        jpeg_mem_src(&info, source.bytes, static_cast<unsigned long>(source.size));
    jpeg_read_header(&info, TRUE);
    const J_COLOR_SPACE space = info.jpeg_color_space;
    if ((space != JCS_GRAYSCALE && space != JCS_YCbCr && space != JCS_RGB) || info.data_precision != 8) {
        jpeg_destroy_decompress(&info);
        return JpegDecode::NotHandled;
    }
    if (!rgba) {
        header->width = static_cast<int>(info.image_width);
        header->height = static_cast<int>(info.image_height);
        header->channels = info.num_components;
        header->bits_per_channel = info.data_precision;
        jpeg_destroy_decompress(&info);
        return JpegDecode::Done;
    }
    info.out_color_space = JCS_EXT_RGBA;  // grey, YCbCr and RGB all convert; alpha filled with 255
    info.scale_num = 1;
    info.scale_denom = static_cast<unsigned int>(reduce);
    jpeg_start_decompress(&info);
    const size_t row_bytes = size_t{info.output_width} * 4;
    rgba->resize(row_bytes * info.output_height);
    while (info.output_scanline < info.output_height) {
        JSAMPROW row = rgba->data() + row_bytes * info.output_scanline;
        jpeg_read_scanlines(&info, &row, 1);
    }
    jpeg_finish_decompress(&info);
    width = static_cast<int>(info.output_width);
    height = static_cast<int>(info.output_height);
    jpeg_destroy_decompress(&info);
    if (!err.message.empty()) throw Error(cat(what, ": cannot decode image: ", err.message));
    return JpegDecode::Done;
}

}  // namespace

bool hasJpegMagic(const unsigned char* bytes, size_t size) {
    return size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}

JpegDecode decodeJpegRgba(const std::filesystem::path& file, std::vector<uint8_t>& rgba, int& width, int& height) {
    const File f = openJpeg(file);
    if (!f) return JpegDecode::NotHandled;
    return decode(Source{f.get(), nullptr, 0}, file.string(), &rgba, width, height, nullptr);
}

JpegDecode decodeJpegRgbaReduced(const std::filesystem::path& file, int reduce, std::vector<uint8_t>& rgba, int& width,
                                 int& height) {
    if (reduce != 1 && reduce != 2 && reduce != 4 && reduce != 8)
        throw Error(cat(file.string(), ": a JPEG decodes at 1/1, 1/2, 1/4 or 1/8 of its size, not 1/", reduce));
    const File f = openJpeg(file);
    if (!f) return JpegDecode::NotHandled;
    return decode(Source{f.get(), nullptr, 0}, file.string(), &rgba, width, height, nullptr, reduce);
}

JpegDecode decodeJpegRgba(const unsigned char* bytes, size_t size, const std::string& what, std::vector<uint8_t>& rgba,
                          int& width, int& height) {
    if (!hasJpegMagic(bytes, size)) return JpegDecode::NotHandled;
    return decode(Source{nullptr, bytes, size}, what, &rgba, width, height, nullptr);
}

JpegDecode readJpegHeader(const std::filesystem::path& file, ImageHeader& header) {
    const File f = openJpeg(file);
    if (!f) return JpegDecode::NotHandled;
    int unused_w = 0, unused_h = 0;
    return decode(Source{f.get(), nullptr, 0}, file.string(), nullptr, unused_w, unused_h, &header);
}

}  // namespace vktex
