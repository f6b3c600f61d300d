// The quality stages of the texturing job (issue 6) on scenes built by the
// test suite, checked against the analytic checker (tests/support/texel_check.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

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
        TextureJobOptions o = optionsFor(dir, on ? "on.glb" : "off.glb");
        o.*stage = on;
        return run(o);
    }
    // The default options for the scene in `dir`, writing dir / output.
    static TextureJobOptions optionsFor(const fs::path& dir, const char* output) {
        TextureJobOptions o;
        o.scene.scene_dir = dir;
        o.mesh = dir / "mesh.ply";
        o.output = dir / output;
        return o;
    }
    // Runs the job and checks the model against the analytic colours.
    Result run(const TextureJobOptions& o) {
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
    // Solved beside view selection and charts: its stage is listed in
    // pipeline order, after photo consistency, and marked as overlapping
    // (as is the adjacency, built beside the visibility pass, listed after it).
    std::vector<std::string> order;
    for (const StageTiming& st : on_report.stages) {
        order.push_back(st.name);
        EXPECT_EQ(st.overlapped, st.name == "exposure" || st.name == "adjacency") << st.name;
    }
    const auto at = [&](const char* name) { return std::find(order.begin(), order.end(), name) - order.begin(); };
    EXPECT_EQ(at("adjacency"), at("visibility") + 1);
    EXPECT_EQ(at("exposure"), at("photo consistency") + 1);
    EXPECT_EQ(at("view selection"), at("exposure") + 1);
    for (const StageTiming& st : off_report.stages) EXPECT_NE(st.name, "exposure");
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

// Lens blur: a 5 x 5 box filter over each photo of the scene in `dir`.
void blurPhotos(const fs::path& dir, const test::SyntheticScene& scene) {
    for (const std::string& name : scene.photo_names) {
        const fs::path file = dir / "images" / name;
        const Photo photo = loadPhoto(file);
        std::vector<uint8_t> rgb(static_cast<size_t>(photo.width) * photo.height * 3);
        for (int y = 0; y < photo.height; ++y)
            for (int x = 0; x < photo.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    int sum = 0, n = 0;
                    for (int dy = -2; dy <= 2; ++dy)
                        for (int dx = -2; dx <= 2; ++dx) {
                            const int sx = std::clamp(x + dx, 0, photo.width - 1), sy = std::clamp(y + dy, 0, photo.height - 1);
                            sum += photo.rgba8[4 * (static_cast<size_t>(sy) * photo.width + sx) + c];
                            ++n;
                        }
                    rgb[3 * (static_cast<size_t>(y) * photo.width + x) + c] = static_cast<uint8_t>((sum + n / 2) / n);
                }
        writeImageFile(file, photo.width, photo.height, 3, 8, rgb.data());
    }
}

// The silhouette guard: the low, frontal photo (the panel's best view) sees
// the panel's top edge against the black background, and its blurred pixels
// there mix black in; the high photo sees the same edge against the floor.
// With the guard the top strip comes from the high photo (the panel's faces
// keep it as a fallback although the low photo sees them whole: they touch
// the mesh's border); without it, it is darkened (every channel below 85 %
// of the analytic colour). Measured: 0 darkened texels with it, 270 of 632
// without. The guard is measured alone (the per-texel consistency test off);
// that test on its own also catches the bleed here: the two photos disagree
// on the strip and the one the neighbouring blocks agree with wins.
TEST_F(QualityJob, TheSilhouetteGuardKeepsBackgroundOffAnEdge) {
    test::TempDir tmp;
    const test::SyntheticScene scene = test::panelOnFloorScene();
    test::writeSceneDir(scene, tmp.path());
    blurPhotos(tmp.path(), scene);
    auto darkenedTopTexels = [&](int silhouette_px, size_t& strip, bool texel_consistency = false) {
        TextureJobOptions o = optionsFor(tmp.path(), silhouette_px >= 0 ? "guard.glb" : "no_guard.glb");
        o.silhouette_px = silhouette_px;
        o.texel_consistency = texel_consistency;
        NoProgress quiet;
        runTextureJob(ctx(), o, quiet);
        size_t dark = 0;
        strip = 0;
        test::visitTexels(readTexturedModel(o.output), [&](const glm::dvec3& w, double footprint, const uint8_t* rgb) {
            const bool top = std::abs(w.y) < 1e-4 && w.z > test::kPanelHeight - 4 * footprint;
            if (!top || test::checkerEdgeDistance(w) < 3 * footprint) return;
            ++strip;
            const glm::vec3 want = test::checkerAlbedo(w) * 255.0f;
            bool darker = true;
            for (int c = 0; c < 3; ++c) darker = darker && float(rgb[c]) < 0.85f * want[c];
            dark += darker;
        }, 0.0);
        return dark;
    };
    size_t strip_on = 0, strip_off = 0;
    const size_t on = darkenedTopTexels(2, strip_on), off = darkenedTopTexels(-1, strip_off);
    SCOPED_TRACE(cat("darkened top-strip texels: ", on, " of ", strip_on, " with the guard, ", off, " of ", strip_off,
                     " without"));
    EXPECT_GT(strip_on, 200u);
    EXPECT_GT(off, strip_off / 10);
    EXPECT_LE(on, off / 4);
    size_t strip_texel = 0;
    const size_t texel_only = darkenedTopTexels(-1, strip_texel, true);
    SCOPED_TRACE(cat("without the guard, with the per-texel test: ", texel_only, " of ", strip_texel));
    EXPECT_LE(texel_only, off / 4);
}

// lampPostScene without its post, photos alternately darkened and
// brightened by 20 % (so neighbouring charts disagree).
void writeAlternatingBrightnessWall(const fs::path& dir) {
    test::SyntheticScene scene = test::lampPostScene();
    scene.occluders.clear();
    test::writeSceneDir(scene, dir);
    for (size_t i = 0; i < scene.photo_names.size(); ++i) {
        const fs::path file = dir / "images" / scene.photo_names[i];
        const Photo photo = loadPhoto(file);
        const double gain = i % 2 ? 1.2 : 0.8;
        std::vector<uint8_t> rgb(static_cast<size_t>(photo.width) * photo.height * 3);
        for (size_t p = 0; p < rgb.size() / 3; ++p)
            for (int c = 0; c < 3; ++c)
                rgb[3 * p + c] =
                    static_cast<uint8_t>(std::clamp(std::floor(photo.rgba8[4 * p + c] * gain + 0.5), 0.0, 255.0));
        writeImageFile(file, photo.width, photo.height, 3, 8, rgb.data());
    }
}

// Blend mode on the same wall, no exposure stage: every texel mixes the
// photos that see it, so the dark and bright photos cancel and the atlas is
// nearer the analytic colours than the mosaic, whose charts each carry one
// photo's gain. On the ideal photos of wallWithColumnScene blending keeps
// the texels right, the strip the column hides in the front photo included.
TEST_F(QualityJob, BlendAveragesThePhotosThatSeeATexel) {
    test::TempDir tmp;
    writeAlternatingBrightnessWall(tmp.path());
    TextureJobOptions o = optionsFor(tmp.path(), "mosaic.glb");
    o.exposure = false;
    const test::TexelCheck mosaic = run(o).check;
    o.blend = true;
    o.output = tmp.path() / "blend.glb";
    const auto [report, blend] = run(o);
    EXPECT_TRUE(report.blend);
    SCOPED_TRACE(cat("PSNR mosaic ", mosaic.psnr(), ", blend ", blend.psnr()));
    // Measured 19.61 -> 20.25 dB: the weights favour the best one or two
    // photos of a texel, so the gains only partly cancel.
    EXPECT_GT(blend.psnr(), mosaic.psnr() + 0.3);

    test::TempDir ideal;
    test::writeSceneDir(test::wallWithColumnScene(), ideal.path());
    TextureJobOptions w = optionsFor(ideal.path(), "blend.glb");
    w.blend = true;
    const test::TexelCheck check = run(w).check;
    SCOPED_TRACE(cat("ideal photos: ", check.wrong, " of ", check.checked, " wrong, strip ", check.hidden_wrong, "/",
                     check.hidden_checked));
    EXPECT_LE(check.wrong, check.checked / 200);
    EXPECT_GT(check.hidden_checked, 1000u);
    EXPECT_LE(check.hidden_wrong, check.hidden_checked / 200);
    // Blend needs the rectified transfer.
    w.affine_transfer = true;
    EXPECT_THROW(run(w), Error);
}

// Seam levelling (opt-in) on the finely meshed wall of lampPostScene (no
// post), per-face selection (many charts, many seams), photos alternately
// darkened and brightened by 20% and no exposure stage: the levelled atlas
// agrees better across seams by the job's own measure, and is much nearer
// the analytic colours.
TEST_F(QualityJob, SeamLevellingWithoutExposureReducesTheSeamDifference) {
    test::TempDir tmp;
    writeAlternatingBrightnessWall(tmp.path());
    TextureJobOptions o = optionsFor(tmp.path(), "off.glb");
    o.exposure = false;
    o.mrf = false;
    const test::TexelCheck off = run(o).check;
    o.seam_levelling = true;
    o.output = tmp.path() / "on.glb";
    const auto [r, on] = run(o);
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
