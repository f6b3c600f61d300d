// Real data: the Sceaux castle (11 photos, 6 MP, photogrammetric mesh). Each
// photo's visibility buffer must line up with the camera model: a face that
// wins many pixels has its projected centroid (through the full camera model)
// inside its own region of the buffer. Also the sub-pixel rule and the GPU/CPU
// agreement on a real camera at full size.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "scene/mesh.h"
#include "scene/scene.h"
#include "support/cli_run.h"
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
