#include "scene/mask.h"

#include "core/error.h"

namespace vktex {

size_t applyMask(Photo& photo, const std::filesystem::path& mask) {
    // loadPhoto expands grey to RGB(A), so the first channel is the mask value
    // whatever the file holds.
    const Photo m = loadPhoto(mask);
    if (m.width != photo.width || m.height != photo.height)
        throw Error(cat("mask ", mask.string(), " is ", m.width, "x", m.height, ", expected the photo's size ",
                        photo.width, "x", photo.height));
    const size_t pixels = static_cast<size_t>(photo.width) * static_cast<size_t>(photo.height);
    size_t masked = 0;
    for (size_t i = 0; i < pixels; ++i) {
        const bool zero = m.bits == 8 ? m.rgba8[4 * i] == 0 : m.rgba16[4 * i] == 0;
        if (!zero) continue;
        ++masked;
        if (photo.bits == 8)
            photo.rgba8[4 * i + 3] = 0;
        else
            photo.rgba16[4 * i + 3] = 0;
    }
    return masked;
}

}  // namespace vktex
