// Baseline and progressive 8-bit JPEG decoding straight to RGBA with
// libjpeg-turbo: the photo path the pipeline takes 22 times per sceaux job.
// Against OpenImageIO's reader (the same libjpeg-turbo underneath) it skips
// the RGB scanline copy and the in-place RGB -> RGBA widening, and it decodes
// into the caller's buffer, so a stream of same-size photos reuses one
// allocation instead of faulting in 25 MB of fresh pages per photo. The pixels
// are those OpenImageIO gives (same IDCT, same upsampling).
//
// Only photo.cpp calls this; everything else reads photos through loadPhoto.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace vktex {

enum class JpegDecode { Done, NotHandled };

// Decodes `file` into `rgba` (resized to 4 * width * height; its capacity is
// reused), alpha 255, and sets width and height. NotHandled (nothing touched)
// for a file that cannot be opened or does not start with a JPEG marker, and
// for colour spaces other than grey, YCbCr and RGB (CMYK, YCCK): the caller
// leaves those to OpenImageIO. Throws vktex::Error naming the file and
// libjpeg's message for anything libjpeg reports, warnings included (a
// truncated or corrupt photo is not textured from).
JpegDecode decodeJpegRgba(const std::filesystem::path& file, std::vector<uint8_t>& rgba, int& width, int& height);

}  // namespace vktex
