// packCharts (atlas/chart_packing.h): hand-computed (skyline) layouts, geometric
// invariants on a large mixed set (no overlap, inside the page, gutter,
// fill), downscaling, pages, the flat region, determinism, bad input.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "atlas/chart_packing.h"
#include "core/error.h"

namespace vktex {
namespace {

// A chart whose UV bounding box is `size` texels from `min`.
Chart chartOf(glm::dvec2 min, glm::dvec2 size) {
    Chart c;
    c.uv_min = min;
    c.uv_max = min + size;
    return c;
}

ChartSet setOf(const std::vector<glm::dvec2>& sizes) {
    ChartSet s;
    for (size_t i = 0; i < sizes.size(); ++i) s.charts.push_back(chartOf({10.0 * i + 0.25, -3.5}, sizes[i]));
    return s;
}

// Deterministic mixed sizes: mostly small charts, some large, a few slivers.
ChartSet mixedSet(size_t n) {
    uint32_t state = 12345;
    auto next = [&] {
        state = state * 1664525u + 1013904223u;
        return (state >> 8) / static_cast<double>(1u << 24);
    };
    std::vector<glm::dvec2> sizes;
    for (size_t i = 0; i < n; ++i) {
        const double big = next() < 0.05 ? 8.0 : 1.0;
        sizes.emplace_back(big * (0.3 + 40 * next() * next()), big * (0.3 + 40 * next() * next()));
    }
    return setOf(sizes);
}

std::string errorOf(const ChartSet& charts, const PackOptions& options) {
    try {
        packCharts(charts, options);
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

bool overlap(glm::ivec2 a0, glm::ivec2 as, glm::ivec2 b0, glm::ivec2 bs) {
    return a0.x < b0.x + bs.x && b0.x < a0.x + as.x && a0.y < b0.y + bs.y && b0.y < a0.y + as.y;
}

TEST(AtlasPacking, HandComputedLayout) {
    // Rectangles (gutter 2): 14x14, 24x9, 10x34. Sorted by height: chart 2,
    // chart 0, chart 1. Area 752 -> pack width 32 (sqrt(752 / 0.8) rounded up
    // to 16). Chart 2 at (0, 0), chart 0 beside it at (10, 0); chart 1 (24
    // wide) rests on the highest skyline run it spans: below chart 2, y 34.
    const ChartSet charts = setOf({{10, 10}, {20, 5}, {6, 30}});
    PackOptions o;
    o.page_side = 64;
    o.gutter = 2;
    const AtlasLayout l = packCharts(charts, o);
    ASSERT_EQ(l.page_sizes.size(), 1u);
    EXPECT_EQ(l.page_sizes[0], glm::ivec2(32, 48));  // used 24 x 43, rounded up to 16
    ASSERT_EQ(l.placements.size(), 3u);
    EXPECT_EQ(l.placements[2].rect_min, glm::ivec2(0, 0));
    EXPECT_EQ(l.placements[2].rect_size, glm::ivec2(10, 34));
    EXPECT_EQ(l.placements[0].rect_min, glm::ivec2(10, 0));
    EXPECT_EQ(l.placements[0].rect_size, glm::ivec2(14, 14));
    EXPECT_EQ(l.placements[1].rect_min, glm::ivec2(0, 34));
    EXPECT_EQ(l.placements[1].rect_size, glm::ivec2(24, 9));
    for (const ChartPlacement& p : l.placements) {
        EXPECT_EQ(p.page, 0u);
        EXPECT_EQ(p.scale, 1.0);
    }
    EXPECT_EQ(l.gutter, 2);
    EXPECT_EQ(l.downscaled_charts, 0u);
    EXPECT_DOUBLE_EQ(l.fill_ratio, 752.0 / (32 * 48));
    // Chart 0's uv_min (0.25, -3.5) lands at rect_min + gutter.
    EXPECT_EQ(l.placements[0].origin, glm::dvec2(12 - 0.25, 2 + 3.5));
    EXPECT_EQ(l.pageTexel(l.placements[0], charts.charts[0].uv_min), glm::dvec2(12, 2));
    EXPECT_EQ(l.pageTexel(l.placements[0], charts.charts[0].uv_max), glm::dvec2(22, 12));
}

TEST(AtlasPacking, ShortRectanglesStackBesideATallOne) {
    // 10x40 and four 20x10 (gutter included), pack width 48 (area 1200). The
    // short ones go to the lowest row they fit: a column beside the tall one
    // (the 18 texels right of them are too narrow), not a new row below it.
    const ChartSet charts = setOf({{6, 36}, {16, 6}, {16, 6}, {16, 6}, {16, 6}});
    PackOptions o;
    o.page_side = 64;
    const AtlasLayout l = packCharts(charts, o);
    ASSERT_EQ(l.page_sizes.size(), 1u);
    EXPECT_EQ(l.placements[0].rect_min, glm::ivec2(0, 0));
    for (int k = 1; k <= 4; ++k) EXPECT_EQ(l.placements[k].rect_min, glm::ivec2(10, 10 * (k - 1))) << k;
    EXPECT_EQ(l.page_sizes[0], glm::ivec2(32, 48));
    EXPECT_DOUBLE_EQ(l.fill_ratio, 1200.0 / (32 * 48));
}

TEST(AtlasPacking, NarrowWidthGuessThatOverflowsIsRetriedAtFullWidth) {
    // Gutter 1: rectangles 60x60, 60x60, 100x20 (area 9200): width guess 112,
    // where the two squares stack and the strip no longer fits the page; at
    // the full 128 everything fits one page.
    const ChartSet charts = setOf({{58, 58}, {58, 58}, {98, 18}});
    PackOptions o;
    o.page_side = 128;
    o.gutter = 1;
    const AtlasLayout l = packCharts(charts, o);
    ASSERT_EQ(l.page_sizes.size(), 1u);
    EXPECT_EQ(l.page_sizes[0], glm::ivec2(128, 80));
    EXPECT_EQ(l.placements[0].rect_min, glm::ivec2(0, 0));
    EXPECT_EQ(l.placements[1].rect_min, glm::ivec2(60, 0));
    EXPECT_EQ(l.placements[2].rect_min, glm::ivec2(0, 60));
}

TEST(AtlasPacking, RectanglesAreDisjointInsideTheirPageWithGutter) {
    const ChartSet charts = mixedSet(3000);
    PackOptions o;
    o.page_side = 1024;
    o.gutter = 3;
    const AtlasLayout l = packCharts(charts, o);
    ASSERT_EQ(l.placements.size(), charts.charts.size());
    ASSERT_GE(l.page_sizes.size(), 2u);  // the set needs more than one page
    double rect_area = 0;
    for (size_t c = 0; c < charts.charts.size(); ++c) {
        const ChartPlacement& p = l.placements[c];
        const Chart& ch = charts.charts[c];
        ASSERT_LT(p.page, l.page_sizes.size());
        const glm::ivec2 page = l.page_sizes[p.page];
        EXPECT_GE(p.rect_min.x, 0);
        EXPECT_GE(p.rect_min.y, 0);
        EXPECT_LE(p.rect_min.x + p.rect_size.x, page.x) << "chart " << c;
        EXPECT_LE(p.rect_min.y + p.rect_size.y, page.y) << "chart " << c;
        // The chart's UV box, mapped to the page, lies gutter texels inside its rectangle.
        const glm::dvec2 lo = l.pageTexel(p, ch.uv_min), hi = l.pageTexel(p, ch.uv_max);
        EXPECT_DOUBLE_EQ(lo.x, p.rect_min.x + o.gutter);
        EXPECT_DOUBLE_EQ(lo.y, p.rect_min.y + o.gutter);
        EXPECT_LE(hi.x, p.rect_min.x + p.rect_size.x - o.gutter + 1e-9);
        EXPECT_LE(hi.y, p.rect_min.y + p.rect_size.y - o.gutter + 1e-9);
        // Rounded out to whole texels, no more.
        EXPECT_EQ(p.rect_size.x, std::max(1.0, std::ceil(ch.uv_max.x - ch.uv_min.x)) + 2 * o.gutter);
        EXPECT_EQ(p.rect_size.y, std::max(1.0, std::ceil(ch.uv_max.y - ch.uv_min.y)) + 2 * o.gutter);
        rect_area += static_cast<double>(p.rect_size.x) * p.rect_size.y;
    }
    for (size_t a = 0; a < l.placements.size(); ++a)
        for (size_t b = a + 1; b < l.placements.size(); ++b) {
            const ChartPlacement &pa = l.placements[a], &pb = l.placements[b];
            if (pa.page != pb.page) continue;
            ASSERT_FALSE(overlap(pa.rect_min, pa.rect_size, pb.rect_min, pb.rect_size)) << a << " and " << b;
        }
    double page_area = 0;
    for (glm::ivec2 s : l.page_sizes) {
        EXPECT_EQ(s.x % kPageAlign, 0);
        EXPECT_EQ(s.y % kPageAlign, 0);
        EXPECT_LE(s.x, o.page_side);
        EXPECT_LE(s.y, o.page_side);
        page_area += static_cast<double>(s.x) * s.y;
    }
    EXPECT_DOUBLE_EQ(l.fill_ratio, rect_area / page_area);
    EXPECT_GE(l.fill_ratio, 0.85);  // 0.94 when written; the lead asked for >= 0.7
    EXPECT_EQ(l.downscaled_charts, 0u);
}

TEST(AtlasPacking, Deterministic) {
    const ChartSet charts = mixedSet(500);
    PackOptions o;
    o.page_side = 256;
    o.flat_blocks = 100;
    const AtlasLayout a = packCharts(charts, o), b = packCharts(charts, o);
    ASSERT_EQ(a.page_sizes, b.page_sizes);
    ASSERT_EQ(a.placements.size(), b.placements.size());
    for (size_t c = 0; c < a.placements.size(); ++c) {
        EXPECT_EQ(a.placements[c].page, b.placements[c].page);
        EXPECT_EQ(a.placements[c].rect_min, b.placements[c].rect_min);
        EXPECT_EQ(a.placements[c].origin, b.placements[c].origin);
    }
    EXPECT_EQ(a.flat_page, b.flat_page);
    EXPECT_EQ(a.flat_min, b.flat_min);
    EXPECT_EQ(a.fill_ratio, b.fill_ratio);
}

TEST(AtlasPacking, EqualChartsFillPagesInChartOrder) {
    // 20x20 charts + gutter 2 = 24: four per 64-texel page (two shelves of two).
    const ChartSet charts = setOf(std::vector<glm::dvec2>(10, glm::dvec2(20, 20)));
    PackOptions o;
    o.page_side = 64;
    const AtlasLayout l = packCharts(charts, o);
    ASSERT_EQ(l.page_sizes.size(), 3u);
    EXPECT_EQ(l.page_sizes[0], glm::ivec2(48, 48));
    EXPECT_EQ(l.page_sizes[1], glm::ivec2(48, 48));
    EXPECT_EQ(l.page_sizes[2], glm::ivec2(48, 32));  // two charts on one shelf: 48 x 24
    const glm::ivec2 at[4] = {{0, 0}, {24, 0}, {0, 24}, {24, 24}};
    for (uint32_t c = 0; c < 10; ++c) {
        EXPECT_EQ(l.placements[c].page, c / 4) << c;
        EXPECT_EQ(l.placements[c].rect_min, at[c % 4]) << c;
    }
}

TEST(AtlasPacking, OversizedChartIsDownscaledAndCounted) {
    // Page 64, gutter 2: 60 interior texels. 60 x 60 fits as is; 200 x 50
    // shrinks by 60 / 200 to 60 x 15.
    const ChartSet charts = setOf({{60, 60}, {200, 50}, {5, 61}});
    PackOptions o;
    o.page_side = 64;
    const AtlasLayout l = packCharts(charts, o);
    EXPECT_EQ(l.downscaled_charts, 2u);
    EXPECT_EQ(l.placements[0].scale, 1.0);
    EXPECT_EQ(l.placements[0].rect_size, glm::ivec2(64, 64));
    EXPECT_DOUBLE_EQ(l.placements[1].scale, 0.3);
    EXPECT_EQ(l.placements[1].rect_size, glm::ivec2(64, 19));
    EXPECT_DOUBLE_EQ(l.placements[2].scale, 60.0 / 61.0);
    EXPECT_EQ(l.placements[2].rect_size, glm::ivec2(9, 64));
    // The far corner of the shrunk chart stays inside its rectangle.
    const ChartPlacement& p = l.placements[1];
    const glm::dvec2 hi = l.pageTexel(p, charts.charts[1].uv_max);
    EXPECT_NEAR(hi.x, p.rect_min.x + 62, 1e-9);
    EXPECT_NEAR(hi.y, p.rect_min.y + 17, 1e-9);
    // A full-width 64 x 64 rectangle fills page 0; 9 x 64 and 64 x 19 each need another page.
    ASSERT_EQ(l.page_sizes.size(), 3u);
    EXPECT_EQ(l.page_sizes[0], glm::ivec2(64, 64));
    EXPECT_EQ(l.page_sizes[1], glm::ivec2(16, 64));
    EXPECT_EQ(l.page_sizes[2], glm::ivec2(64, 32));
    EXPECT_EQ(l.placements[2].page, 1u);
    EXPECT_EQ(l.placements[1].page, 2u);
}

TEST(AtlasPacking, DegenerateChartGetsOneTexel) {
    const ChartSet charts = setOf({{0, 0}, {0.2, 7}});
    const AtlasLayout l = packCharts(charts, {});
    EXPECT_EQ(l.placements[0].rect_size, glm::ivec2(5, 5));
    EXPECT_EQ(l.placements[1].rect_size, glm::ivec2(5, 11));
}

TEST(AtlasPacking, FlatRegionAloneAndWithCharts) {
    PackOptions o;
    o.flat_blocks = 70;  // 64 columns, 2 rows: 256 x 8 texels + gutter 2
    const AtlasLayout alone = packCharts(ChartSet{}, o);
    ASSERT_EQ(alone.page_sizes.size(), 1u);
    EXPECT_EQ(alone.page_sizes[0], glm::ivec2(272, 16));
    EXPECT_EQ(alone.flat_page, 0u);
    EXPECT_EQ(alone.flat_min, glm::ivec2(2, 2));
    EXPECT_EQ(alone.flat_columns, 64u);
    EXPECT_EQ(alone.flatBlock(0), glm::ivec2(2, 2));
    EXPECT_EQ(alone.flatBlock(65), glm::ivec2(6, 6));
    EXPECT_DOUBLE_EQ(alone.fill_ratio, 260.0 * 12 / (272 * 16));

    // Among charts it is one more rectangle: none overlaps its blocks.
    const ChartSet charts = mixedSet(200);
    const AtlasLayout l = packCharts(charts, o);
    const glm::ivec2 flat_size(64 * kFlatBlockSide, 2 * kFlatBlockSide);
    const glm::ivec2 page = l.page_sizes.at(l.flat_page);
    EXPECT_LE(l.flat_min.x + flat_size.x + 2, page.x);
    EXPECT_LE(l.flat_min.y + flat_size.y + 2, page.y);
    for (const ChartPlacement& p : l.placements)
        if (p.page == l.flat_page) {
            EXPECT_FALSE(overlap(p.rect_min, p.rect_size, l.flat_min - 2, flat_size + 4));
        }
}

TEST(AtlasPacking, FlatRegionColumnsFollowThePage) {
    // Page 64, gutter 2: 15 blocks fit across and down.
    PackOptions o;
    o.page_side = 64;
    o.flat_blocks = 20;
    AtlasLayout l = packCharts(ChartSet{}, o);
    EXPECT_EQ(l.flat_columns, 15u);
    EXPECT_EQ(l.page_sizes[0], glm::ivec2(64, 16));  // 15 x 2 blocks: 64 x 12
    EXPECT_EQ(l.flatBlock(16), glm::ivec2(2 + 4, 2 + 4));
    o.flat_blocks = 225;
    l = packCharts(ChartSet{}, o);
    EXPECT_EQ(l.page_sizes[0], glm::ivec2(64, 64));
    o.flat_blocks = 226;
    EXPECT_NE(errorOf(ChartSet{}, o).find("flat region of 226 blocks"), std::string::npos) << errorOf(ChartSet{}, o);
    // More rows than a page holds at 64 columns: more columns instead.
    o.page_side = 1024;  // 255 blocks across and down
    o.flat_blocks = 64 * 300;
    l = packCharts(ChartSet{}, o);
    EXPECT_EQ(l.flat_columns, 76u);  // ceil(19200 / 255)
    EXPECT_EQ(l.page_sizes[0], glm::ivec2(320, 1024));  // 76 x 253 blocks: 308 x 1016
}

TEST(AtlasPacking, NoChartsNoPages) {
    const AtlasLayout l = packCharts(ChartSet{}, {});
    EXPECT_TRUE(l.page_sizes.empty());
    EXPECT_TRUE(l.placements.empty());
    EXPECT_EQ(l.fill_ratio, 0.0);
}

TEST(AtlasPacking, PageSideRoundsDownToAlignment) {
    const ChartSet charts = setOf({{95, 10}});
    PackOptions o;
    o.page_side = 100;  // packs into 96
    const AtlasLayout l = packCharts(charts, o);
    EXPECT_EQ(l.downscaled_charts, 1u);
    EXPECT_EQ(l.placements[0].rect_size.x, 96);
    EXPECT_EQ(l.page_sizes[0].x, 96);
}

TEST(AtlasPacking, BadOptionsAndChartsAreNamed) {
    const ChartSet charts = setOf({{1, 1}});
    PackOptions o;
    o.page_side = 32;
    EXPECT_NE(errorOf(charts, o).find("page_side: expected 64 .. 32768 texels, got 32"), std::string::npos)
        << errorOf(charts, o);
    o.page_side = 40000;
    EXPECT_NE(errorOf(charts, o).find("got 40000"), std::string::npos) << errorOf(charts, o);
    o = {};
    o.gutter = 0;
    EXPECT_NE(errorOf(charts, o).find("gutter: expected 1 .. 1024 texels (page_side / 4), got 0"), std::string::npos)
        << errorOf(charts, o);
    o.gutter = 1025;
    EXPECT_NE(errorOf(charts, o).find("got 1025"), std::string::npos);

    ChartSet bad = setOf({{1, 1}, {2, 2}});
    bad.charts[1].uv_max.y = std::nan("");
    EXPECT_NE(errorOf(bad, {}).find("chart 1: expected finite UV bounds"), std::string::npos) << errorOf(bad, {});
    bad.charts[1].uv_max = bad.charts[1].uv_min - 1.0;
    EXPECT_NE(errorOf(bad, {}).find("chart 1: expected finite UV bounds with uv_min <= uv_max"), std::string::npos);
}

}  // namespace
}  // namespace vktex
