#include "render/face_hit.h"

#include <cmath>

#include <glm/geometric.hpp>

namespace vktex::render_detail {
namespace {

// A ray counts as parallel to a plane when the cosine of its angle with the
// plane's normal is below this: the intersection distance 1/cos would amplify
// rounding by more than 1e9, and such a face is seen exactly edge-on.
constexpr double kParallelCosine = 1e-9;

const glm::dvec3 kCentroid{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};

}  // namespace

// Voronoi regions of the triangle's vertices, edges and interior, tested in
// turn with dot products of the edge vectors (the classic closest-point
// construction; see Ericson, "Real-Time Collision Detection", 5.1.5).
glm::dvec3 closestPointBarycentrics(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                                    const glm::dvec3& p) {
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return {1.0, 0.0, 0.0};
    const glm::dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return {0.0, 1.0, 0.0};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        const double v = d1 / (d1 - d3);
        return {1.0 - v, v, 0.0};
    }
    const glm::dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return {0.0, 0.0, 1.0};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        const double w = d2 / (d2 - d6);
        return {1.0 - w, 0.0, w};
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return {0.0, 1.0 - w, w};
    }
    const double sum = va + vb + vc;
    if (!(std::isfinite(sum) && sum > 0.0)) return kCentroid;  // degenerate: no interior
    const double v = vb / sum, w = vc / sum;
    return {1.0 - v - w, v, w};
}

FaceHit hitFace(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& dir,
                double fallback_depth) {
    FaceHit hit;
    hit.distance = fallback_depth / dir.z;
    hit.point = hit.distance * dir;
    const glm::dvec3 e1 = b - a, e2 = c - a;
    const glm::dvec3 n = glm::cross(e1, e2);
    const double n2 = glm::dot(n, n);
    if (!(n2 > 0.0 && std::isfinite(n2))) return hit;
    const double denom = glm::dot(n, dir);
    if (std::abs(denom) > kParallelCosine * std::sqrt(n2) * glm::length(dir)) {
        const double t = glm::dot(n, a) / denom;
        if (t > 0.0 && std::isfinite(t)) {
            hit.distance = t;
            hit.point = t * dir;
        }
    }
    // Relative to a, so a far-away face loses nothing to cancellation; the
    // cross products with n project an off-plane point into the plane.
    const glm::dvec3 ep = hit.point - a;
    const double wb = glm::dot(glm::cross(ep, e2), n) / n2;
    const double wc = glm::dot(glm::cross(e1, ep), n) / n2;
    hit.bary = {1.0 - wb - wc, wb, wc};
    hit.inside = hit.bary.x >= -kInsideTolerance && wb >= -kInsideTolerance && wc >= -kInsideTolerance;
    return hit;
}

}  // namespace vktex::render_detail
