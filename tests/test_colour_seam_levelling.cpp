// levelSeams (colour/seam_levelling.h) on a hand-built atlas: a flat grid of
// quads cut into two charts along a seam, each chart's texels painted by a
// known function. Checks the global offsets (a constant jump is split half and
// half, detail inside a chart is kept), the local blend (a jump that varies
// along the seam, and its reach), what is never touched (holes, free texels,
// alpha codes, outliers) and bad input.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "atlas/atlas_raster.h"
#include "atlas/mesh_adjacency.h"
#include "colour/seam_levelling.h"
#include "core/error.h"
#include "support/error_text.h"
#include "texturing/atlas_fill.h"

namespace vktex {
namespace {

constexpr int kCols = 8, kRows = 4, kQuad = 8;  // quads, texels per quad side
constexpr int kChartW = kCols / 2 * kQuad, kChartH = kRows * kQuad;
constexpr int kGutter = 2;
constexpr int kChart1X = kChartW + 3 * kGutter;  // page x of chart 1's interior
constexpr uint32_t kStrict = 255u << 24;

// Colour of a texel of chart c at interior position (x, y), 0..255 each channel.
using Paint = std::function<glm::vec3(int chart, int x, int y)>;

struct SeamScene {
    Mesh mesh;
    ChartSet charts;
    AtlasRaster raster;
    FaceAdjacency adjacency;
    std::vector<std::vector<uint32_t>> pages;

    // Chart 0: quad columns 0..3, chart 1: 4..7 (the seam is x = 4 in mesh units).
    SeamScene() {
        for (int y = 0; y <= kRows; ++y)
            for (int x = 0; x <= kCols; ++x) mesh.positions.push_back({double(x), double(y), 0.0});
        auto v = [](int x, int y) { return uint32_t(y * (kCols + 1) + x); };
        AtlasLayout layout;
        layout.page_sizes.push_back({2 * kChartW + 6 * kGutter, kChartH + 2 * kGutter});
        layout.gutter = kGutter;
        for (int c = 0; c < 2; ++c) {
            Chart chart;
            chart.uv_min = {double(c * kChartW), 0.0};
            chart.uv_max = chart.uv_min + glm::dvec2(kChartW, kChartH);
            charts.charts.push_back(chart);
            ChartPlacement p;
            p.rect_min = {c == 0 ? 0 : kChart1X - kGutter, 0};
            p.rect_size = {kChartW + 2 * kGutter, kChartH + 2 * kGutter};
            p.origin = glm::dvec2(p.rect_min + kGutter) - chart.uv_min;
            layout.placements.push_back(p);
        }
        for (int y = 0; y < kRows; ++y) {
            for (int x = 0; x < kCols; ++x) {
                const uint32_t c = x < kCols / 2 ? 0 : 1;
                const glm::uvec3 tris[2] = {{v(x, y), v(x + 1, y), v(x + 1, y + 1)}, {v(x, y), v(x + 1, y + 1), v(x, y + 1)}};
                for (const glm::uvec3& t : tris) {
                    const uint32_t f = uint32_t(mesh.faces.size());
                    mesh.faces.push_back(t);
                    std::array<glm::dvec2, 3> uv;
                    for (int k = 0; k < 3; ++k)
                        uv[k] = glm::dvec2(mesh.positions[t[k]].x, mesh.positions[t[k]].y) * double(kQuad);
                    charts.face_uv.push_back(uv);
                    charts.chart_of_face.push_back(c);
                    charts.chart_photo.push_back(c);
                    charts.charts[c].faces.push_back(f);
                }
            }
        }
        raster = rasterizeAtlas(charts, layout, kGutter);
        adjacency = buildFaceAdjacency(mesh);
    }

    const AtlasPageMap& page() const { return raster.pages[0]; }
    int width() const { return page().width; }
    // Chart of an owned page texel, or -1.
    int chartAt(int x, int y) const {
        const uint32_t own = page().owner[size_t(y) * width() + x];
        return own == 0 ? -1 : int(charts.chart_of_face[own - 1]);
    }
    // Interior position of a page texel in its chart's frame.
    glm::ivec2 local(int x, int y) const { return {chartAt(x, y) == 0 ? x - kGutter : x - kChart1X, y - kGutter}; }

    void paint(const Paint& colour) {
        pages.assign(1, std::vector<uint32_t>(page().owner.size(), 0));
        for (int y = 0; y < page().height; ++y)
            for (int x = 0; x < width(); ++x) {
                const int c = chartAt(x, y);
                if (c < 0) continue;
                const glm::ivec2 p = local(x, y);
                const glm::vec3 rgb = colour(c, p.x, p.y);
                pages[0][size_t(y) * width() + x] =
                    uint32_t(rgb.x) | (uint32_t(rgb.y) << 8) | (uint32_t(rgb.z) << 16) | kStrict;
            }
    }
    glm::vec3 rgb(int x, int y) const {
        const uint32_t t = pages[0][size_t(y) * width() + x];
        return {float(t & 0xFF), float((t >> 8) & 0xFF), float((t >> 16) & 0xFF)};
    }
    SeamLevellingReport level(const SeamLevellingOptions& options) {
        SeamLevellingReport report;
        levelSeams(mesh, adjacency, charts, raster, pages, options, &report);
        return report;
    }
};

float maxAbs(glm::vec3 v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

SeamLevellingOptions globalOnly() {
    SeamLevellingOptions o;
    o.local = false;
    return o;
}

TEST(SeamLevelling, AConstantJumpIsSplitHalfAndHalf) {
    SeamScene s;
    s.paint([](int c, int, int) { return c == 0 ? glm::vec3(100, 110, 120) : glm::vec3(140, 130, 100); });
    const SeamLevellingReport r = s.level(globalOnly());
    EXPECT_EQ(r.seam_edges, size_t(kRows));  // the vertical edges at x = 4
    EXPECT_DOUBLE_EQ(r.seam_length, double(kRows));
    EXPECT_EQ(r.seam_pairs, size_t(kRows + 1));  // the seam's vertices, one (chart 0, chart 1) pair each
    EXPECT_EQ(r.chart_vertices, size_t(2 * (kCols / 2 + 1) * (kRows + 1)));
    EXPECT_NEAR(r.rms_before, std::sqrt((40.0 * 40 + 20 * 20 + 20 * 20) / 3), 1e-9);
    EXPECT_LT(r.rms_after_global, 1.0);
    // Both charts move to the middle, everywhere (a constant offset costs no smoothness).
    for (int y = 0; y < s.page().height; ++y)
        for (int x = 0; x < s.width(); ++x)
            if (s.chartAt(x, y) >= 0) {
                ASSERT_LE(maxAbs(s.rgb(x, y) - glm::vec3(120, 120, 110)), 1.0f) << x << "," << y;
            }
}

TEST(SeamLevelling, DetailInsideAChartIsKept) {
    SeamScene s;
    // A 4-texel checker, continuous across the seam (which runs through the
    // middle of a column of cells), over a jump of 40 levels.
    auto paint = [](int c, int x, int y) {
        const int gx = x + c * kChartW;
        const float detail = float(((gx + 2) / 4 + y / 4) % 2) * 30.0f;
        return glm::vec3(c == 0 ? 80.0f : 120.0f) + detail;
    };
    s.paint(paint);
    s.level(globalOnly());
    // Away from the seam every texel keeps its checker contrast: texel minus
    // its painted value is the same (within rounding) across the chart.
    for (int c = 0; c < 2; ++c) {
        float lo = 1e9f, hi = -1e9f;
        for (int y = 0; y < s.page().height; ++y)
            for (int x = 0; x < s.width(); ++x) {
                if (s.chartAt(x, y) != c || s.raster.pages[0].gutter[size_t(y) * s.width() + x]) continue;
                const glm::ivec2 p = s.local(x, y);
                const float shift = s.rgb(x, y).x - paint(c, p.x, p.y).x;
                lo = std::min(lo, shift);
                hi = std::max(hi, shift);
            }
        // The checker's 30 levels are kept; the offsets vary by a few levels
        // only (the seam points see different checker phases on either side).
        EXPECT_LE(hi - lo, 4.0f) << "chart " << c;
        EXPECT_NEAR((lo + hi) / 2, c == 0 ? 20.0f : -20.0f, 2.0f) << "chart " << c;
    }
}

TEST(SeamLevelling, TheLocalBlendLevelsAJumpThatVariesAlongTheSeam) {
    SeamScene s;
    // Chart 1 is brighter by 0 .. 30 levels in a wave of 12 rows along the
    // seam: per-vertex offsets (8 texels apart) cannot follow that.
    auto paint = [](int c, int, int y) {
        const double wave = 0.5 + 0.5 * std::sin(2.0 * 3.14159265358979 * (y + 0.5) / 12.0);
        return glm::vec3(float(100.0 + (c == 1 ? 30.0 * wave : 0.0)));
    };
    s.paint(paint);
    const SeamLevellingReport global = s.level(globalOnly());
    s.paint(paint);
    SeamLevellingOptions both;
    both.band = 6;
    const SeamLevellingReport r = s.level(both);
    EXPECT_NEAR(r.rms_after_global, global.rms_after_global, 1e-9);
    EXPECT_GT(r.rms_after_global, 8.0);
    EXPECT_LT(r.rms_after_local, r.rms_after_global / 4);
    EXPECT_GT(r.texels_local, size_t(0));
    // Reach: chart 1 texels more than band + 1 steps from the seam keep their
    // colour after the global step (compare with the global-only result).
    SeamScene g;
    g.paint(paint);
    g.level(globalOnly());
    for (int y = kGutter; y < kGutter + kChartH; ++y)
        for (int x = kChart1X + both.band + 2; x < kChart1X + kChartW; ++x)
            ASSERT_EQ(s.rgb(x, y), g.rgb(x, y)) << x << "," << y;
    // Next to the seam both sides now agree within a few levels.
    for (int y = kGutter + 1; y < kGutter + kChartH - 1; ++y)
        EXPECT_LE(maxAbs(s.rgb(kChart1X, y) - s.rgb(kGutter + kChartW - 1, y)), 6.0f) << "row " << y;
}

TEST(SeamLevelling, HolesFreeTexelsAndCodesAreNotTouched) {
    SeamScene s;
    s.paint([](int c, int, int) { return glm::vec3(c == 0 ? 60.0f : 100.0f); });
    // Row 10 of chart 1 unsampled (a hole), and a lenient sample next to the seam.
    const int hole_y = kGutter + 10;
    for (int x = kChart1X; x < kChart1X + kChartW; ++x) s.pages[0][size_t(hole_y) * s.width() + x] = kAlphaUnsampled << 24;
    const size_t lenient = size_t(kGutter + 20) * s.width() + kChart1X;
    s.pages[0][lenient] = (s.pages[0][lenient] & 0xFFFFFFu) | (150u << 24);
    const std::vector<uint32_t> before = s.pages[0];
    s.level(SeamLevellingOptions{});
    for (size_t i = 0; i < before.size(); ++i) {
        ASSERT_EQ(s.pages[0][i] >> 24, before[i] >> 24) << "alpha code of texel " << i;
        if ((before[i] >> 24) < kAlphaSampled) {
            ASSERT_EQ(s.pages[0][i], before[i]) << "texel " << i;
        }
    }
    EXPECT_NE(s.pages[0][lenient], before[lenient]);  // lenient texels are levelled, only not measured
}

TEST(SeamLevelling, ADifferenceBeyondTheLimitIsLeftAlone) {
    SeamScene s;
    s.paint([](int c, int, int) { return glm::vec3(c == 0 ? 20.0f : 220.0f); });
    const std::vector<uint32_t> before = s.pages[0];
    SeamLevellingOptions o = globalOnly();
    o.max_difference = 150;  // the jump is 200
    const SeamLevellingReport r = s.level(o);
    EXPECT_GT(r.outlier_points, size_t(0));
    EXPECT_EQ(r.seam_points, size_t(0));
    EXPECT_EQ(r.seam_pairs, size_t(0));
    EXPECT_EQ(s.pages[0], before);
}

using test::errorOf;

TEST(SeamLevelling, BadInputIsReported) {
    SeamScene s;
    s.paint([](int, int, int) { return glm::vec3(100.0f); });
    SeamLevellingOptions o;
    o.smoothness = 0;
    EXPECT_EQ(errorOf([&] { s.level(o); }), "seam levelling: smoothness is 0; expected a finite value > 0");
    o = {};
    o.band = -1;
    EXPECT_EQ(errorOf([&] { s.level(o); }), "seam levelling: band is -1; expected 0 .. 1024 texels");
    s.pages.push_back({});
    EXPECT_EQ(errorOf([&] { s.level({}); }), "seam levelling: 2 texel pages for 1 atlas pages");
    s.pages.pop_back();
    s.pages[0].pop_back();
    EXPECT_NE(errorOf([&] { s.level({}); }).find("page 0 has"), std::string::npos);
}

}  // namespace
}  // namespace vktex
