// The per-texel consistency test (engine/texturing/texel_consistency.h) end
// to end, on the foreign-occluder wall scenes the tests render themselves
// (tests/support/foreign_occluder_scene.h): a wall of two big triangles, with
// objects in front of it that the mesh does not have, checked against the
// analytic checker (tests/support/texel_check.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/error.h"
#include "pipeline/texture_job.h"
#include "scene/textured_model_read.h"
#include "support/cli_run.h"
#include "support/error_text.h"
#include "support/foreign_occluder_scene.h"
#include "support/synthetic_scene.h"
#include "support/texel_check.h"
#include "support/vk_test.h"

namespace vktex {
namespace {

namespace fs = std::filesystem;

// A texel "has" a foreign colour when every channel is within this of it:
// the anti-aliased edge of an occluder mixes it with the wall and is not
// counted (that is the per-texel error bound's business). Both colours have a
// channel 33 levels beyond the checker's range: a wall texel, even a few
// percent off after exposure gains, is never this near.
constexpr int kForeignColourReach = 20;

bool near(const uint8_t* rgb, const glm::vec3& colour) {
    for (int c = 0; c < 3; ++c)
        if (std::abs(int(rgb[c]) - int(std::lround(colour[c] * 255.0f))) > kForeignColourReach) return false;
    return true;
}

struct WallTexels {
    test::TexelCheck check;
    size_t box = 0, pole = 0;  // texels of the box's / the pole's colour
};

class TexelConsistencyJob : public test::VulkanTest {
protected:
    TextureJobOptions optionsFor(const fs::path& dir, const char* output) const {
        TextureJobOptions o;
        o.scene.scene_dir = dir;
        o.mesh = dir / "mesh.ply";
        o.output = dir / output;
        // The consensus on the device (the default on a GPU; a CPU device
        // would run it on the host), checked against the CPU reference.
        o.texel_consistency_options.consensus = ConsensusPlace::Device;
        o.texel_consistency_options.cpu_check = true;
        return o;
    }
    TextureJobReport run(const TextureJobOptions& o, WallTexels& texels) {
        NoProgress quiet;
        TextureJobReport report = runTextureJob(ctx(), o, quiet);
        const TexturedModel model = readTexturedModel(o.output);
        texels.check = test::checkTexels(model);
        test::visitTexels(model, [&](const glm::dvec3&, double, const uint8_t* rgb) {
            texels.box += near(rgb, test::kForeignBoxColour);
            texels.pole += near(rgb, test::kForeignPoleColour);

        });
        return report;
    }
};

// The scene: a box covering ~19 % of the wall in the two best photos
// and a thin pole in the third. Without the per-texel test the box is painted
// onto the wall from the best photo (the per-face test sees two faces whose
// mean colours hardly move); with it, neither the box nor the pole appears
// anywhere on the wall, and the wall texels match the pattern.
TEST_F(TexelConsistencyJob, ABoxInTwoPhotosAndAPoleInAThirdAreNotPaintedOnTheWall) {
    test::TempDir tmp;
    test::writeSceneDir(test::foreignOccluderWallScene(), tmp.path());
    WallTexels on, off;
    const TextureJobReport on_report = run(optionsFor(tmp.path(), "on.glb"), on);
    // Without the test; and without exposure gains, which the box fools too
    // (its photos' face means are a fifth magenta), so the box shows in its
    // own colour.
    TextureJobOptions o = optionsFor(tmp.path(), "off.glb");
    o.texel_consistency = false;
    o.exposure = false;
    const TextureJobReport off_report = run(o, off);
    const TexelConsistencyReport& tc = on_report.quality.texel_consistency;
    SCOPED_TRACE(cat("box texels ", on.box, " with the test, ", off.box, " without; pole ", on.pole, " / ", off.pole,
                     "; wrong ", on.check.wrong, " / ", off.check.wrong, " of ", on.check.checked, "; PSNR ",
                     on.check.psnr(), " / ", off.check.psnr(), "; changed texels ", tc.changed_texels));
    EXPECT_GT(off.box, 2000u);  // the scene does show the failure
    EXPECT_EQ(on.box, 0u);
    EXPECT_EQ(on.pole, 0u);
    // Per-texel error bound: all but the occluders' anti-aliased fringes
    // (tinted, not of their colour) are within kTexelTolerance of the pattern.
    EXPECT_LE(on.check.wrong, on.check.checked / 100);
    EXPECT_LT(on.check.wrong * 4, off.check.wrong);
    EXPECT_GT(on.check.psnr(), off.check.psnr() + 3.0);
    // The report: photos 0 and 1 lost texels, photo 2 (the pole) too where
    // both show the box, the others none; the GPU evidence and consensus
    // were checked against the CPU's.
    ASSERT_TRUE(tc.run);
    EXPECT_FALSE(off_report.quality.texel_consistency.run);
    ASSERT_GE(tc.changed_per_photo.size(), 3u);
    EXPECT_GT(tc.changed_per_photo[0], 2000u);
    EXPECT_GT(tc.changed_per_photo[1], 0u);
    EXPECT_GT(tc.changed_per_photo[2], 0u);
    EXPECT_GT(tc.changed_texels, 2000u);
    EXPECT_GT(tc.disagreement_texels, 0u);
    EXPECT_EQ(tc.cpu_checked_blocks, tc.blocks);
    EXPECT_GT(tc.blocks_with_rejections, 0u);
    // The evidence pass against its CPU reference (texturing/evidence_cpu.h).
    SCOPED_TRACE(cat("evidence: ", tc.evidence_check.exact, " of ", tc.evidence_check.samples, " samples to the bit, ",
                     tc.evidence_check.presence_differs, " differ in presence"));
    EXPECT_GT(tc.evidence_check.samples, 20000u);
    EXPECT_EQ(tc.evidence_check.exact, tc.evidence_check.samples);  // on lavapipe, to the bit (35472 of 35472)
    for (size_t p = 3; p < tc.changed_per_photo.size(); ++p) EXPECT_EQ(tc.changed_per_photo[p], 0u) << "photo " << p;
}

// The evidence read from the photos at half size (the default for photos of
// 2 MP and more; forced here on 320 x 240 photos): the box is found all the
// same, and the texels still come from the photos at full size.
TEST_F(TexelConsistencyJob, HalfSizeEvidenceFindsTheBoxToo) {
    test::TempDir tmp;
    test::writeSceneDir(test::foreignOccluderWallScene(), tmp.path());
    TextureJobOptions o = optionsFor(tmp.path(), "half.glb");
    o.texel_consistency_options.evidence_reduce = 2;
    WallTexels half;
    const TextureJobReport report = run(o, half);
    SCOPED_TRACE(cat("box texels ", half.box, ", wrong ", half.check.wrong, " of ", half.check.checked));
    EXPECT_EQ(half.box, 0u);
    EXPECT_LE(half.check.wrong, half.check.checked / 50);
    EXPECT_GT(report.quality.texel_consistency.changed_texels, 2000u);
    o.texel_consistency_options.evidence_reduce = 3;
    EXPECT_NE(test::errorOf([&] { run(o, half); }).find("1/1 or 1/2 of the photo size"), std::string::npos);
}

// Where the consensus runs changes nothing: the device's shader and the
// host's reference give the same atlas, byte for byte.
TEST_F(TexelConsistencyJob, TheDeviceAndTheHostConsensusGiveTheSameModel) {
    test::TempDir tmp;
    test::writeSceneDir(test::foreignOccluderWallScene(), tmp.path());
    TextureJobOptions o = optionsFor(tmp.path(), "device.glb");
    o.texel_consistency_options.cpu_check = false;
    NoProgress quiet;
    runTextureJob(ctx(), o, quiet);
    o.output = tmp.path() / "host.glb";
    o.texel_consistency_options.consensus = ConsensusPlace::Host;
    runTextureJob(ctx(), o, quiet);
    const auto bytes = [](const fs::path& f) {
        std::ifstream in(f, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string device = bytes(tmp.path() / "device.glb"), host = bytes(tmp.path() / "host.glb");
    EXPECT_GT(device.size(), 10000u);
    EXPECT_TRUE(device == host);
}

// An object in every photo (a poster on the wall that the mesh does not
// model) is not foreign to anyone: all photos agree, nothing is rejected,
// and its colour is kept where it is.
TEST_F(TexelConsistencyJob, AnOccluderInEveryPhotoIsKept) {
    test::TempDir tmp;
    test::writeSceneDir(test::posterInEveryPhotoScene(), tmp.path());
    const TextureJobOptions o = optionsFor(tmp.path(), "poster.glb");
    NoProgress quiet;
    const TextureJobReport report = runTextureJob(ctx(), o, quiet);
    size_t inside = 0, poster = 0;
    constexpr double kMargin = 0.05;
    test::visitTexels(readTexturedModel(o.output), [&](const glm::dvec3& p, double, const uint8_t* rgb) {
        if (p.x < test::kPosterX0 + kMargin || p.x > test::kPosterX1 - kMargin || p.z < test::kPosterZ0 + kMargin ||
            p.z > test::kPosterZ1 - kMargin)
            return;
        ++inside;
        poster += near(rgb, test::kForeignBoxColour);
    });
    SCOPED_TRACE(cat(poster, " of ", inside, " texels inside the poster have its colour"));
    EXPECT_GT(inside, 1000u);
    EXPECT_EQ(poster, inside);
    EXPECT_EQ(report.quality.texel_consistency.changed_texels, 0u);
}

// The hard cases, made with masks: a strip only photos 0 and 1 see, photo 0
// (the better one) with a foreign tag in front of part of it: the pair
// disagrees there and the photo nearer the neighbouring blocks' consensus
// (photo 1) wins. A strip photo 3 alone sees: kept from it, reported as
// unverified.
TEST_F(TexelConsistencyJob, TwoPhotoAndOnePhotoTexelsBehaveAsDefined) {
    test::TempDir tmp;
    const test::SyntheticScene scene = test::stripScene();
    test::writeSceneDir(scene, tmp.path());
    test::writeStripMasks(scene, tmp.path());
    const TextureJobOptions on_options = optionsFor(tmp.path(), "on.glb");
    TextureJobOptions off_options = optionsFor(tmp.path(), "off.glb");
    off_options.texel_consistency = false;
    NoProgress quiet;
    const TextureJobReport report = runTextureJob(ctx(), on_options, quiet);
    runTextureJob(ctx(), off_options, quiet);
    struct Strips {
        size_t pair = 0, tag = 0, single = 0, single_right = 0;
    };
    const auto strips = [](const fs::path& file) {
        Strips s;
        test::visitTexels(readTexturedModel(file), [&](const glm::dvec3& p, double footprint, const uint8_t* rgb) {
            if (p.z < test::kStripZ0 + 0.02 || p.z > test::kStripZ1 - 0.02) return;
            if (p.x > test::kPairX0 + 0.02 && p.x < test::kPairX1 - 0.02 && p.z > 1.0 && p.z < 2.0) {
                ++s.pair;
                s.tag += near(rgb, test::kForeignPoleColour);
            }
            if (p.x > test::kSingleX0 + 0.02 && p.x < test::kSingleX1 - 0.02 &&
                test::checkerEdgeDistance(p) > 2.0 * footprint) {
                ++s.single;
                const glm::vec3 truth = test::checkerAlbedo(p);
                bool right = true;
                for (int c = 0; c < 3; ++c)
                    right = right && std::abs(int(rgb[c]) - int(std::lround(truth[c] * 255.0f))) <= test::kTexelTolerance;
                s.single_right += right;
            }
        });
        return s;
    };
    const Strips on = strips(on_options.output), off = strips(off_options.output);
    const TexelConsistencyReport& tc = report.quality.texel_consistency;
    SCOPED_TRACE(cat("tag texels in the pair strip ", on.tag, " of ", on.pair, " with the test, ", off.tag,
                     " without; single strip right ", on.single_right, " of ", on.single, "; unverified ",
                     tc.unverified_texels));
    EXPECT_GT(off.tag, on.pair / 2);  // photo 0 wins the strip without the test
    EXPECT_GT(on.pair, 200u);
    EXPECT_EQ(on.tag, 0u);
    EXPECT_GT(on.single, 200u);
    EXPECT_EQ(on.single_right, on.single);
    EXPECT_GE(tc.unverified_texels, on.single);
    EXPECT_GT(tc.changed_per_photo.at(0), 0u);
    EXPECT_EQ(tc.cpu_checked_blocks, tc.blocks);
}

}  // namespace
}  // namespace vktex
