// PNG decoding with libpng, from a file or from memory, to RGBA (8- or 16-bit,
// rgba_image.h's rules): masks, PNG photos, the pages of textured models and
// the engine's own visibility images. Samples are as stored: no gamma or
// colour-space conversion, no premultiplication. Palette images expand to
// RGB(A), low-bit grey scales to 8 bits, tRNS becomes alpha, interlaced files
// are de-interlaced.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "image/rgba_image.h"

namespace vktex {

enum class PngDecode { Done, NotHandled };

// NotHandled (nothing touched) when the file cannot be opened or does not start
// with the PNG signature; throws vktex::Error naming the file and libpng's
// reason for anything else (truncated data, bad CRC, ...).
PngDecode decodePng(const std::filesystem::path& file, RgbaImage& image);
PngDecode readPngHeader(const std::filesystem::path& file, ImageHeader& header);

// The same from memory; errors name `what` (e.g. "image 2").
PngDecode decodePng(const unsigned char* bytes, size_t size, const std::string& what, RgbaImage& image);

// Whether `size` bytes start with the 8-byte PNG signature.
bool hasPngMagic(const unsigned char* bytes, size_t size);

}  // namespace vktex
