// Photo files: header probing and decoding to RGBA, for the scene's photos and
// masks. The codecs and their rules live in image/ (image/image_file.h): PNG
// and 8-bit JPEG natively, every other format through the OpenImageIO module;
// the engine relies on JPEG, PNG and TIFF (8- and 16-bit). Pixels are never
// colour managed and EXIF orientation is NOT applied: a photo is the stored
// raster, exactly as COLMAP saw it.
//
// Every function throws vktex::Error naming the file and the reason on failure
// (missing file, not an image, truncated data, unsupported layout).
#pragma once

#include <filesystem>

#include "image/image_file.h"
#include "image/rgba_image.h"

namespace vktex {

// What a photo file's header says (image/rgba_image.h).
using PhotoHeader = ImageHeader;
// A decoded photo: RGBA, 8 or 16 bits (image/rgba_image.h has the layout).
using Photo = RgbaImage;

// Opens only the file header (no pixel decode), so it is cheap for large JPEGs.
PhotoHeader readPhotoHeader(const std::filesystem::path& file);

// Decodes the first subimage of a file (JPEG, PNG, TIFF incl. 16-bit, ...).
// The result does not depend on any thread count.
Photo loadPhoto(const std::filesystem::path& file);
// The same into `photo`, reusing its buffers' capacity (a stream of photos of
// one size then allocates once).
void loadPhotoInto(const std::filesystem::path& file, Photo& photo);
// Halves a decoded photo in place: each pixel the mean of a 2 x 2 block
// (rounded; a last odd row or column averages what it has), ceil(w / 2) x
// ceil(h / 2); masked (alpha 0) where any pixel of its block is. 16-bit
// photos become 8-bit (as the texel passes read them).
void reducePhoto(Photo& photo);

}  // namespace vktex
