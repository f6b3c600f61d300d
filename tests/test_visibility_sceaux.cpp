// Real data: the Sceaux castle (11 photos, 6 MP, photogrammetric mesh). Each
// photo's visibility buffer must line up with the camera model: a face that
// wins many pixels has its projected centroid (through the full camera model)
// inside its own region of the buffer. Also the GPU pass against the CPU
// backend photo by photo, on the embedded half-size sample (always present).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "scene/mesh.h"
#include "scene/scene.h"
#include "support/cli_run.h"
#include "support/stats_compare.h"
#include "support/vk_test.h"
#include "visibility/visibility_pass.h"

namespace fs = std::filesystem;

class SceauxVisibility : public vktex::test::VulkanTest {};

TEST_F(SceauxVisibility, CentroidsOfWellSeenFacesLandOnThemselves) {
    const fs::path scene_dir = vktex::test::sharedScene("sceaux");
    if (scene_dir.empty()) GTEST_SKIP() << "../shared/scenes/sceaux not present";
    const vktex::Mesh mesh = vktex::loadMesh(scene_dir / "scene_mesh.ply");
    const vktex::Scene scene = vktex::loadScene({scene_dir, std::nullopt, std::nullopt});
    vktex::VisibilityOptions options;
    options.keep_buffers = true;
    vktex::NoProgress quiet;
    size_t photos = 0;
    vktex::computeVisibility(&ctx(), mesh, scene, options, quiet, [&](const vktex::PhotoVisibility& v) {
        ++photos;
        const vktex::ColmapImage& image = scene.model.images[scene.photos[v.photo].image_index];
        const vktex::Camera& camera = scene.model.cameraOf(image);
        // The 50 faces with the most visible pixels, each fully visible.
        std::vector<vktex::FaceViewStats> best;
        for (const auto& s : v.stats)
            if (s.visible_fraction > 0.98f && s.visible_pixels >= 200) best.push_back(s);
        std::sort(best.begin(), best.end(),
                  [](const auto& a, const auto& b) { return a.visible_pixels > b.visible_pixels; });
        best.resize(std::min<size_t>(best.size(), 50));
        ASSERT_GE(best.size(), 20u) << image.name << ": too few well-seen faces";
        size_t hits = 0;
        for (const auto& s : best) {
            const glm::uvec3 f = mesh.faces[s.face];
            const glm::dvec3 c = (mesh.positions[f.x] + mesh.positions[f.y] + mesh.positions[f.z]) / 3.0;
            const auto pixel = camera.project(image.pose.toCamera(c));
            ASSERT_TRUE(pixel.has_value());
            // PINHOLE: the ideal frame is the photo, so photo pixel = buffer pixel.
            const int x = static_cast<int>(pixel->x), y = static_cast<int>(pixel->y);
            ASSERT_TRUE(x >= 0 && y >= 0 && x < v.buffer.width && y < v.buffer.height);
            if (v.buffer.face(x, y) == s.face) ++hits;
        }
        EXPECT_EQ(hits, best.size()) << image.name << ": projected centroids must land on their own face";
    });
    EXPECT_EQ(photos, 11u);
}

// The GPU pass compacts photo n's statistics on a worker while it rasterizes
// photo n + 1 (two sum buffers in turn). Against the CPU backend on the
// embedded half-size sample (real photos, 14.7k faces): every photo arrives in
// order with its own statistics, and the merged table is the same.
TEST_F(SceauxVisibility, GpuPassHandsOnEachPhotosOwnStatisticsInOrder) {
    const fs::path sample = fs::path(VKTEX_TEST_DATA_DIR) / "sceaux_small";
    const vktex::Mesh mesh = vktex::loadMesh(sample / "scene_mesh.ply");
    const vktex::Scene scene = vktex::loadScene({sample, std::nullopt, std::nullopt});
    struct Seen {
        size_t photo;
        std::vector<vktex::FaceViewStats> stats;
    };
    auto run = [&](vktex::VisibilityBackend backend, std::vector<Seen>& seen) {
        vktex::VisibilityOptions options;
        options.backend = backend;
        options.photos = {"00002.jpg", "00005.jpg", "00007.jpg", "00009.jpg"};
        vktex::NoProgress quiet;
        return vktex::computeVisibility(&ctx(), mesh, scene, options, quiet, [&](const vktex::PhotoVisibility& v) {
            seen.push_back({v.photo, v.stats});
        });
    };
    std::vector<Seen> gpu_seen, cpu_seen;
    const vktex::VisibilityRun gpu = run(vktex::VisibilityBackend::Gpu, gpu_seen);
    const vktex::VisibilityRun cpu = run(vktex::VisibilityBackend::Cpu, cpu_seen);
    ASSERT_EQ(gpu_seen.size(), 4u);
    ASSERT_EQ(cpu_seen.size(), 4u);
    for (size_t n = 0; n < gpu_seen.size(); ++n) {
        EXPECT_EQ(gpu_seen[n].photo, cpu_seen[n].photo);
        ASSERT_FALSE(gpu_seen[n].stats.empty());
        // Each photo's own: the photo index in its entries is its own.
        for (const vktex::FaceViewStats& s : gpu_seen[n].stats) ASSERT_EQ(s.photo, gpu_seen[n].photo);
        vktex::test::expectSameStats(gpu_seen[n].stats, cpu_seen[n].stats, "per photo");
    }
    vktex::test::expectSameStats(gpu.stats, cpu.stats, "merged");
}
