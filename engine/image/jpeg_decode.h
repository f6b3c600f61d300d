// Baseline and progressive 8-bit JPEG decoding straight to RGBA with
// libjpeg-turbo, from a file or from memory. This is the photo path (the
// pipeline decodes each photo twice per job) and the embedded-page path of
// glTF files. Against OpenImageIO's reader (the same libjpeg-turbo underneath)
// it skips the RGB scanline copy and the in-place RGB -> RGBA widening, and it
// decodes into the caller's buffer, so a stream of same-size photos reuses one
// allocation instead of faulting in 25 MB of fresh pages per photo. The pixels
// are those OpenImageIO gives (same IDCT, same upsampling; tested).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "image/rgba_image.h"

namespace vktex {

enum class JpegDecode { Done, NotHandled };

// Decodes `file` into `rgba` (resized to 4 * width * height; its capacity is
// reused), alpha 255, and sets width and height. NotHandled (nothing touched)
// for a file that cannot be opened or does not start with a JPEG marker, and
// for colour spaces other than grey, YCbCr and RGB (CMYK, YCCK) or samples of
// more than 8 bits: the caller leaves those to OpenImageIO. Throws vktex::Error
// naming the file and libjpeg's message for anything libjpeg reports, warnings
// included (a truncated or corrupt photo is not textured from).
JpegDecode decodeJpegRgba(const std::filesystem::path& file, std::vector<uint8_t>& rgba, int& width, int& height);
// The same at 1 / `reduce` of the size (1, 2, 4 or 8; libjpeg's scaled
// inverse DCT: each output pixel stands for a reduce x reduce block of the
// full image, ceil(width / reduce) x ceil(height / reduce) pixels), for a
// fraction of the decoding work.
JpegDecode decodeJpegRgbaReduced(const std::filesystem::path& file, int reduce, std::vector<uint8_t>& rgba, int& width,
                                 int& height);

// The same from `size` bytes in memory; errors name `what` (e.g. "image 2").
JpegDecode decodeJpegRgba(const unsigned char* bytes, size_t size, const std::string& what, std::vector<uint8_t>& rgba,
                          int& width, int& height);

// The header only (size, components, sample precision); NotHandled as above.
JpegDecode readJpegHeader(const std::filesystem::path& file, ImageHeader& header);

// Whether `size` bytes start with a JPEG start-of-image marker (FF D8 FF).
bool hasJpegMagic(const unsigned char* bytes, size_t size);

}  // namespace vktex
