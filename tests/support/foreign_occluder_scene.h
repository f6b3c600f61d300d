// Foreign occluders on a large wall, for the per-texel consistency test
// (engine/texturing/texel_consistency.h): one wall quad of two triangles
// photographed by eight cameras, with objects that are not in the mesh drawn
// into some photos only. Conventions as in synthetic_scene.h (world Z up,
// checkerAlbedo on the wall).
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

#include <glm/vec3.hpp>

#include "support/synthetic_scene.h"

namespace vktex::test {

// Mesh: the wall x in [-2, 2], z in [0, 3], plane y = 0, facing -Y, two
// triangles (kWallFaceCount), no column. Cameras (320 x 240, fx = fy = 360,
// looking at the wall centre (0, 0, 1.5), all eight see the whole wall):
//   0 "front" at (0.05, -4.8, 1.55): the closest and most frontal, the
//     chart photo of both faces; 1 at (0.8, -5, 1.6) and 2 at (-0.8, -5.1,
//     1.4): the next ranks; 3..7 farther (5.6 to 6.2 m) and oblique.
// The occluders (foreignOccluderWallScene):
//   - a box x in [-0.9, 0.1], y in [-2, -1.8], z in [0.9, 1.7] (2 m in front
//     of the wall), kForeignBoxColour, in photos 0 and 1: it hides about 19 %
//     of the wall from each (a region around (-0.7, 1.1) from photo 0, around
//     (-1.2, 1.1) from photo 1; the two overlap over x ~ -1.55 .. -0.35);
//   - a thin pole, 5 cm square, x in [-0.966, -0.916], y in [-1.525, -1.475],
//     z in [0, 3.3], kForeignPoleColour, in photo 2 only: seen from photo 2
//     it covers the wall strip around x = -1.0, across the overlap above, so
//     where photos 0 and 1 both show the box, the next photo shows the pole.
// Both colours have a channel outside the checker's range [38, 217]: no wall
// texel can have them.
inline constexpr size_t kForeignPhotoCount = 8;
inline const glm::vec3 kForeignBoxColour{250.0f / 255.0f, 20.0f / 255.0f, 240.0f / 255.0f};
inline const glm::vec3 kForeignPoleColour{20.0f / 255.0f, 250.0f / 255.0f, 20.0f / 255.0f};
SyntheticScene foreignOccluderWallScene();

// The same wall and cameras with a poster the mesh does not have: a 1 cm
// thick board x in [0.5, 1.3], y in [-0.02, -0.01], z in [1.8, 2.5],
// kForeignBoxColour, in every photo: all photos agree on its colour.
inline constexpr double kPosterX0 = 0.5, kPosterX1 = 1.3, kPosterZ0 = 1.8, kPosterZ1 = 2.5;
SyntheticScene posterInEveryPhotoScene();

// The same wall and cameras, no box or pole, for the hard cases by masks
// (writeStripMasks): a strip only photos 0 and 1 see, photo 0 with a foreign
// tag (kForeignPoleColour) in front of part of it, and a strip photo 3 alone sees.
//   pair strip:   x in [kPairX0, kPairX1], z in [0.3, 2.7]; the tag (a box
//                 x in [1.28, 1.52], y in [-0.6, -0.5], z in [1.05, 1.95],
//                 in photo 0 only) covers its z in [1.0, 2.0] from there;
//   single strip: x in [kSingleX0, kSingleX1], z in [0.3, 2.7].
inline constexpr double kPairX0 = 1.45, kPairX1 = 1.6;
inline constexpr double kSingleX0 = -1.75, kSingleX1 = -1.6;
inline constexpr double kStripZ0 = 0.3, kStripZ1 = 2.7;
SyntheticScene stripScene();
// Writes DIR/masks/<photo name>.png for stripScene: each photo masks the wall
// strip(s) it must not see (0 where a pixel's centre ray hits the wall within
// 3 cm of such a strip, 255 elsewhere).
void writeStripMasks(const SyntheticScene& scene, const std::filesystem::path& dir);

}  // namespace vktex::test
