#include "atlas/uv_overlap.h"

#include <algorithm>
#include <cmath>

#include "atlas/charts.h"

namespace vktex {
namespace {

// Total cells at most this many per face: bounds the grid's memory while
// keeping cells around a face's size for evenly spread faces.
constexpr double kMaxCellsPerFace = 2.0;
// A face touching more cells than this is kept in a separate list that every
// query scans, instead of in each cell (a few huge faces, e.g. one with a
// corner just in front of the camera, would otherwise fill the grid).
constexpr size_t kMaxCellsPerInsert = 64;

double cross(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

// A triangle whose smallest altitude (twice its area over its longest side)
// is at most eps has no interior deeper than eps; a degenerate one has none at
// all. Compared squared: no square roots in this hot path.
bool thin(const std::array<glm::dvec2, 3>& t, double eps) {
    const glm::dvec2 e0 = t[1] - t[0], e1 = t[2] - t[1], e2 = t[0] - t[2];
    const double twice_area = cross(e0, -e2);
    const double longest2 = std::max({glm::dot(e0, e0), glm::dot(e1, e1), glm::dot(e2, e2)});
    return !(twice_area * twice_area > eps * eps * longest2);
}

// Whether the line through edge (e0, e1) separates a and b: their projections
// on its normal overlap by at most eps (or not at all). Distances are taken
// from e0 along the unnormalised normal (scaled by the edge length instead):
// the edge's own ends then project to exactly 0, and a corner both triangles
// share projects to the same value for both, so a shared edge or corner
// touches with exactly zero overlap even for eps = 0 (exact as long as the
// compiler does not fuse multiply-adds; the default x86-64 target does not).
bool separates(glm::dvec2 e0, glm::dvec2 e1, const std::array<glm::dvec2, 3>& a, const std::array<glm::dvec2, 3>& b,
               double eps) {
    const glm::dvec2 edge = e1 - e0;
    const glm::dvec2 n(-edge.y, edge.x);
    auto along = [&](glm::dvec2 p) { return glm::dot(n, p - e0); };
    double a_min = along(a[0]), a_max = a_min;
    double b_min = along(b[0]), b_max = b_min;
    for (int i = 1; i < 3; ++i) {
        const double pa = along(a[i]), pb = along(b[i]);
        a_min = std::min(a_min, pa);
        a_max = std::max(a_max, pa);
        b_min = std::min(b_min, pb);
        b_max = std::max(b_max, pb);
    }
    // overlap > eps |edge|, squared to spare the square root.
    const double overlap = std::min(a_max, b_max) - std::max(a_min, b_min);
    return !(overlap > 0.0 && overlap * overlap > eps * eps * glm::dot(edge, edge));
}

}  // namespace

// Separating axis theorem: two convex polygons' interiors are disjoint iff a
// line through an edge of one of them separates them, so the six edge lines
// are the only ones to try.
bool trianglesOverlap(const std::array<glm::dvec2, 3>& a, const std::array<glm::dvec2, 3>& b, double eps) {
    if (thin(a, eps) || thin(b, eps)) return false;
    for (int i = 0; i < 3; ++i) {
        if (separates(a[i], a[(i + 1) % 3], a, b, eps)) return false;
        if (separates(b[i], b[(i + 1) % 3], a, b, eps)) return false;
    }
    return true;
}

UvBox boxOf(const std::array<glm::dvec2, 3>& t) {
    return {glm::min(t[0], glm::min(t[1], t[2])), glm::max(t[0], glm::max(t[1], t[2]))};
}

UvGridGeometry fitUvGrid(std::span<const UvBox> boxes, const UvBox* limit) {
    UvGridGeometry g;
    if (boxes.empty()) return g;
    UvBox all = boxes[0];
    for (const UvBox& b : boxes) {
        all.min = glm::min(all.min, b.min);
        all.max = glm::max(all.max, b.max);
    }
    if (limit) {
        const UvBox clipped{glm::max(all.min, limit->min), glm::min(all.max, limit->max)};
        if (clipped.min.x <= clipped.max.x && clipped.min.y <= clipped.max.y) all = clipped;
    }
    const glm::dvec2 size = all.max - all.min;

    std::vector<double> extents(boxes.size());
    for (size_t i = 0; i < boxes.size(); ++i) {
        const glm::dvec2 e = boxes[i].max - boxes[i].min;
        extents[i] = std::max(e.x, e.y);
    }
    auto middle = extents.begin() + std::ptrdiff_t(extents.size() / 2);
    std::nth_element(extents.begin(), middle, extents.end());
    const double max_cells = kMaxCellsPerFace * double(boxes.size());
    // Not smaller than the median face, nor so small that the grid exceeds
    // max_cells (area bound; the side bound covers a box flat in one axis).
    double cell = std::max({*middle, std::sqrt(size.x * size.y / max_cells), std::max(size.x, size.y) / max_cells});
    if (!(cell > 0.0 && std::isfinite(cell))) cell = std::max({size.x, size.y, 1.0});
    if (!std::isfinite(cell)) cell = 1.0;  // an infinite span: one cell is still correct
    g.origin = all.min;
    g.cell = cell;
    // Capped against rounding: a grid that stops short is still correct, the
    // border cells take the rest.
    auto count = [&](double span) {
        const double n = std::floor(span / cell) + 1.0;
        return uint32_t(std::clamp(n, 1.0, max_cells + 1.0));
    };
    g.nx = count(size.x);
    g.ny = count(size.y);
    return g;
}

UvGrid::UvGrid(std::span<const UvBox> face_boxes) : m_boxes(face_boxes), m_stamp(face_boxes.size(), 0) {}

void UvGrid::reset(const UvGridGeometry& geometry) {
    for (uint32_t c : m_touched) m_heads[c] = kNone;
    m_touched.clear();
    m_entries.clear();
    m_members.clear();
    m_large.clear();
    m_geometry = geometry;
    if (m_heads.size() < geometry.cells()) m_heads.resize(geometry.cells(), kNone);
}

UvGrid::Range UvGrid::rangeOf(const UvBox& box) const {
    // Clamped in floating point before converting: boxes may lie far outside
    // the grid (border cells take them).
    auto index = [&](double v, double origin, uint32_t n) {
        const double i = std::floor((v - origin) / m_geometry.cell);
        return i <= 0.0 ? 0u : i >= double(n - 1) ? n - 1 : uint32_t(i);
    };
    const glm::dvec2 o = m_geometry.origin;
    return {index(box.min.x, o.x, m_geometry.nx), index(box.min.y, o.y, m_geometry.ny),
            index(box.max.x, o.x, m_geometry.nx), index(box.max.y, o.y, m_geometry.ny)};
}

void UvGrid::insert(uint32_t face) {
    m_members.push_back(face);
    const Range r = rangeOf(m_boxes[face]);
    if (r.cells() > kMaxCellsPerInsert) {
        m_large.push_back(face);
        return;
    }
    for (uint32_t y = r.y0; y <= r.y1; ++y)
        for (uint32_t x = r.x0; x <= r.x1; ++x) {
            const uint32_t c = y * m_geometry.nx + x;
            if (m_heads[c] == kNone) m_touched.push_back(c);
            m_entries.push_back({face, m_heads[c]});
            m_heads[c] = uint32_t(m_entries.size() - 1);
        }
}

void UvGrid::beginQuery() {
    if (++m_query == 0) {
        // Wrapped after 2^32 queries: forget all stamps.
        std::fill(m_stamp.begin(), m_stamp.end(), 0u);
        m_query = 1;
    }
}

}  // namespace vktex
