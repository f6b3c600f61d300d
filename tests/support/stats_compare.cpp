#include "support/stats_compare.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

namespace vktex::test {
namespace {

void expectNearRel(double got, double want, const char* what, const char* field, uint32_t face) {
    EXPECT_NEAR(got, want, kStatsRelTolerance * std::max(1.0, std::abs(want)))
        << what << " " << field << " of face " << face;
}

}  // namespace

void expectSameStats(const std::vector<FaceViewStats>& gpu, const std::vector<FaceViewStats>& cpu, const char* what) {
    ASSERT_EQ(gpu.size(), cpu.size()) << what;
    for (size_t i = 0; i < gpu.size(); ++i) {
        const FaceViewStats &g = gpu[i], &c = cpu[i];
        ASSERT_EQ(g.face, c.face) << what << " entry " << i;
        EXPECT_EQ(g.photo, c.photo) << what << " entry " << i;
        EXPECT_EQ(g.visible_pixels, c.visible_pixels) << what << " face " << g.face;
        EXPECT_EQ(g.subpixel, c.subpixel) << what << " face " << g.face;
        EXPECT_EQ(g.back_facing, c.back_facing) << what << " face " << g.face;
        EXPECT_EQ(g.projected_area, c.projected_area) << what << " face " << g.face;
        expectNearRel(g.visible_fraction, c.visible_fraction, what, "visible_fraction", g.face);
        expectNearRel(g.mean_cos, c.mean_cos, what, "mean_cos", g.face);
        expectNearRel(g.gmi, c.gmi, what, "gmi", g.face);
        for (int k = 0; k < 3; ++k) expectNearRel(g.mean_colour[k], c.mean_colour[k], what, "mean_colour", g.face);
    }
}

}  // namespace vktex::test
