#include "scene/photo.h"

namespace vktex {

PhotoHeader readPhotoHeader(const std::filesystem::path& file) { return readImageHeader(file); }

Photo loadPhoto(const std::filesystem::path& file) {
    Photo p;
    readImageInto(file, p);
    return p;
}

void loadPhotoInto(const std::filesystem::path& file, Photo& photo) { readImageInto(file, photo); }

}  // namespace vktex
