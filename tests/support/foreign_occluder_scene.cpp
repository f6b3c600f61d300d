// The foreign-occluder wall scenes (foreign_occluder_scene.h).
#include "support/foreign_occluder_scene.h"

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>

#include "image/image_file.h"

namespace vktex::test {
namespace {

SyntheticScene wallScene() {
    SyntheticScene s;
    s.mesh.positions = {{-kWallHalfWidth, 0.0, 0.0}, {kWallHalfWidth, 0.0, 0.0}, {kWallHalfWidth, 0.0, kWallHeight},
                        {-kWallHalfWidth, 0.0, kWallHeight}};
    s.mesh.faces = {{0, 1, 2}, {0, 2, 3}};
    const glm::dvec3 target(0.0, 0.0, 1.5);
    const glm::dvec3 centres[kForeignPhotoCount] = {{0.05, -4.8, 1.55}, {0.8, -5.0, 1.6},  {-0.8, -5.1, 1.4},
                                                    {-2.0, -5.6, 2.4},  {2.0, -5.6, 0.8},  {-1.6, -5.9, 0.6},
                                                    {1.6, -5.9, 2.5},   {0.0, -6.2, 2.9}};
    for (size_t i = 0; i < kForeignPhotoCount; ++i) {
        s.cameras.push_back(syntheticCamera(static_cast<uint32_t>(i + 1), false));
        s.poses.push_back(lookAtPose(centres[i], target));
        s.photo_names.push_back("wall" + std::to_string(i) + ".png");
    }
    return s;
}

// Where photo i's pixel (x, y) centre ray meets the wall plane y = 0 (nullopt: never).
std::optional<glm::dvec3> wallPoint(const SyntheticScene& s, size_t i, int x, int y) {
    const Camera& camera = s.cameras[i];
    const glm::dvec2 n = camera.pixelToNormalized(glm::dvec2(x + 0.5, y + 0.5));
    const glm::dvec3 dir = glm::transpose(s.poses[i].rotationMatrix()) * glm::dvec3(n, 1.0);
    const glm::dvec3 origin = s.poses[i].centre();
    if (!(dir.y > 0.0)) return std::nullopt;
    return origin + dir * (-origin.y / dir.y);
}

}  // namespace

SyntheticScene foreignOccluderWallScene() {
    SyntheticScene s = wallScene();
    s.occluders.push_back(PhotoOccluder{boxMesh({-0.9, -2.0, 0.9}, {0.1, -1.8, 1.7}), kForeignBoxColour, {0, 1}});
    s.occluders.push_back(
        PhotoOccluder{boxMesh({-0.966, -1.525, 0.0}, {-0.916, -1.475, 3.3}), kForeignPoleColour, {2}});
    return s;
}

SyntheticScene posterInEveryPhotoScene() {
    SyntheticScene s = wallScene();
    std::vector<size_t> all;
    for (size_t i = 0; i < kForeignPhotoCount; ++i) all.push_back(i);
    s.occluders.push_back(
        PhotoOccluder{boxMesh({kPosterX0, -0.02, kPosterZ0}, {kPosterX1, -0.01, kPosterZ1}), kForeignBoxColour, all});
    return s;
}

SyntheticScene stripScene() {
    SyntheticScene s = wallScene();
    s.occluders.push_back(
        PhotoOccluder{boxMesh({1.28, -0.6, 1.05}, {1.52, -0.5, 1.95}), kForeignPoleColour, {0}});
    return s;
}

void writeStripMasks(const SyntheticScene& scene, const std::filesystem::path& dir) {
    std::filesystem::create_directories(dir / "masks");
    constexpr double kMargin = 0.03;
    for (size_t i = 0; i < scene.cameras.size(); ++i) {
        const bool sees_pair = i == 0 || i == 1, sees_single = i == 3;
        const Camera& camera = scene.cameras[i];
        std::vector<uint8_t> mask(static_cast<size_t>(camera.width) * camera.height, 255);
        for (int y = 0; y < camera.height; ++y)
            for (int x = 0; x < camera.width; ++x) {
                const std::optional<glm::dvec3> p = wallPoint(scene, i, x, y);
                if (!p || p->z < kStripZ0 - kMargin || p->z > kStripZ1 + kMargin) continue;
                const bool in_pair = p->x > kPairX0 - kMargin && p->x < kPairX1 + kMargin;
                const bool in_single = p->x > kSingleX0 - kMargin && p->x < kSingleX1 + kMargin;
                if ((in_pair && !sees_pair) || (in_single && !sees_single))
                    mask[static_cast<size_t>(y) * camera.width + x] = 0;
            }
        writeImageFile(dir / "masks" / (scene.photo_names[i] + ".png"), camera.width, camera.height, 1, 8, mask.data());
    }
}

}  // namespace vktex::test
