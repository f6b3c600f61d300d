// Private to the renderer: bilinear sampling of an atlas page.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "scene/textured_model.h"

namespace vktex::render_detail {

// The page's colour at normalized `uv` ((0, 0) the top-left corner of the first
// texel, (1, 1) the bottom-right corner of the last; texel centres at
// half-integers in texel units), bilinear between the four nearest texel
// centres, clamped to the edge, rounded to nearest. Where the four texels are
// equal the result is exactly their colour. `page` must be non-empty with
// 3 * width * height samples; a non-finite uv samples texel (0, 0).
glm::u8vec3 sampleBilinear(const RgbImage& page, glm::dvec2 uv);

}  // namespace vktex::render_detail
