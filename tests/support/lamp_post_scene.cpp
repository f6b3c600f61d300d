// The lamp-post scene: a gridded wall, a post drawn into two photos only, and
// the ground truth of which wall pixels the post hides.
#include "support/lamp_post_scene.h"

#include <algorithm>
#include <iterator>

#include <glm/mat3x3.hpp>

#include "core/error.h"

namespace vktex::test {
namespace {

constexpr glm::dvec3 kPostLo{0.4, -0.6, 0.0}, kPostHi{0.6, -0.4, 2.4};
constexpr glm::dvec3 kFrontRightCentre{1.05, -4.4, 1.45};

}  // namespace

SyntheticScene lampPostScene() {
    SyntheticScene s = wallWithColumnScene(false);
    s.mesh = Mesh{};
    for (uint32_t r = 0; r <= kLampGridRows; ++r)
        for (uint32_t c = 0; c <= kLampGridColumns; ++c)
            s.mesh.positions.emplace_back(-kWallHalfWidth + kCheckerCell * c, 0.0, kCheckerCell * r);
    const auto vertex = [](uint32_t c, uint32_t r) { return r * (kLampGridColumns + 1) + c; };
    for (uint32_t r = 0; r < kLampGridRows; ++r)
        for (uint32_t c = 0; c < kLampGridColumns; ++c) {
            // Both counter-clockwise seen from -Y (normal -Y), as lampPostWallFace numbers them.
            s.mesh.faces.emplace_back(vertex(c, r), vertex(c + 1, r), vertex(c + 1, r + 1));
            s.mesh.faces.emplace_back(vertex(c, r), vertex(c + 1, r + 1), vertex(c, r + 1));
        }

    // Camera 5: camera 0's orientation (along +Y, no roll), moved closer and right.
    Camera camera = s.cameras[kWallFrontCamera];
    camera.id = static_cast<uint32_t>(s.cameras.size() + 1);
    Pose pose = s.poses[kWallFrontCamera];
    pose.translation = -(pose.rotationMatrix() * kFrontRightCentre);
    s.cameras.push_back(camera);
    s.poses.push_back(pose);
    s.photo_names.emplace_back("cam5_front_right.png");

    s.occluders.push_back(PhotoOccluder{boxMesh(kPostLo, kPostHi), kLampPostColour,
                                        std::vector<size_t>(std::begin(kLampPostPhotos), std::end(kLampPostPhotos))});
    return s;
}

std::vector<uint32_t> occludedPixelsPerFace(const SyntheticScene& scene, size_t photo) {
    if (photo >= scene.cameras.size() || photo >= scene.poses.size())
        throw Error(cat("occludedPixelsPerFace: photo ", photo, " out of range (", scene.cameras.size(), " cameras)"));
    std::vector<uint32_t> count(scene.mesh.faces.size(), 0);
    std::vector<const Mesh*> shown;
    for (const PhotoOccluder& o : scene.occluders)
        if (std::find(o.photos.begin(), o.photos.end(), photo) != o.photos.end()) shown.push_back(&o.mesh);
    if (shown.empty()) return count;

    const Camera& camera = scene.cameras[photo];
    const Pose& pose = scene.poses[photo];
    const glm::dmat3 r = pose.rotationMatrix();
    const glm::dvec3 origin = pose.centre();
    for (int y = 0; y < camera.height; ++y)
        for (int x = 0; x < camera.width; ++x) {
            glm::dvec2 n = camera.pixelToNormalized(glm::dvec2(x + 0.5, y + 0.5));
            if (camera.hasDistortion()) n = camera.undistort(n);
            const glm::dvec3 dir = glm::transpose(r) * glm::dvec3(n, 1.0);
            double nearest_occluder = -1.0;
            for (const Mesh* m : shown) {
                const auto hit = castRay(*m, origin, dir);
                if (hit && (nearest_occluder < 0 || hit->t < nearest_occluder)) nearest_occluder = hit->t;
            }
            if (nearest_occluder < 0) continue;
            if (const auto wall = castRay(scene.mesh, origin, dir); wall && wall->t > nearest_occluder)
                ++count[wall->face];
        }
    return count;
}

}  // namespace vktex::test
