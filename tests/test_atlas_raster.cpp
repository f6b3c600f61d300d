// rasterizeAtlas (atlas/atlas_raster.h): ownership at texel centres (shared
// edges, both windings, no cracks on a jittered mesh), the centroid rule for
// tiny faces, gutter rings (hand-computed owners, clipped to the chart's
// rectangle), faces outside every chart, bad input; with many charts (the
// raster splits them over two threads) the same owners and gutter bits as
// each chart rasterized alone, and overlapping rectangles still in chart
// order.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "atlas/atlas_raster.h"
#include "core/error.h"

namespace vktex {
namespace {

using Tri = std::array<glm::dvec2, 3>;

// Builds charts by hand: faces are added to the last chart, in order.
struct Builder {
    ChartSet charts;
    AtlasLayout layout;

    explicit Builder(glm::ivec2 page, int gutter = 2) {
        layout.page_sizes.push_back(page);
        layout.gutter = gutter;
    }
    // A chart whose UV frame starts at uv_min, placed at rect_min with the
    // layout's gutter (interior `size` texels).
    void chart(glm::ivec2 rect_min, glm::ivec2 size, glm::dvec2 uv_min = glm::dvec2(0.0)) {
        Chart c;
        c.uv_min = uv_min;
        c.uv_max = uv_min + glm::dvec2(size);
        charts.charts.push_back(c);
        ChartPlacement p;
        p.rect_min = rect_min;
        p.rect_size = size + 2 * layout.gutter;
        p.origin = glm::dvec2(rect_min + layout.gutter) - uv_min;
        layout.placements.push_back(p);
    }
    uint32_t face(const Tri& uv) {
        const uint32_t f = static_cast<uint32_t>(charts.face_uv.size());
        charts.face_uv.push_back(uv);
        charts.chart_of_face.push_back(static_cast<uint32_t>(charts.charts.size() - 1));
        charts.charts.back().faces.push_back(f);
        return f;
    }
    uint32_t unseenFace() {
        charts.face_uv.push_back({});
        charts.chart_of_face.push_back(ChartSet::kNoChart);
        ++charts.unseen_faces;
        return static_cast<uint32_t>(charts.face_uv.size() - 1);
    }
};

uint32_t ownerAt(const AtlasPageMap& m, int x, int y) { return m.owner[static_cast<size_t>(y) * m.width + x]; }

// Signed distance-like test with a margin: > margin inside, < -margin outside.
double edgeMargin(const Tri& t, glm::dvec2 p) {
    double m = 1e30;
    double area = (t[1].x - t[0].x) * (t[2].y - t[0].y) - (t[1].y - t[0].y) * (t[2].x - t[0].x);
    for (int k = 0; k < 3; ++k) {
        const glm::dvec2 a = t[k], b = t[(k + 1) % 3];
        const double e = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
        m = std::min(m, (area > 0 ? e : -e) / glm::length(b - a));
    }
    return m;
}

std::string errorOf(const ChartSet& c, const AtlasLayout& l, int gutter) {
    try {
        rasterizeAtlas(c, l, gutter);
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

TEST(AtlasRaster, SharedDiagonalGoesToTheFirstFace) {
    // A 4x4 square split along its diagonal: centres on it (x == y) go to face 0.
    Builder b({16, 16}, 1);
    b.chart({0, 0}, {4, 4});
    b.face({{{0, 0}, {4, 0}, {4, 4}}});  // x >= y
    b.face({{{0, 0}, {4, 4}, {0, 4}}});  // x <= y (same winding)
    const AtlasRaster r = rasterizeAtlas(b.charts, b.layout, 0);
    ASSERT_EQ(r.pages.size(), 1u);
    const AtlasPageMap& m = r.pages[0];
    ASSERT_EQ(m.width, 16);
    ASSERT_EQ(m.owner.size(), 256u);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const int i = x - 1, j = y - 1;  // interior texel (origin at the gutter)
            uint32_t expected = AtlasPageMap::kFree;
            if (i >= 0 && i < 4 && j >= 0 && j < 4) expected = i >= j ? 1 : 2;
            EXPECT_EQ(ownerAt(m, x, y), expected) << x << "," << y;
            EXPECT_FALSE(m.gutter[static_cast<size_t>(y) * 16 + x]);
        }
    EXPECT_EQ(r.faces_without_texel, 0u);
    ASSERT_EQ(r.faces.size(), 2u);
    EXPECT_EQ(r.faces[0].page, 0u);
    EXPECT_EQ(r.faces[1].corners[1], glm::dvec2(5, 5));
}

TEST(AtlasRaster, OppositeWindingAndEdgeCentres) {
    // Face 0 clockwise, face 1 counter-clockwise (in page space); their shared
    // edge x = 2.5 passes through texel centres, which go to face 0.
    Builder b({16, 16}, 1);
    b.chart({0, 0}, {6, 4});
    b.face({{{0.5, 0}, {2.5, 0}, {2.5, 4}}});
    b.face({{{2.5, 0}, {2.5, 4}, {4.5, 4}}});
    const AtlasRaster r = rasterizeAtlas(b.charts, b.layout, 0);
    const AtlasPageMap& m = r.pages[0];
    // Interior column i has centre i + 0.5: columns 0..1 on face 0 only where
    // under its hypotenuse, column 2 (centre 2.5, the shared edge) all face 0.
    for (int j = 0; j < 4; ++j) EXPECT_EQ(ownerAt(m, 1 + 2, 1 + j), 1u) << j;
    // Face 0: centre (1.5, 0.5): the hypotenuse from (0.5,0) to (2.5,4) has x = 0.5 + y/2 = 0.75 at y 0.5 -> inside.
    EXPECT_EQ(ownerAt(m, 1 + 1, 1 + 0), 1u);
    EXPECT_EQ(ownerAt(m, 1 + 0, 1 + 0), AtlasPageMap::kFree);  // x 0.5 < 0.75
    EXPECT_EQ(ownerAt(m, 1 + 0, 1 + 1), AtlasPageMap::kFree);  // x 0.5 < 1.25
    // Face 1: centre (3.5, 1.5): edge from (2.5,0) to (4.5,4) has x = 2.5 + y/2 = 3.25 -> outside.
    EXPECT_EQ(ownerAt(m, 1 + 3, 1 + 1), AtlasPageMap::kFree);
    EXPECT_EQ(ownerAt(m, 1 + 3, 1 + 3), 2u);  // centre (3.5, 3.5): 3.5 <= 4.25
    // Centre (4.5, 3.5): x 4.5 > 4.25, outside; (3.5, 2.5): 3.5 <= 3.75 inside.
    EXPECT_EQ(ownerAt(m, 1 + 4, 1 + 3), AtlasPageMap::kFree);
    EXPECT_EQ(ownerAt(m, 1 + 3, 1 + 2), 2u);
}

TEST(AtlasRaster, JitteredGridHasNoCracksAndOwnersContainTheirCentres) {
    // An 8x8 grid of 5-texel cells with jittered inner vertices, each cell two
    // triangles (alternating diagonals and windings).
    constexpr int kCells = 8;
    constexpr double kCell = 5.0;
    Builder b({64, 64}, 2);
    b.chart({3, 5}, {40, 40}, {100.25, -20.5});
    std::vector<glm::dvec2> v((kCells + 1) * (kCells + 1));
    uint32_t state = 99;
    auto jitter = [&] {
        state = state * 1664525u + 1013904223u;
        return ((state >> 8) / static_cast<double>(1u << 24) - 0.5) * 2.2;
    };
    for (int y = 0; y <= kCells; ++y)
        for (int x = 0; x <= kCells; ++x) {
            const bool inner = x > 0 && y > 0 && x < kCells && y < kCells;
            v[y * (kCells + 1) + x] = glm::dvec2(100.25 + x * kCell + (inner ? jitter() : 0),
                                                 -20.5 + y * kCell + (inner ? jitter() : 0));
        }
    std::vector<Tri> tris;
    for (int y = 0; y < kCells; ++y)
        for (int x = 0; x < kCells; ++x) {
            const glm::dvec2 a = v[y * (kCells + 1) + x], c = v[y * (kCells + 1) + x + 1];
            const glm::dvec2 d = v[(y + 1) * (kCells + 1) + x], e = v[(y + 1) * (kCells + 1) + x + 1];
            if ((x + y) % 2) {
                tris.push_back({{a, c, e}});
                tris.push_back({{a, d, e}});
            } else {
                tris.push_back({{a, c, d}});
                tris.push_back({{c, e, d}});
            }
        }
    for (const Tri& t : tris) b.face(t);
    const AtlasRaster r = rasterizeAtlas(b.charts, b.layout, 0);
    const AtlasPageMap& m = r.pages[0];
    size_t owned = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const glm::dvec2 c(x + 0.5, y + 0.5);
            const uint32_t o = ownerAt(m, x, y);
            owned += o != AtlasPageMap::kFree;
            // The grid covers page [5, 45] x [7, 47].
            const bool inside = c.x > 5 && c.x < 45 && c.y > 7 && c.y < 47;
            if (!inside) {
                EXPECT_EQ(o, AtlasPageMap::kFree) << x << "," << y;
                continue;
            }
            ASSERT_NE(o, AtlasPageMap::kFree) << "crack at " << x << "," << y;
            // The owner contains the centre (up to the 1/256 texel snapping).
            EXPECT_GT(edgeMargin(r.faces[o - 1].corners, c), -0.01) << x << "," << y;
            // Any face containing it clearly, with a lower index, would have won.
            for (uint32_t f = 0; f + 1 < o; ++f) EXPECT_LT(edgeMargin(r.faces[f].corners, c), 0.01);
        }
    EXPECT_EQ(owned, 40u * 40u);
}

TEST(AtlasRaster, TinyFaceGetsItsCentroidTexel) {
    Builder b({16, 16}, 1);
    b.chart({0, 0}, {4, 4});
    b.face({{{0, 0}, {2, 0}, {0, 2}}});  // covers interior texels (0,0), (1,0), (0,1)
    // Inside interior texel (2, 2), away from its centre (2.5, 2.5).
    const uint32_t tiny = b.face({{{2.1, 2.1}, {2.3, 2.1}, {2.1, 2.3}}});
    // A degenerate face (a segment) whose centroid falls in interior texel (3, 0).
    const uint32_t flat = b.face({{{3.2, 0.2}, {3.4, 0.4}, {3.6, 0.6}}});
    // Tiny, inside texel (0, 0), already taken by face 0: owns nothing.
    const uint32_t orphan = b.face({{{0.1, 0.1}, {0.2, 0.1}, {0.1, 0.2}}});
    const AtlasRaster r = rasterizeAtlas(b.charts, b.layout, 0);
    const AtlasPageMap& m = r.pages[0];
    EXPECT_EQ(ownerAt(m, 1 + 2, 1 + 2), tiny + 1);
    EXPECT_EQ(ownerAt(m, 1 + 3, 1 + 0), flat + 1);
    EXPECT_EQ(ownerAt(m, 1 + 0, 1 + 0), 1u);
    EXPECT_EQ(ownerAt(m, 1 + 1, 1 + 0), 1u);
    EXPECT_EQ(ownerAt(m, 1 + 0, 1 + 1), 1u);
    EXPECT_EQ(ownerAt(m, 1 + 1, 1 + 1), AtlasPageMap::kFree);  // centre (1.5,1.5) beyond x + y = 2
    EXPECT_EQ(std::count(m.owner.begin(), m.owner.end(), orphan + 1), 0);
    EXPECT_EQ(r.faces_without_texel, 1u);
}

TEST(AtlasRaster, GutterRingsHandComputed) {
    // Rectangle 8x8 at the page origin, gutter 2. Face A owns texel (2, 2),
    // face B texel (3, 3). Ring 1 takes, per free texel, the owner of its
    // first owned neighbour in the order left, right, up, down, up-left,
    // up-right, down-left, down-right. Upper case: face texels; lower: gutter.
    Builder b({16, 16}, 2);
    b.chart({0, 0}, {4, 4});
    b.face({{{0.2, 0.2}, {0.9, 0.2}, {0.2, 0.9}}});  // page texel (2, 2)
    b.face({{{1.2, 1.2}, {1.9, 1.2}, {1.2, 1.9}}});  // page texel (3, 3)
    const char* expected_ring1[8] = {
        "........",  //
        ".aaa....",  // (1,1): down-right A; (2,1): down A; (3,1): down-left A
        ".aAab...",  // (1,2): right A; (3,2): left A; (4,2): down-left B
        ".abBb...",  // (1,3): up-right A; (2,3): right B (before up A); (4,3): left B
        "..bbb...",  // (2,4): up-right B; (3,4): up B; (4,4): up-left B
        "........", "........", "........",
    };
    auto check = [&](const AtlasRaster& r, const char* const* rows) {
        const AtlasPageMap& m = r.pages[0];
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                const char c = rows[y][x];
                const uint32_t want = c == '.' ? 0u : (c == 'a' || c == 'A') ? 1u : 2u;
                const uint8_t want_gutter = (c == 'a' || c == 'b') ? 1 : 0;
                EXPECT_EQ(ownerAt(m, x, y), want) << x << "," << y;
                EXPECT_EQ(bool(m.gutter[static_cast<size_t>(y) * m.width + x]), bool(want_gutter)) << x << "," << y;
            }
    };
    check(rasterizeAtlas(b.charts, b.layout, 1), expected_ring1);

    // Ring 2 reads ring 1 (worked through by hand, first owned neighbour in order):
    //  (0,0): down-right (1,1) a; (1..3,0): down a; (4,0): down-left (3,1) a;
    //  (0,1..3): right a; (4,1): left (3,1) a; (5,1): down-left (4,2) b;
    //  (5,2..4): left b; (0,4): up-right (1,3) a; (1,4): right (2,4) b;
    //  (1,5): up-right (2,4) b; (2..4,5): up b; (5,5): up-left (4,4) b.
    const char* expected_ring2[8] = {
        "aaaaa...",  //
        "aaaaab..",  //
        "aaAabb..",  //
        "aabBbb..",  //
        "abbbbb..",  //
        ".bbbbb..",  //
        "........", "........",
    };
    const AtlasRaster r2 = rasterizeAtlas(b.charts, b.layout, 2);
    check(r2, expected_ring2);
    EXPECT_EQ(std::count(r2.pages[0].gutter.begin(), r2.pages[0].gutter.end(), true), 32);
}

TEST(AtlasRaster, GutterNeighbourOrder) {
    // Free texel (3, 3) of an 8x8 rectangle (gutter 2) surrounded by one-texel
    // faces at some of its neighbours: it takes the first in the order left,
    // right, up, down, up-left, up-right, down-left, down-right.
    const glm::ivec2 offsets[8] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
    for (int first = 0; first < 8; ++first) {
        Builder b({16, 16}, 2);
        b.chart({0, 0}, {4, 4});
        // Faces at neighbours first .. 7, listed in reverse so face index and order disagree.
        for (int n = 7; n >= first; --n) {
            const glm::dvec2 t = glm::dvec2(glm::ivec2(1, 1) + offsets[n]);  // interior texel
            b.face({{t + glm::dvec2(0.2, 0.2), t + glm::dvec2(0.9, 0.2), t + glm::dvec2(0.2, 0.9)}});
        }
        const AtlasRaster r = rasterizeAtlas(b.charts, b.layout, 1);
        const uint32_t face_of_first = static_cast<uint32_t>(7 - first);
        EXPECT_EQ(ownerAt(r.pages[0], 3, 3), face_of_first + 1) << "first neighbour " << first;
        EXPECT_TRUE(r.pages[0].gutter[3 * 16 + 3]);
    }
}

TEST(AtlasRaster, GutterStaysInsideTheChartRectangle) {
    // Chart 0's face touches the right border of its interior; chart 1's
    // rectangle starts right after chart 0's, so chart 0's rings stop there.
    Builder b({32, 16}, 2);
    b.chart({0, 0}, {3, 3});
    b.face({{{2, 0}, {3, 0}, {3, 3}}});  // interior column 2 (page x 4)
    b.chart({7, 0}, {3, 3});
    b.face({{{0, 0}, {3, 0}, {0, 3}}});
    const AtlasRaster r = rasterizeAtlas(b.charts, b.layout, 2);
    const AtlasPageMap& m = r.pages[0];
    EXPECT_EQ(ownerAt(m, 4, 2), 1u);
    EXPECT_EQ(ownerAt(m, 5, 2), 1u);  // ring 1
    EXPECT_EQ(ownerAt(m, 6, 2), 1u);  // ring 2, the rectangle's last column
    EXPECT_EQ(ownerAt(m, 7, 2), 2u);  // chart 1's rectangle: its own ring 2
    EXPECT_EQ(ownerAt(m, 9, 2), 2u);  // chart 1's face
    for (int y = 0; y < 16; ++y) {
        EXPECT_NE(ownerAt(m, 7, y), 1u);
        EXPECT_NE(ownerAt(m, 6, y), 2u);
    }
}

TEST(AtlasRaster, FacesOutsideChartsOwnNothing) {
    Builder b({16, 16}, 1);
    const uint32_t u0 = b.unseenFace();
    b.chart({0, 0}, {4, 4});
    b.face({{{0, 0}, {4, 0}, {0, 4}}});
    const uint32_t u1 = b.unseenFace();
    const AtlasRaster r = rasterizeAtlas(b.charts, b.layout, 1);
    ASSERT_EQ(r.faces.size(), 3u);
    EXPECT_EQ(r.faces[u0].page, FaceTexels::kNoPage);
    EXPECT_EQ(r.faces[u1].page, FaceTexels::kNoPage);
    EXPECT_EQ(r.faces[1].page, 0u);
    const AtlasPageMap& m = r.pages[0];
    EXPECT_EQ(std::count(m.owner.begin(), m.owner.end(), u0 + 1), 0);
    EXPECT_EQ(std::count(m.owner.begin(), m.owner.end(), u1 + 1), 0);
    EXPECT_GT(std::count(m.owner.begin(), m.owner.end(), 2u), 0);
    EXPECT_EQ(r.faces_without_texel, 0u);
}

TEST(AtlasRaster, CornersArePageTexels) {
    Builder b({32, 32}, 2);
    b.chart({5, 7}, {10, 10}, {-3.5, 40.25});
    b.layout.placements[0].scale = 0.5;
    b.layout.placements[0].origin = glm::dvec2(7, 9) - glm::dvec2(-3.5, 40.25) * 0.5;
    const Tri uv{{{-3.5, 40.25}, {10.5, 40.25}, {-3.5, 50.25}}};
    b.face(uv);
    const AtlasRaster r = rasterizeAtlas(b.charts, b.layout, 0);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.faces[0].corners[k], b.layout.pageTexel(b.layout.placements[0], uv[k]));
    EXPECT_EQ(r.faces[0].corners[0], glm::dvec2(7, 9));
    EXPECT_EQ(r.faces[0].corners[1], glm::dvec2(14, 9));
}

TEST(AtlasRaster, BadInputIsNamed) {
    Builder b({16, 16}, 1);
    b.chart({0, 0}, {4, 4});
    b.face({{{0, 0}, {4, 0}, {0, 4}}});
    EXPECT_NE(errorOf(b.charts, b.layout, 2).find("gutter: expected 0 .. 1 rings"), std::string::npos)
        << errorOf(b.charts, b.layout, 2);
    Builder bad = b;
    bad.layout.placements.pop_back();
    EXPECT_NE(errorOf(bad.charts, bad.layout, 1).find("expected one placement per chart (1), got 0"),
              std::string::npos);
    bad = b;
    bad.layout.placements[0].page = 3;
    EXPECT_NE(errorOf(bad.charts, bad.layout, 1).find("chart 0: expected a page below 1, got 3"), std::string::npos);
    bad = b;
    bad.charts.chart_of_face[0] = ChartSet::kNoChart;
    EXPECT_NE(errorOf(bad.charts, bad.layout, 1).find("chart 0: face 0 is not a face of this chart"),
              std::string::npos);
    bad = b;
    bad.charts.charts[0].faces.push_back(7);
    EXPECT_NE(errorOf(bad.charts, bad.layout, 1).find("face 7 is not a face of this chart (1 faces)"),
              std::string::npos);
    bad = b;
    bad.charts.face_uv[0][2].y = std::nan("");
    EXPECT_NE(errorOf(bad.charts, bad.layout, 1).find("face 0 corner 2: expected a finite page position"),
              std::string::npos)
        << errorOf(bad.charts, bad.layout, 1);
    bad = b;
    bad.charts.face_uv.pop_back();
    EXPECT_NE(errorOf(bad.charts, bad.layout, 1).find("expected face UVs for every face (1), got 0"),
              std::string::npos);
}

// Uniform in [lo, hi) from the raw engine output (std distributions differ
// between standard libraries).
double uniform(std::mt19937& rng, double lo, double hi) { return lo + (hi - lo) * (double(rng()) / 4294967296.0); }

// A grid of `columns` x `rows` charts of 20 x 20 texels (gutter 2, rectangles
// 24 apart plus `spacing`), each a few jittered triangles: a fan over the
// square, a sliver and a tiny face (the centroid rule).
Builder chartGrid(int columns, int rows, int spacing, uint32_t seed) {
    std::mt19937 rng(seed);
    const int step = 24 + spacing;
    Builder b({columns * step, rows * step});
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < columns; ++i) {
            b.chart({i * step, j * step}, {20, 20});
            const glm::dvec2 c(10 + uniform(rng, -3, 3), 10 + uniform(rng, -3, 3));
            const std::array<glm::dvec2, 4> corner{glm::dvec2(uniform(rng, 0, 2), uniform(rng, 0, 2)),
                                                   glm::dvec2(20 - uniform(rng, 0, 2), uniform(rng, 0, 2)),
                                                   glm::dvec2(20 - uniform(rng, 0, 2), 20 - uniform(rng, 0, 2)),
                                                   glm::dvec2(uniform(rng, 0, 2), 20 - uniform(rng, 0, 2))};
            for (int k = 0; k < 4; ++k) b.face({corner[k], corner[(k + 1) % 4], c});
            b.face({c, c + glm::dvec2(0.3, 0.01), c + glm::dvec2(0.6, 0.02)});    // a sliver
            b.face({c, c + glm::dvec2(0.1, 0.0), c + glm::dvec2(0.0, 0.1)});      // tiny
        }
    return b;
}

TEST(AtlasRaster, ManyChartsGiveWhatEachChartGivesAlone) {
    const Builder grid = chartGrid(15, 14, 1, 5);  // 210 charts: split over two threads
    const AtlasRaster all = rasterizeAtlas(grid.charts, grid.layout, 2);
    const AtlasPageMap& m = all.pages[0];
    size_t without = 0, owned = 0, gutters = 0;
    for (uint32_t c = 0; c < grid.charts.charts.size(); ++c) {
        const ChartPlacement& pl = grid.layout.placements[c];
        Builder alone(grid.layout.page_sizes[0]);
        alone.chart(pl.rect_min, pl.rect_size - 2 * grid.layout.gutter, grid.charts.charts[c].uv_min);
        const std::vector<uint32_t>& faces = grid.charts.charts[c].faces;
        for (uint32_t f : faces) alone.face(grid.charts.face_uv[f]);
        const AtlasRaster one = rasterizeAtlas(alone.charts, alone.layout, 2);
        without += one.faces_without_texel;
        const AtlasPageMap& o = one.pages[0];
        size_t wrong = 0;
        for (int y = pl.rect_min.y; y < pl.rect_min.y + pl.rect_size.y; ++y)
            for (int x = pl.rect_min.x; x < pl.rect_min.x + pl.rect_size.x; ++x) {
                const uint32_t local = ownerAt(o, x, y);
                const uint32_t expected = local == AtlasPageMap::kFree ? local : faces[local - 1] + 1;
                const size_t i = static_cast<size_t>(y) * m.width + x;
                wrong += ownerAt(m, x, y) != expected || m.gutter[i] != o.gutter[i];
                owned += expected != AtlasPageMap::kFree;
                gutters += o.gutter[i];
            }
        EXPECT_EQ(wrong, 0u) << "chart " << c;
    }
    EXPECT_EQ(all.faces_without_texel, without);
    EXPECT_GT(owned, 210u * 400u);  // the squares are covered ...
    EXPECT_GT(gutters, 210u * 80u);  // ... and ringed
    for (size_t f = 0; f < grid.charts.face_uv.size(); ++f) EXPECT_EQ(all.faces[f].page, 0u) << f;
}

// Overlapping rectangles (the packer never makes them) keep the one-thread
// rule: the earlier chart takes a contested texel, however many charts.
TEST(AtlasRaster, OverlappingRectanglesStayInChartOrder) {
    Builder grid = chartGrid(15, 14, 1, 9);
    // Chart 105 (where a split by area starts the second thread) moved onto
    // chart 104 (the first thread's last): split, the later chart would be
    // drawn first.
    const ChartPlacement& earlier = grid.layout.placements[104];
    ChartPlacement& last = grid.layout.placements[105];
    const glm::ivec2 shift = earlier.rect_min + glm::ivec2(3, 2) - last.rect_min;
    last.rect_min += shift;
    last.origin += glm::dvec2(shift);
    const AtlasRaster all = rasterizeAtlas(grid.charts, grid.layout, 2);
    const AtlasPageMap& m = all.pages[0];
    const std::vector<uint32_t>& first = grid.charts.charts[104].faces;
    const std::vector<uint32_t>& moved = grid.charts.charts[105].faces;
    size_t first_wins = 0, moved_wins = 0;
    for (int y = last.rect_min.y; y < last.rect_min.y + 21; ++y)
        for (int x = last.rect_min.x; x < last.rect_min.x + 21; ++x) {
            const uint32_t own = ownerAt(m, x, y);
            if (own == AtlasPageMap::kFree) continue;
            first_wins += std::find(first.begin(), first.end(), own - 1) != first.end();
            moved_wins += std::find(moved.begin(), moved.end(), own - 1) != moved.end();
        }
    EXPECT_GT(first_wins, 300u);
    EXPECT_EQ(moved_wins, 0u);  // all its texels there were taken by the earlier chart
}

}  // namespace
}  // namespace vktex
