// Internal to readTexturedModel (not part of the public API): glTF materials
// and images -> TexturedModel pages. Includes tiny_gltf.h, so only .cpp files
// include this.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <tiny_gltf.h>

#include "scene/textured_model.h"

namespace vktex::gltf_read {

// tinygltf's image callback (TinyGLTF::SetImageLoader): decodes PNG/JPEG
// images given by URI with the engine's PNG and JPEG decoders (image/) to 8-bit RGB in image->image. Images in
// buffer views are left alone; PageTable decodes them once their view is checked.
bool decodeGltfImage(tinygltf::Image* image, int index, std::string* err, std::string* warn, int reqWidth,
                     int reqHeight, const unsigned char* bytes, int size, void* userData);

// What a primitive is drawn with: a texture image modulated by the material's
// linear base colour factor, or the factor alone.
struct PageSource {
    int image = -1;  // into gltf.images; -1: a 1x1 page of the factor
    double r = 1.0, g = 1.0, b = 1.0;
    auto operator<=>(const PageSource&) const = default;
};

class PageTable {
public:
    // `gltf` must outlive the table; its decoded images are moved out by build().
    PageTable(tinygltf::Model& gltf, const std::string& file) : gltf_(gltf), file_(file) {}

    // The page source of a material (-1: none, white); `texCoord` receives the
    // TEXCOORD set of its base colour texture, or -1 when it has none. Throws
    // vktex::Error starting with `where` for a dangling material/texture/image.
    PageSource sourceFor(int material, const std::string& where, int& texCoord) const;
    // The page index of `source`, assigned in order of first request.
    uint32_t page(const PageSource& source);
    // The pages in index order, as sRGB 8-bit RGB. Throws vktex::Error naming
    // the file and image when an image cannot be loaded or decoded.
    std::vector<RgbImage> build();

private:
    RgbImage& pixels(int image);

    tinygltf::Model& gltf_;
    std::string file_;
    std::map<PageSource, uint32_t> index_;
    std::vector<PageSource> sources_;
    std::vector<RgbImage> decoded_;
};

}  // namespace vktex::gltf_read
