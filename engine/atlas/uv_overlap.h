// The spatial index chart growing uses to find which faces already in a chart
// a new face might overlap in UV space (the exact test is trianglesOverlap,
// atlas/charts.h). Internal to the atlas stage.
//
// A uniform grid over the chart's photo: each face is listed in every cell its
// UV bounding box touches, so a query only looks at faces in the cells of its
// own box. One grid serves all charts in turn (charts are grown one at a
// time): reset() empties only the cells the previous chart touched.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace vktex {

struct UvBox {
    glm::dvec2 min{0.0}, max{0.0};
};

UvBox boxOf(const std::array<glm::dvec2, 3>& triangle);

// Closed boxes: touching counts (the exact test decides).
inline bool boxesTouch(const UvBox& a, const UvBox& b) {
    return a.min.x <= b.max.x && b.min.x <= a.max.x && a.min.y <= b.max.y && b.min.y <= a.max.y;
}

struct UvGridGeometry {
    glm::dvec2 origin{0.0};  // corner of cell (0, 0)
    double cell = 1.0;       // cell side, same units as the boxes (> 0)
    uint32_t nx = 1, ny = 1;
    size_t cells() const { return size_t(nx) * ny; }
};

// A grid for faces with the given boxes (finite). Cells are about the median
// face size, so a face touches few cells, but at most a few per face in total
// (bounded memory). The grid covers the boxes' union clipped to `limit` when
// limit is not empty: boxes beyond it (faces projecting far outside the photo)
// land in the border cells, which stays correct, only slower for them.
UvGridGeometry fitUvGrid(std::span<const UvBox> boxes, const UvBox* limit);

class UvGrid {
public:
    // `face_boxes`: the UV box of every face (by face index); must outlive
    // the grid.
    explicit UvGrid(std::span<const UvBox> face_boxes);

    // Empties the grid and gives it a new geometry.
    void reset(const UvGridGeometry& geometry);
    void insert(uint32_t face);

    // Calls hit(face) once for each inserted face whose box touches `box`,
    // until one returns true; returns whether one did.
    template <class Hit>
    bool findAny(const UvBox& box, Hit&& hit);

private:
    static constexpr uint32_t kNone = 0xFFFFFFFFu;
    struct Entry {
        uint32_t face;
        uint32_t next;  // next entry of the same cell, or kNone
    };
    struct Range {
        uint32_t x0, y0, x1, y1;  // inclusive
        size_t cells() const { return size_t(x1 - x0 + 1) * (y1 - y0 + 1); }
    };
    Range rangeOf(const UvBox& box) const;
    // Marks `face` seen by the current query; false if it already was.
    bool firstVisit(uint32_t face) { return m_stamp[face] != m_query ? (m_stamp[face] = m_query, true) : false; }
    void beginQuery();

    std::span<const UvBox> m_boxes;
    UvGridGeometry m_geometry;
    std::vector<uint32_t> m_heads;    // per cell, first entry or kNone
    std::vector<Entry> m_entries;
    std::vector<uint32_t> m_touched;  // cells with entries
    std::vector<uint32_t> m_members;  // every inserted face
    std::vector<uint32_t> m_large;    // faces spanning too many cells to list in each
    std::vector<uint32_t> m_stamp;    // per face, the last query that visited it
    uint32_t m_query = 0;
};

template <class Hit>
bool UvGrid::findAny(const UvBox& box, Hit&& hit) {
    beginQuery();
    auto visit = [&](uint32_t face) { return firstVisit(face) && boxesTouch(box, m_boxes[face]) && hit(face); };
    const Range r = rangeOf(box);
    // A query box covering more cells than there are faces in the grid: going
    // through the faces directly is cheaper.
    if (r.cells() > m_members.size()) {
        for (uint32_t face : m_members)
            if (visit(face)) return true;
        return false;
    }
    for (uint32_t face : m_large)
        if (visit(face)) return true;
    for (uint32_t y = r.y0; y <= r.y1; ++y)
        for (uint32_t x = r.x0; x <= r.x1; ++x)
            for (uint32_t e = m_heads[size_t(y) * m_geometry.nx + x]; e != kNone; e = m_entries[e].next)
                if (visit(m_entries[e].face)) return true;
    return false;
}

}  // namespace vktex
