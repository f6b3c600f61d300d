// Packing charts into atlas pages. Each chart gets a rectangle: its UV bounding
// box (times its scale), rounded out to whole texels, plus `gutter` texels on
// every side (room for the texels sampled beyond the chart border, which keep
// bilinear filtering and mipmaps from bleeding background in). Rectangles are
// packed onto pages at most page_side x page_side texels; more pages are opened
// as needed. Packing is deterministic: charts sorted by (height desc, width
// desc, chart index), skyline placement (lowest row, then leftmost), first
// page that fits.
//
// A chart too large for a page is scaled down to fit (scale < 1, counted in
// downscaled_charts, and the pipeline warns): texel density drops for that chart
// only. Each page is then cropped to the used area (rounded up to a multiple of
// kPageAlign), so small models get small images.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/charts.h"

namespace vktex {

inline constexpr int kPageAlign = 16;
// Largest page side: a page's texel count stays below 2^30, so texel indices
// fit the 32-bit integers GPU buffers are indexed with.
inline constexpr int kMaxPageSide = 32768;

// Faces seen by no photo get a flat colour (diffused from their neighbours):
// each one a kFlatBlockSide-square block of a "flat region" packed like a chart
// (a grid of `flat_blocks` blocks, kFlatColumns per row: fewer on a page too
// narrow for them, more when that many rows would not fit a page;
// AtlasLayout::flat_columns says how many), all three corners at
// the block centre, so filtering never reaches a neighbouring block at any
// mip level the block survives. A flat region too large for one page throws.
inline constexpr int kFlatBlockSide = 4;
inline constexpr int kFlatColumns = 64;

struct PackOptions {
    int page_side = 4096;    // max page width and height, texels (64 .. kMaxPageSide;
                             // rounded down to a multiple of kPageAlign)
    int gutter = 2;          // texels around each chart (1 .. page_side / 4)
    size_t flat_blocks = 0;  // blocks of the flat region (0: none)
};

struct ChartPlacement {
    uint32_t page = 0;
    glm::ivec2 rect_min{0};   // top-left texel of the chart's rectangle, gutter included
    glm::ivec2 rect_size{0};  // texels, gutter included
    double scale = 1.0;       // 1 unless the chart had to shrink to fit
    // Page texel position of a chart UV (texels, chart frame):
    // (uv - chart.uv_min) * scale + rect_min + gutter.
    glm::dvec2 origin{0.0};   // = rect_min + gutter - chart.uv_min * scale
};

struct AtlasLayout {
    std::vector<glm::ivec2> page_sizes;       // per page, width x height (multiples of kPageAlign)
    std::vector<ChartPlacement> placements;   // per chart (same order as ChartSet::charts)
    int gutter = 0;
    size_t downscaled_charts = 0;
    double fill_ratio = 0;  // sum of chart (and flat region) rectangles / sum of page areas (0: no page)
    // The flat region (when flat_blocks > 0): block k's top-left texel is
    // flat_min + kFlatBlockSide * (k % flat_columns, k / flat_columns) on flat_page.
    uint32_t flat_page = 0;
    glm::ivec2 flat_min{0};
    size_t flat_columns = kFlatColumns;
    glm::ivec2 flatBlock(size_t k) const {
        return flat_min +
               kFlatBlockSide * glm::ivec2(static_cast<int>(k % flat_columns), static_cast<int>(k / flat_columns));
    }
    glm::dvec2 pageTexel(const ChartPlacement& p, glm::dvec2 uv) const { return uv * p.scale + p.origin; }
};

// Throws vktex::Error on bad options (naming the option and the value), on a
// chart whose UV bounds are not finite or not ordered (naming the chart), and
// on a flat region larger than a page.
AtlasLayout packCharts(const ChartSet& charts, const PackOptions& options = {});

}  // namespace vktex
