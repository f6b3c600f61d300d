// The quality stages of the texturing job (issue 6) on scenes built by the
// test suite, checked against the analytic checker (tests/support/texel_check.h).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "pipeline/texture_job.h"
#include "scene/photo.h"
#include "scene/textured_model_read.h"
#include "support/cli_run.h"
#include "support/lamp_post_scene.h"
#include "support/synthetic_scene.h"
#include "support/texel_check.h"
#include "support/vk_test.h"

namespace vktex {
namespace {

namespace fs = std::filesystem;

// Per camera of wallWithColumnScene, per-channel gains in 0.7 .. 1.15 (no
// 8-bit clipping: the checker's brightest channel is 217/255, x 1.15 < 255)
// whose product is 1 per channel, so the compensated photos (whose log-gains
// average to zero) agree with the analytic colours themselves.
constexpr std::array<std::array<double, 3>, 5> kGains = {{{0.7, 1.15, 0.8},
                                                          {1.15, 0.75, 1.1},
                                                          {1.1, 1.1, 1.15},
                                                          {1.1, 1.05, 0.9},
                                                          {0.0, 0.0, 0.0}}};  // last: 1 / product of the others

void applyGains(const fs::path& dir, const test::SyntheticScene& scene) {
    for (size_t i = 0; i < scene.photo_names.size(); ++i) {
        std::array<double, 3> g = kGains[i];
        if (i + 1 == kGains.size())
            for (int c = 0; c < 3; ++c) g[c] = 1.0 / (kGains[0][c] * kGains[1][c] * kGains[2][c] * kGains[3][c]);
        const fs::path file = dir / "images" / scene.photo_names[i];
        const Photo photo = loadPhoto(file);
        std::vector<uint8_t> rgb(static_cast<size_t>(photo.width) * photo.height * 3);
        for (size_t p = 0; p < rgb.size() / 3; ++p)
            for (int c = 0; c < 3; ++c)
                rgb[3 * p + c] = static_cast<uint8_t>(
                    std::clamp(std::floor(photo.rgba8[4 * p + c] * g[c] + 0.5), 0.0, 255.0));
        writeImageFile(file, photo.width, photo.height, 3, 8, rgb.data());
    }
}

class QualityJob : public test::VulkanTest {
protected:
    struct Result {
        TextureJobReport report;
        test::TexelCheck check;
    };
    // Textures the scene written in `dir` with the default options, one
    // quality stage switched by `stage` (&TextureJobOptions::exposure, ...),
    // and checks the model against the analytic colours.
    Result texture(const fs::path& dir, bool TextureJobOptions::*stage, bool on) {
        TextureJobOptions o;
        o.scene.scene_dir = dir;
        o.mesh = dir / "mesh.ply";
        o.output = dir / (on ? "on.glb" : "off.glb");
        o.*stage = on;
        NoProgress quiet;
        Result r{runTextureJob(ctx(), o, quiet), {}};
        r.check = test::checkTexels(readTexturedModel(o.output));
        return r;
    }
};

// (b) Photos with per-channel gains of 0.7 .. 1.3 (here 0.7 .. 1.3 after the
// last camera's balancing gain). The wall is textured from the front camera
// and, where the column hides it there, from the others: a seam runs along
// both sides of the hidden strip. With the gains compensated, texels on both
// sides match the analytic colour within test::kTexelTolerance (12/255), so
// across the seam they differ by at most twice that; without, the strip and
// the rest disagree.
TEST_F(QualityJob, ExposureGainsMakeBothSidesOfASeamAgree) {
    test::TempDir tmp;
    const test::SyntheticScene scene = test::wallWithColumnScene();
    test::writeSceneDir(scene, tmp.path());
    applyGains(tmp.path(), scene);
    const auto [on_report, on] = texture(tmp.path(), &TextureJobOptions::exposure, true);
    const auto [off_report, off] = texture(tmp.path(), &TextureJobOptions::exposure, false);
    EXPECT_TRUE(on_report.quality.exposure_run);
    EXPECT_FALSE(off_report.quality.exposure_run);
    SCOPED_TRACE(cat("with gains: ", on.wrong, " of ", on.checked, " wrong (strip ", on.hidden_wrong, "/",
                     on.hidden_checked, "); without: ", off.wrong, " (strip ", off.hidden_wrong, ")"));
    for (size_t i = 0; i + 1 < kGains.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(on_report.quality.gains[i][c], 1.0 / kGains[i][c], 0.03) << i << c;
    EXPECT_LT(on_report.quality.exposure_rms_after, on_report.quality.exposure_rms_before / 4);
    EXPECT_GT(on.hidden_checked, 1000u);
    EXPECT_LE(on.wrong, on.checked / 200);
    EXPECT_LE(on.hidden_wrong, on.hidden_checked / 200);
    EXPECT_GT(off.wrong, off.checked / 2);  // the front camera's 0.7 red alone puts most texels off
}

// Seam levelling (opt-in) on the finely meshed wall of lampPostScene (no
// post), per-face selection (many charts, many seams), photos alternately
// darkened and brightened by 20% and no exposure stage: the levelled atlas
// agrees better across seams by the job's own measure, and is much nearer
// the analytic colours.
TEST_F(QualityJob, SeamLevellingWithoutExposureReducesTheSeamDifference) {
    test::TempDir tmp;
    test::SyntheticScene scene = test::lampPostScene();
    scene.occluders.clear();
    test::writeSceneDir(scene, tmp.path());
    for (size_t i = 0; i < scene.photo_names.size(); ++i) {
        const fs::path file = tmp.path() / "images" / scene.photo_names[i];
        const Photo photo = loadPhoto(file);
        const double gain = i % 2 ? 1.2 : 0.8;
        std::vector<uint8_t> rgb(static_cast<size_t>(photo.width) * photo.height * 3);
        for (size_t p = 0; p < rgb.size() / 3; ++p)
            for (int c = 0; c < 3; ++c)
                rgb[3 * p + c] = static_cast<uint8_t>(std::clamp(std::floor(photo.rgba8[4 * p + c] * gain + 0.5), 0.0, 255.0));
        writeImageFile(file, photo.width, photo.height, 3, 8, rgb.data());
    }
    TextureJobOptions o;
    o.scene.scene_dir = tmp.path();
    o.mesh = tmp.path() / "mesh.ply";
    o.exposure = false;
    o.mrf = false;
    NoProgress quiet;
    o.output = tmp.path() / "off.glb";
    runTextureJob(ctx(), o, quiet);
    const test::TexelCheck off = test::checkTexels(readTexturedModel(o.output));
    o.seam_levelling = true;
    o.output = tmp.path() / "on.glb";
    const TextureJobReport r = runTextureJob(ctx(), o, quiet);
    const test::TexelCheck on = test::checkTexels(readTexturedModel(o.output));
    const SeamLevellingReport& sl = r.quality.seam_levelling;
    SCOPED_TRACE(cat(sl.seam_edges, " seam edges; seam RMS ", sl.rms_before, " -> ", sl.rms_after_global, " -> ",
                     sl.rms_after_local, "; PSNR ", off.psnr(), " -> ", on.psnr()));
    EXPECT_TRUE(r.quality.seam_levelling_run);
    EXPECT_GT(sl.seam_edges, 10u);
    EXPECT_LT(sl.rms_after_local, sl.rms_before * 0.8);
    // Measured 19.6 -> 23.5 dB: the charts move towards each other's colour.
    EXPECT_GT(on.psnr(), off.psnr() + 2.0);
}

// (a) A dark lamp post stands in front of the wall in 2 of the 6 photos (the
// two closest, which view selection prefers) and is not in the mesh. Photo
// consistency drops those photos for the faces it covers, and the ring around
// them for the faces it only grazes: no texel of the post's colour is left on
// the wall. Without it, the post is painted on.
TEST_F(QualityJob, ALampPostInTwoPhotosIsNotPaintedOnTheWall) {
    test::TempDir tmp;
    test::writeSceneDir(test::lampPostScene(), tmp.path());
    const auto [on_report, on] = texture(tmp.path(), &TextureJobOptions::photo_consistency, true);
    const auto [off_report, off] = texture(tmp.path(), &TextureJobOptions::photo_consistency, false);
    SCOPED_TRACE(cat("post-coloured texels: ", on.dark, " with rejection (", on_report.quality.rejected_pairs,
                     " pairs), ", off.dark, " without; wrong ", on.wrong, " / ", off.wrong, " of ", on.checked));
    EXPECT_GT(off.dark, 1000u);
    EXPECT_EQ(on.dark, 0u);
    EXPECT_GT(on_report.quality.rejected_pairs, 0u);
    EXPECT_EQ(on_report.quality.rejected_per_photo[1] + on_report.quality.rejected_per_photo[2] +
                  on_report.quality.rejected_per_photo[3] + on_report.quality.rejected_per_photo[4],
              0u);  // only the two photos with the post lose faces
    // Texels the post's anti-aliased edge only tinted (not post-coloured, but
    // off the checker by more than the tolerance) remain, under 1.5%.
    EXPECT_LE(on.wrong, on.checked * 3 / 200);
    EXPECT_LT(on.wrong * 4, off.wrong);
}

// (c) The MRF view selection gives fewer charts than the per-face best photo
// at no worse quality: on the finely meshed wall (lampPostScene without its
// post) neighbouring faces have near-equal best views, the per-face argmax
// alternates between them, and the Potts term merges the speckles.
TEST_F(QualityJob, MrfSelectionGivesFewerChartsAtNoWorsePsnr) {
    test::TempDir tmp;
    test::SyntheticScene scene = test::lampPostScene();
    scene.occluders.clear();
    test::writeSceneDir(scene, tmp.path());
    const auto [on_report, on] = texture(tmp.path(), &TextureJobOptions::mrf, true);
    const auto [off_report, off] = texture(tmp.path(), &TextureJobOptions::mrf, false);
    SCOPED_TRACE(cat("charts ", on_report.charts, " with MRF, ", off_report.charts, " without; PSNR ", on.psnr(),
                     " / ", off.psnr(), " dB; energy ", on_report.quality.energy_before, " -> ",
                     on_report.quality.energy_after));
    EXPECT_TRUE(on_report.quality.mrf_run);
    EXPECT_LT(on_report.quality.energy_after, on_report.quality.energy_before);
    EXPECT_LT(on_report.charts, off_report.charts);
    EXPECT_GE(on.psnr(), off.psnr() - 0.1);
}

}  // namespace
}  // namespace vktex
