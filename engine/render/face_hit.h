// Private to the renderer: where a camera ray meets a triangle, as barycentrics
// of the triangle, in double precision.
#pragma once

#include <glm/vec3.hpp>

namespace vktex::render_detail {

// Barycentrics within this of 0 still count as inside: the ray through a
// shared edge must hit one of the two faces despite rounding.
inline constexpr double kInsideTolerance = 1e-9;

struct FaceHit {
    glm::dvec3 point{0.0};  // camera space: where the ray meets the face's plane
    glm::dvec3 bary{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};  // of `point`, unclamped, sum 1
    double distance = 0;    // point = distance * dir
    bool inside = false;    // every barycentric >= -kInsideTolerance
};

// `a`, `b`, `c`: the triangle's corners in camera space. `dir`: the ray from the
// camera centre (any length, z > 0). `fallback_depth`: the camera-space z the
// rasterizer stored for the face at this pixel, used where the ray is (nearly)
// parallel to the triangle's plane or meets it behind the camera; `point` is
// then the ray's point at that depth and its barycentrics those of its
// projection into the plane. A degenerate triangle (zero area) is never
// `inside` and gives its centroid.
FaceHit hitFace(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& dir,
                double fallback_depth);

// Barycentrics of the point of triangle abc closest to p (all >= 0, sum 1):
// the clamp for rays that miss every candidate face by a fraction of a pixel.
glm::dvec3 closestPointBarycentrics(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                                    const glm::dvec3& p);

}  // namespace vktex::render_detail
