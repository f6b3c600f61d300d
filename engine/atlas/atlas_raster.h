// Which face owns which atlas texel: the CPU rasterization of every chart's
// faces into its page, at texel centres, plus the gutter. This map is what the
// GPU texel sampler walks; ownership is decided here once, so the sampler's
// result cannot depend on thread order.
//  - A texel whose centre lies inside (or on the edge of) a face's page-space
//    triangle belongs to it; on shared edges the face first in chart order wins.
//  - A face that covers no texel centre (smaller than a texel) gets the texel
//    containing its page-space centroid if that texel is still free, so no
//    face is left without a texel of its own colour where avoidable.
//  - Gutter: then, ring after ring up to `gutter` rings, each free texel of the
//    chart's rectangle whose 8-neighbourhood holds owned texels of that chart
//    takes the owner of the first one in the fixed order (left, right, up,
//    down, then the diagonals up-left, up-right, down-left, down-right; up is
//    the row above). The sampler extrapolates the face's plane
//    there, which usually is the neighbouring surface's colour.
// Faces seen by no photo own no texel here (see FaceTexels::kNoPage).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/chart_packing.h"
#include "atlas/charts.h"

namespace vktex {

struct AtlasPageMap {
    static constexpr uint32_t kFree = 0;
    int width = 0, height = 0;
    // Per texel (row-major, top row first): face index + 1, or kFree.
    std::vector<uint32_t> owner;
    // Per texel: true where the owner was given as gutter (outside every
    // face). One bit a texel: the map stays alive through texel sampling,
    // where a byte a texel cost 16 MB of a 4640 x 3824 page.
    std::vector<bool> gutter;
};

// Per face: its page and corner positions in page texels (x right, y down,
// corner origin: texel (i, j) spans [i, i+1) x [j, j+1)).
struct FaceTexels {
    static constexpr uint32_t kNoPage = 0xFFFFFFFFu;
    uint32_t page = kNoPage;
    std::array<glm::dvec2, 3> corners{};
};

struct AtlasRaster {
    std::vector<AtlasPageMap> pages;
    std::vector<FaceTexels> faces;  // per mesh face
    size_t faces_without_texel = 0; // charted faces that own no texel (even after the centroid rule)
};

// Where the charts' rectangles on each page are disjoint (as the packer
// places them) and there are enough charts, two threads take half of them
// each; the result is the same as one thread's (charts write only inside
// their rectangles). Overlapping rectangles are rasterized on one thread in
// chart order (the earlier chart keeps a contested texel).
// `gutter` rings (<= layout.gutter). Throws vktex::Error if sizes disagree, a
// chart's face list disagrees with chart_of_face, a placement names a missing
// page, or a corner is not finite (naming the chart or face).
AtlasRaster rasterizeAtlas(const ChartSet& charts, const AtlasLayout& layout, int gutter);

}  // namespace vktex
