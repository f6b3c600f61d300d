// Image files in and out: the one entry point the rest of the engine uses.
//
// PNG (image/png_decode.h, image/png_encode.h) and 8-bit grey/YCbCr/RGB JPEG
// (image/jpeg_decode.h, image/jpeg_encode.h) are handled here; every other
// format (TIFF, EXR, CMYK JPEG, 16-bit samples into JPEG, ...) goes to the
// OpenImageIO module (image/oiio_plugin.h), which is only opened when such a
// file comes along. Pixels are never colour managed and EXIF orientation is
// NOT applied: a photo is the stored raster, exactly as COLMAP saw it.
//
// Every function throws vktex::Error naming the file and the reason on failure
// (missing file, not an image, truncated data, unsupported layout).
#pragma once

#include <filesystem>

#include "image/rgba_image.h"

namespace vktex {

// Opens only the file header (no pixel decode), so it is cheap for large JPEGs.
ImageHeader readImageHeader(const std::filesystem::path& file);

// Decodes the first subimage of a file into `image` (rgba_image.h's rules),
// reusing its buffers' capacity, so a stream of photos of one size allocates
// once. The result does not depend on any thread count.
void readImageInto(const std::filesystem::path& file, RgbaImage& image);

// Writes a `width` x `height` image of `channels` (1..4) interleaved samples of
// `bits` (8 -> uint8_t, 16 -> uint16_t) per sample, row-major, top row first,
// tightly packed, straight (not premultiplied) alpha where channels is 2 or 4;
// `data` is only read. Formats without alpha (JPEG) drop it; JPEG is written at
// quality 98. The format follows the extension of `file` (.png, .jpg, .tif,
// ...). The write is atomic: the image goes to a temporary file in the same
// directory which is then renamed over `file`, so a reader never sees a
// partial image and a failure leaves any old file intact. The directory must
// already exist.
void writeImageFile(const std::filesystem::path& file, int width, int height, int channels, int bits,
                    const void* data);

}  // namespace vktex
