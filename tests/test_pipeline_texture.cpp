// The whole texturing job on synthetic scenes whose true colours are known
// (tests/support/synthetic_scene.h): every atlas texel is checked against the
// analytic colour of its 3D point, read back from the written model.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "core/error.h"
#include "pipeline/texture_job.h"
#include "scene/mesh.h"
#include "scene/textured_model_read.h"
#include "selection/view_selection.h"
#include "support/cli_run.h"
#include "support/synthetic_scene.h"
#include "support/texel_check.h"
#include "support/vk_test.h"

namespace vktex {
namespace {

namespace fs = std::filesystem;

class TextureJob : public test::VulkanTest {
protected:
    TextureJobOptions optionsFor(const fs::path& dir, const fs::path& out) {
        TextureJobOptions o;
        o.scene.scene_dir = dir;
        o.mesh = dir / "mesh.ply";
        o.output = out;
        return o;
    }
    // Textures the test cube twice, with the default options and with `change`
    // applied, and checks the two GLB files are the same bytes; returns the
    // default run's report.
    TextureJobReport expectSameBytesAsDefault(const std::function<void(TextureJobOptions&)>& change) {
        test::TempDir tmp;
        test::writeSceneDir(test::cubeScene(), tmp.path());
        NoProgress quiet;
        TextureJobOptions a = optionsFor(tmp.path(), tmp.path() / "a.glb");
        TextureJobOptions b = optionsFor(tmp.path(), tmp.path() / "b.glb");
        change(b);
        const TextureJobReport report = runTextureJob(ctx(), a, quiet);
        runTextureJob(ctx(), b, quiet);
        auto bytes = [](const fs::path& p) {
            std::ifstream in(p, std::ios::binary);
            return std::vector<char>(std::istreambuf_iterator<char>(in), {});
        };
        const std::vector<char> first = bytes(a.output);
        EXPECT_GT(first.size(), 1000u);
        EXPECT_EQ(first, bytes(b.output));
        return report;
    }
};

// `term`: the view selection's data term (GMI makes the statistics gather the
// gradient integral; the default, area, leaves it out).
void expectAnalyticTexels(vk::Context& ctx, bool distorted, DataTerm term = DataTerm::Area) {
    test::TempDir tmp;
    test::writeSceneDir(test::wallWithColumnScene(distorted), tmp.path());
    TextureJobOptions o;
    o.scene.scene_dir = tmp.path();
    o.mesh = tmp.path() / "mesh.ply";
    o.output = tmp.path() / "out.glb";
    o.data_term = term;
    NoProgress quiet;
    const TextureJobReport report = runTextureJob(ctx, o, quiet);
    EXPECT_EQ(report.faces, 14u);
    // The column's bottom (on the ground line) and its back (facing the wall)
    // are seen by no photo: 2 sides x 2 triangles.
    EXPECT_EQ(report.faces_untextured, 4u);
    EXPECT_EQ(report.faces_textured + report.faces_partial + report.faces_untextured, report.faces);

    const TexturedModel model = readTexturedModel(o.output);
    const test::TexelCheck check = test::checkTexels(model);
    SCOPED_TRACE(cat("checked ", check.checked, ", wrong ", check.wrong, ", worst ", check.worst));
    EXPECT_GT(check.checked, 20000u);
    EXPECT_LE(check.wrong, check.checked / 200);  // 99.5 % within tolerance
    // The wall behind the column in the front camera (its best view) is
    // textured from the others, not left empty nor painted with the column.
    EXPECT_GT(check.hidden_checked, 1000u);
    EXPECT_LE(check.hidden_wrong, check.hidden_checked / 200);
}

TEST_F(TextureJob, AtlasTexelsMatchTheAnalyticColours) { expectAnalyticTexels(ctx(), false); }

TEST_F(TextureJob, AtlasTexelsMatchTheAnalyticColoursThroughOpenCvDistortion) { expectAnalyticTexels(ctx(), true); }

TEST_F(TextureJob, AtlasTexelsMatchTheAnalyticColoursWithTheGmiDataTerm) {
    expectAnalyticTexels(ctx(), true, DataTerm::Gmi);
}

// The photo sampling filter (measured: edge RMS 18.7 bilinear, 16.8
// bicubic; texels off inside cells 120 / 96 of 44949). Bicubic keeps every texel away from checker
// edges right (flat cells come out exact under either filter) and is closer
// to the analytic colours at the edges, where bilinear resampling of the
// photo blurs the step once more before the model is ever rendered.
TEST_F(TextureJob, BicubicSamplingIsSharperAtEdgesAndExactInside) {
    test::TempDir tmp;
    test::writeSceneDir(test::wallWithColumnScene(), tmp.path());
    NoProgress quiet;
    auto edgeError = [&](bool bicubic, test::TexelCheck& check) {
        TextureJobOptions o = optionsFor(tmp.path(), tmp.path() / (bicubic ? "bicubic.glb" : "bilinear.glb"));
        o.bicubic = bicubic;
        runTextureJob(ctx(), o, quiet);
        const TexturedModel model = readTexturedModel(o.output);
        check = test::checkTexels(model);
        double sum = 0;
        size_t n = 0;
        test::visitTexels(model, [&](const glm::dvec3& w, double footprint, const uint8_t* rgb) {
            if (test::checkerEdgeDistance(w) >= 1.5 * footprint) return;
            const glm::vec3 want = test::checkerAlbedo(w) * 255.0f;
            for (int c = 0; c < 3; ++c) sum += std::pow(double(rgb[c]) - double(want[c]), 2.0);
            ++n;
        });
        return std::sqrt(sum / (3.0 * double(std::max<size_t>(n, 1))));
    };
    test::TexelCheck bilinear, bicubic;
    const double bilinear_rms = edgeError(false, bilinear), bicubic_rms = edgeError(true, bicubic);
    SCOPED_TRACE(cat("RMS next to checker edges: bilinear ", bilinear_rms, ", bicubic ", bicubic_rms,
                     "; wrong inside cells ", bilinear.wrong, " / ", bicubic.wrong, " of ", bicubic.checked));
    EXPECT_LT(bicubic_rms, bilinear_rms * 0.95);
    EXPECT_LE(bicubic.wrong, bicubic.checked / 200);
    EXPECT_GE(bicubic.psnr(), bilinear.psnr() - 0.1);
}

TEST_F(TextureJob, SameInputGivesTheSameBytesWithOrWithoutPhotoPrefetch) {
    expectSameBytesAsDefault([](TextureJobOptions& o) { o.prefetch_photos = false; });
}

TEST_F(TextureJob, TexelWorkListsOfAnySizeGiveTheSameAtlas) {
    // Many compact + sample rounds per photo.
    const TextureJobReport report =
        expectSameBytesAsDefault([](TextureJobOptions& o) { o.texel_work_chunk_tiles = 3; });
    EXPECT_EQ(report.faces_untextured, 0u);
}

TEST_F(TextureJob, ObjOutputLoadsBackWithEveryFace) {
    test::TempDir tmp;
    test::writeSceneDir(test::cubeScene(), tmp.path());
    NoProgress quiet;
    const TextureJobReport report = runTextureJob(ctx(), optionsFor(tmp.path(), tmp.path() / "cube.obj"), quiet);
    EXPECT_EQ(report.faces_untextured, 0u);
    const Mesh back = loadMesh(tmp.path() / "cube.obj");
    EXPECT_EQ(back.faces.size(), 12u);
    EXPECT_TRUE(fs::exists(tmp.path() / "cube.mtl"));
    EXPECT_TRUE(fs::exists(tmp.path() / "cube_page0.png"));
}

TEST_F(TextureJob, AFailedWriteLeavesNoFileBehind) {
    test::TempDir tmp;
    test::writeSceneDir(test::cubeScene(), tmp.path() / "scene");
    // The output name is taken by a folder: the final rename must fail, and
    // the temporary file must be gone afterwards.
    const fs::path out = tmp.path() / "out" / "model.glb";
    fs::create_directories(out);
    NoProgress quiet;
    std::string error;
    try {
        runTextureJob(ctx(), optionsFor(tmp.path() / "scene", out), quiet);
    } catch (const Error& e) {
        error = e.what();
    }
    EXPECT_NE(error.find("model.glb"), std::string::npos) << error;
    size_t entries = 0;
    for (const auto& entry : fs::directory_iterator(tmp.path() / "out")) {
        ++entries;
        EXPECT_EQ(entry.path().filename(), "model.glb");
    }
    EXPECT_EQ(entries, 1u);
    EXPECT_TRUE(fs::is_directory(out));
}

TEST_F(TextureJob, RejectsBadOptionsNamingThem) {
    test::TempDir tmp;
    NoProgress quiet;
    auto errorOf = [&](TextureJobOptions o) {
        try {
            runTextureJob(ctx(), o, quiet);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    TextureJobOptions o = optionsFor(tmp.path(), tmp.path() / "x.glb");
    o.max_atlas = 10;
    EXPECT_NE(errorOf(o).find("--max-atlas expects a page side of 64 .. 65536 texels, got 10"), std::string::npos);
    o = optionsFor(tmp.path(), tmp.path() / "x.glb");
    o.texel_scale = 0;
    EXPECT_NE(errorOf(o).find("--texel-scale expects a value in (0, 16], got 0"), std::string::npos);
    o = optionsFor(tmp.path(), tmp.path() / "x.png");
    EXPECT_NE(errorOf(o).find("expected a .glb or .obj file name"), std::string::npos);
    o = optionsFor(tmp.path(), tmp.path() / "missing" / "x.glb");
    EXPECT_NE(errorOf(o).find("does not exist"), std::string::npos);
}

}  // namespace
}  // namespace vktex
