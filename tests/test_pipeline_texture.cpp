// The whole texturing job on synthetic scenes whose true colours are known
// (tests/support/synthetic_scene.h): every atlas texel is checked against the
// analytic colour of its 3D point, read back from the written model.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "pipeline/texture_job.h"
#include "scene/mesh.h"
#include "scene/textured_model_read.h"
#include "support/cli_run.h"
#include "support/synthetic_scene.h"
#include "support/vk_test.h"

namespace vktex {
namespace {

namespace fs = std::filesystem;

struct TexelCheck {
    size_t checked = 0, wrong = 0;
    size_t hidden_checked = 0, hidden_wrong = 0;  // wall texels the column hides from the front camera
    int worst = 0;
};

// Every texel whose centre lies well inside a model triangle (barycentrics >=
// kInside) and whose 3D point is farther than two texel footprints from a
// checker edge must have the checker's colour within kTolerance (8-bit).
constexpr double kInside = 0.02;
constexpr int kTolerance = 12;

TexelCheck checkTexels(const TexturedModel& model) {
    TexelCheck out;
    for (const TexturedModel::Primitive& prim : model.primitives) {
        const RgbImage& page = model.pages[prim.page];
        for (size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
            glm::dvec2 uv[3];
            glm::dvec3 p[3];
            for (int c = 0; c < 3; ++c) {
                const uint32_t v = prim.indices[t + c];
                uv[c] = glm::dvec2(model.uvs[v]) * glm::dvec2(page.width, page.height);
                p[c] = model.origin + glm::dvec3(model.positions[v]);
            }
            const glm::dvec2 e1 = uv[1] - uv[0], e2 = uv[2] - uv[0];
            const double det = e1.x * e2.y - e1.y * e2.x;
            if (std::abs(det) < 4.0) continue;  // flat-colour faces (no photo sees them) and slivers
            const double world_area = 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
            const double footprint = std::sqrt(world_area / (0.5 * std::abs(det)));  // world size of a texel
            const int x0 = std::max(0, static_cast<int>(std::floor(std::min({uv[0].x, uv[1].x, uv[2].x}))));
            const int x1 = std::min(page.width - 1, static_cast<int>(std::ceil(std::max({uv[0].x, uv[1].x, uv[2].x}))));
            const int y0 = std::max(0, static_cast<int>(std::floor(std::min({uv[0].y, uv[1].y, uv[2].y}))));
            const int y1 = std::min(page.height - 1, static_cast<int>(std::ceil(std::max({uv[0].y, uv[1].y, uv[2].y}))));
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    const glm::dvec2 d = glm::dvec2(x + 0.5, y + 0.5) - uv[0];
                    const double b1 = (d.x * e2.y - d.y * e2.x) / det;
                    const double b2 = (e1.x * d.y - e1.y * d.x) / det;
                    const double b0 = 1 - b1 - b2;
                    if (b0 < kInside || b1 < kInside || b2 < kInside) continue;
                    const glm::dvec3 world = b0 * p[0] + b1 * p[1] + b2 * p[2];
                    if (test::checkerEdgeDistance(world) < 2 * footprint) continue;
                    const glm::vec3 want = test::checkerAlbedo(world) * 255.0f;
                    const uint8_t* got = page.rgb.data() + 3 * (static_cast<size_t>(y) * page.width + x);
                    int err = 0;
                    for (int c = 0; c < 3; ++c)
                        err = std::max(err, static_cast<int>(std::abs(static_cast<float>(got[c]) - want[c]) + 0.5f));
                    const bool wall = std::abs(world.y) < 1e-4;
                    const bool hidden = wall && std::abs(world.x) < 0.2 && world.z > 0.2 && world.z < 2.8;
                    ++out.checked;
                    out.hidden_checked += hidden;
                    if (err > kTolerance) {
                        ++out.wrong;
                        out.hidden_wrong += hidden;
                    }
                    out.worst = std::max(out.worst, err);
                }
        }
    }
    return out;
}

class TextureJob : public test::VulkanTest {
protected:
    TextureJobOptions optionsFor(const fs::path& dir, const fs::path& out) {
        TextureJobOptions o;
        o.scene.scene_dir = dir;
        o.mesh = dir / "mesh.ply";
        o.output = out;
        return o;
    }
};

void expectAnalyticTexels(vk::Context& ctx, bool distorted) {
    test::TempDir tmp;
    test::writeSceneDir(test::wallWithColumnScene(distorted), tmp.path());
    TextureJobOptions o;
    o.scene.scene_dir = tmp.path();
    o.mesh = tmp.path() / "mesh.ply";
    o.output = tmp.path() / "out.glb";
    NoProgress quiet;
    const TextureJobReport report = runTextureJob(ctx, o, quiet);
    EXPECT_EQ(report.faces, 14u);
    // The column's bottom (on the ground line) and its back (facing the wall)
    // are seen by no photo: 2 sides x 2 triangles.
    EXPECT_EQ(report.faces_untextured, 4u);
    EXPECT_EQ(report.faces_textured + report.faces_partial + report.faces_untextured, report.faces);

    const TexturedModel model = readTexturedModel(o.output);
    const TexelCheck check = checkTexels(model);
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

TEST_F(TextureJob, SameInputGivesTheSameBytesWithOrWithoutPhotoPrefetch) {
    test::TempDir tmp;
    test::writeSceneDir(test::cubeScene(), tmp.path());
    NoProgress quiet;
    TextureJobOptions a = optionsFor(tmp.path(), tmp.path() / "a.glb");
    TextureJobOptions b = optionsFor(tmp.path(), tmp.path() / "b.glb");
    b.prefetch_photos = false;
    runTextureJob(ctx(), a, quiet);
    runTextureJob(ctx(), b, quiet);
    auto bytes = [](const fs::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::vector<char>(std::istreambuf_iterator<char>(in), {});
    };
    const std::vector<char> first = bytes(a.output);
    EXPECT_GT(first.size(), 1000u);
    EXPECT_EQ(first, bytes(b.output));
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
