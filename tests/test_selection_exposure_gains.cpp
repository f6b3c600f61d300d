// Exposure gains on synthetic statistics: photos with known per-channel gains
// looking at faces of random albedo. Checks the recovered gains (up to the
// unobservable common factor, fixed to a geometric mean of 1), the agreement of
// compensated colours, robustness to an occluder, the photos without evidence,
// the clamp, and the errors on malformed input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "selection/exposure_gains.h"

using vktex::Error;
using vktex::ExposureGains;
using vktex::ExposureOptions;
using vktex::FaceViewStats;
using vktex::solveExposureGains;

namespace {

// Uniform in [lo, hi) from the raw engine output (std distributions differ
// between standard libraries).
double uniform(std::mt19937& rng, double lo, double hi) {
    return lo + (hi - lo) * (double(rng()) / 4294967296.0);
}

FaceViewStats entry(uint32_t face, uint32_t photo, glm::vec3 colour, uint32_t pixels = 100) {
    FaceViewStats s;
    s.face = face;
    s.photo = photo;
    s.visible_pixels = pixels;
    s.projected_area = float(pixels);
    s.visible_fraction = 1.0f;
    s.mean_cos = 1.0f;
    s.mean_colour = colour;
    return s;
}

struct Scene {
    std::vector<glm::dvec3> exposure;  // per photo: observed colour = albedo * exposure
    std::vector<glm::dvec3> albedo;    // per face
    std::vector<FaceViewStats> stats;
};

// `faces` faces, each seen by 2-4 distinct photos of `photos`, exposures per
// channel in 0.7..1.3, albedos in 0.1..0.7 (so every observation stays within
// the usable range), 16-600 visible pixels.
Scene makeScene(uint32_t photos, uint32_t faces, uint32_t seed) {
    std::mt19937 rng(seed);
    Scene scene;
    for (uint32_t p = 0; p < photos; ++p)
        scene.exposure.emplace_back(uniform(rng, 0.7, 1.3), uniform(rng, 0.7, 1.3), uniform(rng, 0.7, 1.3));
    for (uint32_t f = 0; f < faces; ++f) {
        const glm::dvec3 a(uniform(rng, 0.1, 0.7), uniform(rng, 0.1, 0.7), uniform(rng, 0.1, 0.7));
        scene.albedo.push_back(a);
        std::vector<uint32_t> seen(photos);
        for (uint32_t p = 0; p < photos; ++p) seen[p] = p;
        const uint32_t k = 2 + rng() % 3;
        for (uint32_t i = 0; i < k; ++i) std::swap(seen[i], seen[i + rng() % (photos - i)]);
        seen.resize(k);
        std::sort(seen.begin(), seen.end());
        for (uint32_t p : seen)
            scene.stats.push_back(entry(f, p, glm::vec3(a * scene.exposure[p]), 16 + rng() % 585));
    }
    return scene;
}

// Largest relative deviation of gain * exposure from its geometric mean over
// the photos (0 when the gains undo the exposures up to a common factor).
double gainError(const std::vector<glm::vec3>& gains, const Scene& scene) {
    double worst = 0;
    for (int c = 0; c < 3; ++c) {
        double log_mean = 0;
        for (size_t p = 0; p < scene.exposure.size(); ++p)
            log_mean += std::log(double(gains[p][c]) * scene.exposure[p][c]);
        log_mean /= double(scene.exposure.size());
        for (size_t p = 0; p < scene.exposure.size(); ++p)
            worst = std::max(worst, std::abs(double(gains[p][c]) * scene.exposure[p][c] /
                                             std::exp(log_mean) - 1.0));
    }
    return worst;
}

std::string errorOf(const std::vector<FaceViewStats>& stats, size_t photos, const ExposureOptions& options = {}) {
    try {
        solveExposureGains(stats, photos, options);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST(ExposureGains, RecoversKnownGains) {
    const Scene scene = makeScene(6, 400, 7);
    const ExposureGains result = solveExposureGains(scene.stats, 6);
    ASSERT_EQ(result.gains.size(), 6u);
    EXPECT_LT(gainError(result.gains, scene), 0.01);
    // The gauge: geometric mean 1 per channel.
    for (int c = 0; c < 3; ++c) {
        double log_sum = 0;
        for (const glm::vec3& g : result.gains) log_sum += std::log(double(g[c]));
        EXPECT_NEAR(log_sum, 0.0, 1e-5) << "channel " << c;
    }
    // Compensated colours of a face agree across its photos.
    double worst = 0;
    for (size_t i = 1; i < scene.stats.size(); ++i) {
        const FaceViewStats& a = scene.stats[i - 1];
        const FaceViewStats& b = scene.stats[i];
        if (a.face != b.face) continue;
        const glm::vec3 d = a.mean_colour * result.gains[a.photo] - b.mean_colour * result.gains[b.photo];
        worst = std::max({worst, double(std::abs(d.x)), double(std::abs(d.y)), double(std::abs(d.z))});
    }
    EXPECT_LT(worst, 1.0 / 255.0);
    EXPECT_EQ(result.faces_used, 400u);
    EXPECT_EQ(result.pairs_used, scene.stats.size());
    EXPECT_GT(result.rms_before, 0.05);  // exposures 0.7..1.3 differ by ~0.17 in log
    EXPECT_LT(result.rms_after, 1e-4);
    // Same input, same output, bit for bit.
    const ExposureGains again = solveExposureGains(scene.stats, 6);
    for (size_t p = 0; p < 6; ++p) EXPECT_EQ(again.gains[p], result.gains[p]) << "photo " << p;
    EXPECT_EQ(again.rms_after, result.rms_after);
}

// The dense face-by-face fill and the sparse photo-by-photo one add the same
// terms in the same order: the same gains to the bit, on a scene with an
// outlier (so the IRLS rounds reweight) and photos of varying overlap.
TEST(ExposureGains, DenseAndSparseFillsGiveTheSameGains) {
    Scene scene = makeScene(9, 700, 21);
    scene.stats[5].mean_colour *= 1.6f;  // a foreign occluder in one view
    ExposureOptions dense, sparse;
    dense.dense_fill_max_photos = 9;
    sparse.dense_fill_max_photos = 8;
    const ExposureGains a = solveExposureGains(scene.stats, 9, dense);
    const ExposureGains b = solveExposureGains(scene.stats, 9, sparse);
    EXPECT_LT(gainError(a.gains, scene), 0.02);
    for (size_t p = 0; p < 9; ++p) EXPECT_EQ(a.gains[p], b.gains[p]) << "photo " << p;
    EXPECT_EQ(a.rms_after, b.rms_after);
    EXPECT_EQ(a.pairs_used, b.pairs_used);
}

TEST(ExposureGains, RobustToAnOccluder) {
    Scene scene = makeScene(6, 400, 11);
    // A foreign object in front of 10% of photo 2's faces: their colour is
    // the object's, not the face's.
    std::mt19937 rng(3);
    size_t corrupted = 0, seen = 0;
    for (FaceViewStats& s : scene.stats) {
        if (s.photo != 2) continue;
        if (seen++ % 10 != 0) continue;
        s.mean_colour = glm::vec3(float(uniform(rng, 0.6, 0.9)), float(uniform(rng, 0.5, 0.8)), 0.2f);
        ++corrupted;
    }
    ASSERT_GT(corrupted, 20u);
    const ExposureGains robust = solveExposureGains(scene.stats, 6);
    EXPECT_LT(gainError(robust.gains, scene), 0.02);
    // Plain least squares is pulled off by the occluder: the IRLS matters.
    ExposureOptions plain;
    plain.iterations = 0;
    const ExposureGains ls = solveExposureGains(scene.stats, 6, plain);
    EXPECT_GT(gainError(ls.gains, scene), 0.02);  // measured: 6.9% (robust: 0.65%)
    EXPECT_GT(robust.rms_after, 0.0);  // the occluded entries stay off
}

TEST(ExposureGains, PhotosWithoutEvidenceKeepGainOne) {
    const Scene scene = makeScene(4, 100, 5);
    // Photo 5 also sees faces 0-9, but with 15 pixels (below min_pixels);
    // photo 4 sees faces nobody else sees; photo 6 sees nothing.
    std::vector<FaceViewStats> stats;
    for (size_t i = 0; i < scene.stats.size(); ++i) {
        const FaceViewStats& s = scene.stats[i];
        stats.push_back(s);
        const bool last_of_face = i + 1 == scene.stats.size() || scene.stats[i + 1].face != s.face;
        if (s.face < 10 && last_of_face) stats.push_back(entry(s.face, 5, glm::vec3(0.9f), 15));
    }
    for (uint32_t f = 100; f < 105; ++f) stats.push_back(entry(f, 4, glm::vec3(0.5f)));
    const ExposureGains result = solveExposureGains(stats, 7);
    ASSERT_EQ(result.gains.size(), 7u);
    for (uint32_t p = 4; p < 7; ++p) EXPECT_EQ(result.gains[p], glm::vec3(1.0f)) << "photo " << p;
    EXPECT_LT(gainError({result.gains.begin(), result.gains.begin() + 4}, scene), 0.01);
    EXPECT_EQ(result.faces_used, 100u);
    EXPECT_EQ(result.pairs_used, scene.stats.size());
}

TEST(ExposureGains, DarkAndClippedChannelsAreSkipped) {
    // Two photos, exposure ratio 1.2 in green and blue. Red is too dark in
    // photo 1 on every face (below 8/255), or clipped: no red evidence.
    std::vector<FaceViewStats> stats;
    for (uint32_t f = 0; f < 20; ++f) {
        const float r = f % 2 ? 0.02f : 0.99f;
        stats.push_back(entry(f, 0, glm::vec3(0.5f, 0.4f, 0.3f)));
        stats.push_back(entry(f, 1, glm::vec3(r, 0.4f * 1.2f, 0.3f * 1.2f)));
    }
    const ExposureGains result = solveExposureGains(stats, 2);
    EXPECT_EQ(result.gains[0].x, 1.0f);
    EXPECT_EQ(result.gains[1].x, 1.0f);
    // Geometric mean 1: sqrt(1.2) and 1 / sqrt(1.2).
    for (int c = 1; c < 3; ++c) {
        EXPECT_NEAR(result.gains[0][c], std::sqrt(1.2), 1e-5) << "channel " << c;
        EXPECT_NEAR(result.gains[1][c], 1.0 / std::sqrt(1.2), 1e-5) << "channel " << c;
    }
    EXPECT_EQ(result.faces_used, 20u);
    EXPECT_EQ(result.pairs_used, 40u);
}

TEST(ExposureGains, SeparateGroupsAndClamp) {
    // Photos 0-1 share faces (ratio 6: beyond the clamp), photos 2-3 share
    // other faces (ratio 1.44): each group gets geometric mean 1 on its own.
    std::vector<FaceViewStats> stats;
    for (uint32_t f = 0; f < 10; ++f) {
        const glm::vec3 a(0.1f + 0.01f * float(f));
        stats.push_back(entry(f, 0, a * 6.0f));
        stats.push_back(entry(f, 1, a));
    }
    for (uint32_t f = 10; f < 20; ++f) {
        const glm::vec3 a(0.2f + 0.01f * float(f));
        stats.push_back(entry(f, 2, a));
        stats.push_back(entry(f, 3, a * 1.44f));
    }
    const ExposureGains result = solveExposureGains(stats, 4);
    EXPECT_EQ(result.gains[0], glm::vec3(0.5f));  // 1 / sqrt(6) = 0.41, clamped
    EXPECT_EQ(result.gains[1], glm::vec3(2.0f));  // sqrt(6) = 2.45, clamped
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(result.gains[2][c], 1.2, 1e-5);
        EXPECT_NEAR(result.gains[3][c], 1.0 / 1.2, 1e-5);
    }
    EXPECT_GT(result.rms_after, 0.0);  // the clamp leaves photos 0-1 apart
    EXPECT_LT(result.rms_after, result.rms_before);
}

TEST(ExposureGains, EmptyInput) {
    const ExposureGains none = solveExposureGains({}, 0);
    EXPECT_TRUE(none.gains.empty());
    const ExposureGains three = solveExposureGains({}, 3);
    ASSERT_EQ(three.gains.size(), 3u);
    for (const glm::vec3& g : three.gains) EXPECT_EQ(g, glm::vec3(1.0f));
    EXPECT_EQ(three.faces_used, 0u);
    EXPECT_EQ(three.pairs_used, 0u);
    EXPECT_EQ(three.rms_before, 0.0);
    EXPECT_EQ(three.rms_after, 0.0);
}

TEST(ExposureGains, BadInput) {
    const glm::vec3 grey(0.5f);
    EXPECT_EQ(errorOf({entry(0, 0, grey), entry(0, 6, grey)}, 6),
              "exposure gains: stats entry 1 (face 0, photo 6): photo index out of range; expected < 6 "
              "(the photo count)");
    EXPECT_EQ(errorOf({entry(0, 0, grey), entry(1, 2, grey), entry(1, 1, grey)}, 6),
              "exposure gains: stats entry 2 (face 1, photo 1) follows entry 1 (face 1, photo 2); expected entries "
              "sorted by (face, photo) without duplicates");
    EXPECT_NE(errorOf({entry(2, 0, grey), entry(1, 1, grey)}, 6).find("stats entry 1 (face 1, photo 1) follows"),
              std::string::npos);
    EXPECT_NE(errorOf({entry(1, 1, grey), entry(1, 1, grey)}, 6).find("stats entry 1 (face 1, photo 1) follows"),
              std::string::npos);

    ExposureOptions o;
    o.regularization = 0;
    EXPECT_NE(errorOf({}, 1, o).find("regularization is 0; expected a finite value > 0"), std::string::npos);
    o = {};
    o.robust_scale = std::nan("");
    EXPECT_NE(errorOf({}, 1, o).find("robust_scale is nan"), std::string::npos);
    o = {};
    o.iterations = -1;
    EXPECT_NE(errorOf({}, 1, o).find("iterations is -1"), std::string::npos);
    o = {};
    o.max_weight_pixels = 0;
    EXPECT_NE(errorOf({}, 1, o).find("max_weight_pixels is 0"), std::string::npos);
    o = {};
    o.min_gain = 1.5;
    EXPECT_NE(errorOf({}, 1, o).find("gain clamp is [1.5, 2]"), std::string::npos);
}
