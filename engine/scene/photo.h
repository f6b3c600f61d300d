// Photo file I/O: header probing, decoding to RGBA, and atomic image writing.
//
// Backed by OpenImageIO (only in photo.cpp; JPEG decoding by libjpeg-turbo,
// scene/jpeg_decode.h), so any format it reads works; the
// engine relies on JPEG, PNG and TIFF (8- and 16-bit). Pixels are never colour
// managed and EXIF orientation is NOT applied: a photo is the stored raster,
// exactly as COLMAP saw it.
//
// Every function throws vktex::Error naming the file and OpenImageIO's reason
// on failure (missing file, not an image, truncated data, unsupported layout).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace vktex {

// What a file header says, without decoding any pixel.
struct PhotoHeader {
    int width = 0;             // pixels, of the stored raster (no EXIF rotation)
    int height = 0;
    int channels = 0;          // as stored: 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA, ...
    int bits_per_channel = 0;  // significant bits per stored sample (8, 12, 16, 32 ...)
};

// Opens only the file header (no pixel decode), so it is cheap for large JPEGs.
PhotoHeader readPhotoHeader(const std::filesystem::path& file);

// A decoded photo: always 4 channels RGBA, interleaved, row-major, top row first
// (row y starts at index 4 * width * y). Exactly one of the two vectors is
// filled, according to `bits`:
//   bits == 8  : rgba8,  4 * width * height samples (8-bit sources)
//   bits == 16 : rgba16, 4 * width * height samples (16-bit sources, and float /
//                other wide sources converted to [0, 65535] with clamping)
// Grey sources are expanded to R = G = B; a missing alpha is the maximum value
// (255 or 65535). Alpha is straight (not premultiplied): samples are as stored.
// Channels beyond the fourth are dropped.
struct Photo {
    int width = 0, height = 0;
    int bits = 8;
    std::vector<uint8_t> rgba8;
    std::vector<uint16_t> rgba16;
};

// Decodes the first subimage of a file (JPEG, PNG, TIFF incl. 16-bit, ...).
// The result does not depend on the OpenImageIO thread count. 8-bit grey,
// YCbCr and RGB JPEGs go through libjpeg-turbo directly (scene/jpeg_decode.h),
// same pixels, half the time.
Photo loadPhoto(const std::filesystem::path& file);
// The same into `photo`, reusing its buffers' capacity (a stream of photos of
// one size then allocates once).
void loadPhotoInto(const std::filesystem::path& file, Photo& photo);

// Writes a `width` x `height` image of `channels` (1..4) interleaved samples of
// `bits` (8 -> uint8_t, 16 -> uint16_t) per sample, row-major, top row first,
// tightly packed, straight (not premultiplied) alpha where channels is 2 or 4;
// `data` is only read. Formats without alpha (JPEG) drop it. The format follows the extension of
// `file` (.png, .tif, .jpg, ...). The write is atomic: the image goes to a
// temporary file in the same directory which is then renamed over `file`, so a
// reader never sees a partial image and a failure leaves any old file intact.
// The directory must already exist.
void writeImageFile(const std::filesystem::path& file, int width, int height, int channels,
                    int bits, const void* data);

}  // namespace vktex
