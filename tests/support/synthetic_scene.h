// Synthetic texturing scenes whose true surface colour is known everywhere,
// "photographed" by a CPU ray caster, so end-to-end texturing tests can compare
// atlas texels with the analytic colour instead of with a stored reference.
//
// Conventions (the engine's, i.e. COLMAP's):
//  - World frame Z up, metres. Camera frame +X right, +Y down, looking along +Z;
//    X_cam = R X_world + t (scene/pose.h).
//  - Pixel coordinates have the top-left image CORNER at (0, 0) (scene/camera.h).
//  - The surface colour is checkerAlbedo(world point): it depends only on the
//    3D position, not on the face or the camera (a Lambertian, unlit world), so
//    a texel at world point P must have colour checkerAlbedo(P).
//  - Builders put every axis-aligned face on a multiple of kCheckerCell, where
//    the checker cuts cells through their middle (cell boundaries are at
//    (k + 1/2) * kCheckerCell), so no face lies on a colour boundary plane.
//  - All vertex coordinates are exactly representable in float, so the mesh
//    written as a float PLY reads back bit-identical.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/camera.h"
#include "scene/mesh.h"
#include "scene/photo.h"
#include "scene/pose.h"

namespace vktex::test {

// Edge length of one checker cell, world units (metres).
inline constexpr double kCheckerCell = 0.25;

// Geometry that some photos show but the mesh does not have (a passer-by, a
// lamp post in front of a facade): renderPhoto draws it, in one uniform colour,
// into the photos listed only; writeSceneDir never writes it into mesh.ply.
struct PhotoOccluder {
    Mesh mesh;                   // triangles, either winding
    glm::vec3 colour{0.0f};      // RGB 0..1, as stored in the photo (/ 255)
    std::vector<size_t> photos;  // indices of the photos it appears in
};

// A scene: the mesh and one camera + pose + photo file name per photo
// (cameras[i], poses[i] and photo_names[i] belong together). Camera ids are
// i + 1 (COLMAP ids are 1-based).
struct SyntheticScene {
    Mesh mesh;
    std::vector<Camera> cameras;
    std::vector<Pose> poses;               // world -> camera
    std::vector<std::string> photo_names;  // file names with extension, e.g. "cam0_front.png"
    std::vector<PhotoOccluder> occluders;  // none in the builders below
};

// The analytic albedo: a 3D checker of cubic cells of kCheckerCell, cell index
// round(world / kCheckerCell) per axis. Each cell's RGB comes from a hash of its
// index, every channel a multiple of 1/255 in [38/255, 217/255] (~0.15..0.85,
// far from clipping; exact in 8 bit). Red is in [140, 217]/255 for cells with
// an even index sum and [38, 115]/255 for odd ones, so face-adjacent cells
// always differ by at least 25/255 in red; green and blue are free.
// Deterministic on every platform.
glm::vec3 checkerAlbedo(const glm::dvec3& world);
// Distance from `world` to the nearest cell boundary plane (over all three
// axes), in [0, kCheckerCell / 2]. Tests skip points closer than their
// footprint to a boundary, where the colour is legitimately mixed.
double checkerEdgeDistance(const glm::dvec3& world);

// The builders' cameras: PINHOLE (or the OPENCV lens of wallWithColumnScene)
// 320 x 240, fx = fy = 360, principal point at the centre; and a pose at
// `centre` looking at `target`, image x horizontal (world Z up), rolled by
// roll_deg about the viewing direction.
Camera syntheticCamera(uint32_t id, bool opencv_distortion);
Pose lookAtPose(const glm::dvec3& centre, const glm::dvec3& target, double roll_deg = 0.0);
// The 12 triangles of the box [lo, hi] (for occluders: the renderer takes either winding).
Mesh boxMesh(const glm::dvec3& lo, const glm::dvec3& hi);

// --- wallWithColumnScene ----------------------------------------------------
// Faces 0, 1: the wall, x in [-2, 2], z in [0, 3], plane y = 0, facing -Y (the
//   cameras). Face 1 is wound the other way (inconsistent winding on purpose).
// Faces 2..13: the column, a closed box x in [-0.25, 0.25], y in [-1.25, -0.75]
//   (1 m in front of the wall, centre y = -1), z in [0, 3], two triangles per
//   side in the order -X, +X, -Y, +Y, -Z, +Z, wound outwards except face 6 (the
//   first triangle of the -Y side, which faces the cameras), which is flipped.
// Cameras, 320 x 240, fx = fy = 360, principal point (160, 120):
//   0 "front": at (0.05, -5, 1.55) looking along +Y, perpendicular to the
//     wall: the most frontal and closest camera (every other camera is
//     farther from the wall plane and from its centre). It sees the whole wall
//     inside its frame (wall pixels x in [12.4, 300.4], y in [15.6, 231.6]
//     without distortion), but the column hides the strip |x| < ~0.34 m of
//     the wall: the image centre (160, 120) sees the column's front face at
//     (0.05, -1.25, 1.55) instead of the wall at (0.05, 0, 1.55).
//   1 "left", 2 "right", 3 "high" (rolled by 8 degrees), 4 "low": oblique, 5.7
//     to 6 m from the wall centre. Together with camera 0 they see every point
//     of the wall unoccluded.
// With opencv_distortion the cameras are OPENCV with k1 = -0.08, k2 = 0.01,
// p1 = 0.001, p2 = -0.0005 (barrel; ~3-4 px at the wall corners of camera 0),
// otherwise PINHOLE; geometry and poses are identical either way.
inline constexpr size_t kWallFrontCamera = 0;
inline constexpr uint32_t kWallFaceCount = 2;     // faces [0, 2)
inline constexpr uint32_t kColumnFirstFace = 2;   // faces [2, 14)
inline constexpr uint32_t kColumnFlippedFace = 6;
inline constexpr double kWallHalfWidth = 2.0;     // x in [-2, 2]
inline constexpr double kWallHeight = 3.0;        // z in [0, 3]
inline constexpr double kColumnHalfSize = 0.25;   // x in [-0.25, 0.25]
inline constexpr double kColumnCentreY = -1.0;    // y in [-1.25, -0.75]
SyntheticScene wallWithColumnScene(bool opencv_distortion = false);

// --- panelOnFloorScene --------------------------------------------------------
// Faces 0, 1: a floor, x, y in [-3, 3], z = 0. Faces 2, 3: a panel standing on
// it, x in [-1, 1], y = 0, z in [0, kPanelHeight], facing -Y. Two PINHOLE
// 320 x 240 cameras (fx = fy = 360):
//   0 "low": at (0.05, -3.5, 0.75) looking along +Y at the panel, frontal
//     (its best view): the panel's top edge is seen against empty background;
//   1 "high": at (0.1, -2.5, 3.5) looking down at it: the floor lies behind
//     the top edge.
inline constexpr double kPanelHeight = 1.5;
SyntheticScene panelOnFloorScene();

// --- cubeScene ----------------------------------------------------------------
// Faces 0..11: the closed cube x, y in [-0.5, 0.5], z in [0, 1], two triangles
// per side in the order -X, +X, -Y, +Y, -Z, +Z, wound outwards except face 3
// (the second triangle of the +X side), which is flipped. Six PINHOLE 320 x 240
// cameras (fx = fy = 360), 4 m from the cube centre (0, 0, 0.5) and looking at
// it: four around it at azimuths 30 + 90 k degrees (from +X towards +Y) and
// elevation 20 degrees (each sees two sides and the top), one above (azimuth
// 10, elevation 65) and one below (azimuth 200, elevation -35, sees the bottom).
inline constexpr uint32_t kCubeFlippedFace = 3;
SyntheticScene cubeScene();

// --- ray casting ----------------------------------------------------------------
struct RayHit {
    double t = 0.0;    // ray parameter: point = origin + t * direction
    uint32_t face = 0;
    glm::dvec3 point{0.0};
};
// Nearest intersection with t > 0 of the ray with any face of the mesh (both
// windings; Moeller-Trumbore in double), nullopt if none. `direction` need not
// be unit length.
std::optional<RayHit> castRay(const Mesh& mesh, const glm::dvec3& origin, const glm::dvec3& direction);

// Photographs photo i: for each pixel, the mean of supersample x supersample
// sub-pixel samples at regular positions in the DISTORTED image, each a ray
// cast into the mesh and coloured by checkerAlbedo (black where nothing is
// hit; the occluder's colour where the nearest hit is an occluder of photo i),
// rounded to 8 bit. Returns an 8-bit RGBA photo (alpha 255) of the
// camera's size. Throws Error if i is out of range or supersample < 1.
// Two shortcuts keep it fast (all photos of a scene in about a second or less
// in a Debug build):
//  - The rays through the pixel CORNERS are undistorted exactly with
//    Camera::undistort; sample rays are bilinear between them. Exact for
//    PINHOLE; for the OPENCV lens here the error is below 2e-4 px.
//  - A pixel whose four corner rays hit the same face inside one checker cell,
//    and that no other face's projection can overlap, gets that cell's colour
//    directly: sample hits lie in the hull of the corner hits, so each sample
//    would have that colour.
Photo renderPhoto(const SyntheticScene& scene, size_t i, int supersample = 4);

// Writes a scene directory the engine and the CLI read (`vktex texture --scene
// DIR --mesh DIR/mesh.ply`):
//   DIR/images/<photo_names[i]>  renderPhoto(scene, i, supersample), 8-bit RGB PNG
//   DIR/sparse/cameras.txt, images.txt, points3D.txt  (writeColmapText; camera and
//                                image ids i + 1, image i uses camera i + 1)
//   DIR/mesh.ply                 binary little-endian PLY, float x y z, uchar/int faces
// DIR and its subfolders are created if missing; existing files are replaced.
// Throws Error naming the file on any write failure, and Error if poses or
// photo_names do not have one entry per camera.
void writeSceneDir(const SyntheticScene& scene, const std::filesystem::path& dir, int supersample = 4);

}  // namespace vktex::test
