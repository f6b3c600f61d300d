// A textured model: the mesh as it leaves (or re-enters) the tool, with texture
// coordinates into atlas pages. What `vktex texture` writes (output/gltf_writer.h,
// output/obj_writer.h) and `vktex render` reads back (scene/textured_model_read.h).
//
// Frame: the world frame of the scene (Z up, COLMAP's). Writers convert to the
// file format's own convention (glTF: Y up); readers convert back.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace vktex {

// An 8-bit RGB image, row-major, top row first, 3 samples per pixel.
struct RgbImage {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;  // 3 * width * height
};

struct TexturedModel {
    // World position of local (0, 0, 0): positions are stored relative to it in
    // float so georeferenced coordinates (UTM) keep their precision.
    glm::dvec3 origin{0.0};
    // Per vertex; all three arrays have the same length. A mesh vertex used by
    // several charts appears once per chart (its UV differs).
    std::vector<glm::vec3> positions;  // relative to origin, world frame
    std::vector<glm::vec3> normals;    // unit, world frame
    // Texture coordinates normalized to the vertex's page: (0, 0) is the
    // top-left corner of the image's first pixel, (1, 1) the bottom-right
    // corner of its last (glTF's convention; v grows downwards).
    std::vector<glm::vec2> uvs;
    // One primitive per atlas page, all faces textured from that page.
    struct Primitive {
        uint32_t page = 0;              // index into pages
        std::vector<uint32_t> indices;  // 3 per triangle, into the vertex arrays
    };
    std::vector<Primitive> primitives;
    std::vector<RgbImage> pages;
    // Informative name written into the file (glTF asset.generator, OBJ comment).
    std::string generator = "vktex";
};

// Checks the invariants writers and the renderer rely on (array sizes equal,
// indices in range and a multiple of 3, page indices in range, page images
// non-empty with 3 * w * h samples, finite origin, positions, normals and
// UVs); throws vktex::Error naming the first violation (e.g. "primitive 0:
// index 7 at position 12 out of range (5 vertices)").
void validateTexturedModel(const TexturedModel& model);

}  // namespace vktex
