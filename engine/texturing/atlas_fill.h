// The atlas after sampling, finished on the CPU: holes filled, gutters
// dilated, alpha codes dropped.
//
// Input texels are packed RGBA8 (R in the low byte) as the texel sampler
// leaves them (texturing/texel_sampler.h), the alpha byte a code:
//   0                 free: no face owns the texel
//   kAlphaUnsampled   owned, but no photo saw its point (occluded in every
//                     candidate, masked, outside every photo)
//   >= kAlphaSampled  sampled (the value ranks the photo; any value is "done")
// Steps, each deterministic (whole-image sweeps reading the previous sweep):
//  1. Holes: unsampled texels take the mean of their sampled-or-filled
//     4-neighbours, sweep after sweep, until none is left or no sweep changes
//     anything; what is left (unsampled areas with no sampled texel around)
//     takes the colour of its owner face from `face_colours`.
//  2. Dilation: `dilate_rings` rings of free texels around filled ones take
//     the mean of their filled 4-neighbours (keeps mipmaps and bilinear
//     filtering of chart borders from reaching the background).
//  3. Every other free texel becomes `background`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_raster.h"
#include "scene/textured_model.h"

namespace vktex {

inline constexpr uint8_t kAlphaUnsampled = 1;
inline constexpr uint8_t kAlphaSampled = 2;

struct AtlasFillOptions {
    int dilate_rings = 4;
    glm::u8vec3 background{0, 0, 0};
};

struct AtlasFillReport {
    size_t sampled_texels = 0;    // owned texels with a photo sample
    size_t hole_texels = 0;       // owned texels filled in step 1
    size_t face_colour_texels = 0;  // of those, given their face's colour
    size_t dilated_texels = 0;    // step 2
};

// `texels`: page.width * page.height packed RGBA8; `page`: the owner map of the
// same page (for face colours); `face_colours` per mesh face, 0..1 (used only
// for step 1's remainder). Throws vktex::Error if sizes disagree, dilate_rings
// is negative, or a texel left to step 1's remainder has no valid owner face.
RgbImage finishAtlasPage(const std::vector<uint32_t>& texels, const AtlasPageMap& page,
                         const std::vector<glm::vec3>& face_colours, const AtlasFillOptions& options,
                         AtlasFillReport& report);

// Colours for faces no photo sees: diffused over the face adjacency from the
// faces that have one (`known[f]` true). Breadth-first by rings: each unknown
// face adjacent to known (or already assigned) faces takes the mean of those,
// ring by ring, in ascending face order; a ring reads only the faces known or
// assigned before it, never its own. Faces in components without any known
// face get `fallback`. Returns one colour per face (known ones unchanged).
// Throws vktex::Error if sizes disagree or a neighbour index is out of range.
std::vector<glm::vec3> diffuseFaceColours(const FaceAdjacency& adjacency, const std::vector<glm::vec3>& colours,
                                          const std::vector<uint8_t>& known, glm::vec3 fallback);

}  // namespace vktex
