// The interface between the engine and libvktex_oiio.so, the module that
// reads and writes the image formats the engine has no codec of its own for
// (TIFF, EXR, CMYK JPEG, 16-bit JPEG output, ...) through OpenImageIO.
//
// Why a module: OpenImageIO links about 260 shared libraries (OpenVDB, GDAL,
// DICOM, codecs). Linked into the executable they are all loaded and
// relocated at start-up, which costs every vktex process about 130 MB of
// resident memory and 0.4 s, although a job on JPEG photos with PNG output
// never calls OpenImageIO. The module is opened on the first call that needs
// it (image/oiio_plugin.h). It is built with the engine, by the same compiler,
// so the C++ types below cross the boundary safely; errors come back as text,
// never as exceptions.
#pragma once

#include <string>

#include "image/rgba_image.h"

namespace vktex::oiio {

inline constexpr int kPluginApiVersion = 1;

// Each function returns an empty string on success, else the reason (one line).
struct PluginApi {
    int version = kPluginApiVersion;
    std::string (*read_header)(const std::string& path, ImageHeader& header) = nullptr;
    std::string (*read_rgba)(const std::string& path, RgbaImage& image) = nullptr;
    // Writes `temp_path` in the format `final_name`'s extension names.
    std::string (*write)(const std::string& final_name, const std::string& temp_path, int width, int height,
                         int channels, int bits, const void* data) = nullptr;
};

}  // namespace vktex::oiio

// The module's one exported symbol.
extern "C" const vktex::oiio::PluginApi* vktex_oiio_plugin();
inline constexpr const char* kVktexOiioPluginSymbol = "vktex_oiio_plugin";
