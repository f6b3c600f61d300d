// Checks a textured model of a synthetic scene (synthetic_scene.h) against
// the analytic checker: every texel whose centre lies well inside a model
// triangle (barycentrics >= kTexelInside) and whose 3D point is farther than
// two texel footprints from a checker edge must have the checker's colour
// within kTexelTolerance (8-bit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include <glm/glm.hpp>

#include "scene/textured_model.h"

namespace vktex::test {

inline constexpr double kTexelInside = 0.02;
inline constexpr int kTexelTolerance = 12;

struct TexelCheck {
    size_t checked = 0, wrong = 0;
    // wallWithColumnScene: the wall texels the column hides from the front
    // camera (|x| < 0.2, 0.2 < z < 2.8 on the wall plane y = 0).
    size_t hidden_checked = 0, hidden_wrong = 0;
    int worst = 0;
    // Texels inside a triangle (any distance from a checker edge) whose every
    // channel is at most kDarkTexel: no checker colour is that dark (every
    // channel >= 38), a foreign occluder of lampPostScene is (13, 15, 20).
    size_t dark = 0;
    // Over the checked texels and channels (8-bit units).
    double squared_error = 0;
    double psnr() const;
};

inline constexpr int kDarkTexel = 30;

TexelCheck checkTexels(const TexturedModel& model);

// Calls visit(world point, texel footprint in world units, RGB) for every
// texel whose centre lies inside a model triangle with barycentrics >= inside.
using TexelVisitor = std::function<void(const glm::dvec3& world, double footprint, const uint8_t* rgb)>;
void visitTexels(const TexturedModel& model, const TexelVisitor& visit, double inside = kTexelInside);

}  // namespace vktex::test
