// The synthetic scenes of tests/support/synthetic_scene.h: their photos must
// show the analytic colour where the geometry says, so the expected hit points
// here are computed independently of the support's ray caster (ray / plane and
// ray / box slab intersections).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <set>
#include <tuple>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "core/error.h"
#include "scene/mesh.h"
#include "scene/scene.h"
#include "support/cli_run.h"
#include "support/synthetic_scene.h"

namespace vktex::test {
namespace {

// Points closer than this (metres) to a checker boundary, a wall border or the
// column's silhouette are skipped: a pixel's footprint on the wall is at most
// ~0.035 m in these scenes (7 m away, f = 360, 55 degrees oblique).
constexpr double kMargin = 0.05;

struct Ray {
    glm::dvec3 origin, dir;
};

// World ray through `pixel` of photo i, through the camera model's undistortion.
Ray pixelRay(const SyntheticScene& s, size_t i, glm::dvec2 pixel) {
    return {s.poses[i].centre(), glm::transpose(s.poses[i].rotationMatrix()) * s.cameras[i].pixelRay(pixel)};
}

// World ray along the camera-frame direction (n.x, n.y, 1).
Ray normalizedRay(const SyntheticScene& s, size_t i, glm::dvec2 n) {
    return {s.poses[i].centre(), glm::transpose(s.poses[i].rotationMatrix()) * glm::dvec3(n, 1.0)};
}

// Entry parameter of the ray into the box [lo, hi] (slab method), if it enters
// it in front of the origin.
std::optional<double> boxEntry(const Ray& r, const glm::dvec3& lo, const glm::dvec3& hi) {
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
        const double a = (lo[k] - r.origin[k]) / r.dir[k], b = (hi[k] - r.origin[k]) / r.dir[k];
        t0 = std::max(t0, std::min(a, b));
        t1 = std::min(t1, std::max(a, b));
    }
    if (t0 > t1 || t0 <= 0.0) return std::nullopt;
    return t0;
}

// The column box grown by `grow` on every side.
std::optional<double> columnEntry(const Ray& r, double grow) {
    const glm::dvec3 h(kColumnHalfSize + grow, kColumnHalfSize + grow, 0.0);
    const glm::dvec3 c(0.0, kColumnCentreY, 0.0);
    return boxEntry(r, c - h - glm::dvec3(0, 0, grow), c + h + glm::dvec3(0, 0, kWallHeight + grow));
}

// Where the ray meets the wall, if it does at least kMargin inside its borders,
// kMargin away from checker boundaries, and nothing (column + margin) is in front.
std::optional<glm::dvec3> clearWallHit(const Ray& r, double margin = kMargin) {
    if (!(r.dir.y > 0.0)) return std::nullopt;
    const glm::dvec3 p = r.origin + (-r.origin.y / r.dir.y) * r.dir;
    if (std::abs(p.x) > kWallHalfWidth - margin || p.z < margin || p.z > kWallHeight - margin) return std::nullopt;
    if (checkerEdgeDistance(p) < margin || columnEntry(r, margin)) return std::nullopt;
    return p;
}

std::array<int, 3> pixelAt(const Photo& photo, glm::dvec2 pixel) {
    const size_t o = 4 * (static_cast<size_t>(pixel.y) * photo.width + static_cast<size_t>(pixel.x));
    return {photo.rgba8[o], photo.rgba8[o + 1], photo.rgba8[o + 2]};
}

std::array<int, 3> expectedBytes(const glm::dvec3& world) {
    const glm::vec3 c = checkerAlbedo(world);
    return {int(std::lround(c.x * 255.0f)), int(std::lround(c.y * 255.0f)), int(std::lround(c.z * 255.0f))};
}

int maxDiff(const std::array<int, 3>& a, const std::array<int, 3>& b) {
    return std::max({std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2])});
}

template <class F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected vktex::Error";
    return {};
}

TEST(SyntheticAlbedo, ColoursAreQuantisedInRangeAndAdjacentCellsDiffer) {
    std::set<std::tuple<int, int, int>> distinct;
    for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j)
            for (int k = -3; k <= 3; ++k) {
                const glm::dvec3 centre = kCheckerCell * glm::dvec3(i, j, k);
                const auto c = expectedBytes(centre);
                const glm::vec3 f = checkerAlbedo(centre);
                for (int ch = 0; ch < 3; ++ch) {
                    EXPECT_EQ(f[ch], static_cast<float>(c[ch]) / 255.0f);  // exact in 8 bit
                    EXPECT_GE(c[ch], 38);
                    EXPECT_LE(c[ch], 217);
                }
                // Constant inside the cell, up to just before its boundary.
                EXPECT_EQ(c, expectedBytes(centre + glm::dvec3(0.49, -0.49, 0.3) * kCheckerCell));
                for (int axis = 0; axis < 3; ++axis) {
                    glm::dvec3 next = centre;
                    next[axis] += kCheckerCell;
                    EXPECT_GE(std::abs(c[0] - expectedBytes(next)[0]), 25) << i << " " << j << " " << k;
                }
                distinct.insert({c[0], c[1], c[2]});
            }
    EXPECT_GE(distinct.size(), 330u);  // of 343 cells: a hash, collisions are rare
}

TEST(SyntheticAlbedo, EdgeDistance) {
    EXPECT_DOUBLE_EQ(checkerEdgeDistance({0.0, 0.0, 0.0}), 0.125);  // a cell centre
    EXPECT_DOUBLE_EQ(checkerEdgeDistance({0.125, 0.0, 0.0}), 0.0);  // on a boundary
    EXPECT_NEAR(checkerEdgeDistance({0.1, 0.03, 0.5}), 0.025, 1e-15);
    EXPECT_NEAR(checkerEdgeDistance({-0.6, 2.0, -1.0}), 0.025, 1e-15);
}

TEST(SyntheticWallScene, LayoutAndWinding) {
    const SyntheticScene s = wallWithColumnScene();
    ASSERT_EQ(s.mesh.faces.size(), 14u);
    ASSERT_EQ(s.cameras.size(), 5u);
    ASSERT_EQ(s.poses.size(), 5u);
    ASSERT_EQ(s.photo_names.size(), 5u);
    const Pose& front = s.poses[kWallFrontCamera];
    EXPECT_LT(glm::length(front.centre() - glm::dvec3(0.05, -5, 1.55)), 1e-12);
    EXPECT_LT(glm::length(front.viewDirection() - glm::dvec3(0, 1, 0)), 1e-12);
    const glm::dvec3 wall_centre(0, 0, 1.5);
    for (size_t i = 0; i < s.poses.size(); ++i) {
        const double d = glm::length(s.poses[i].centre() - wall_centre);
        EXPECT_GE(d, 4.0) << i;
        EXPECT_LE(d, 6.0) << i;
        if (i != kWallFrontCamera) {
            EXPECT_GT(d, 5.5) << i;
            EXPECT_LT(s.poses[i].centre().y, -4.99) << i;  // not closer to the wall plane
        }
        EXPECT_EQ(s.cameras[i].id, i + 1);
    }
    // Wall: face 0 faces the cameras, face 1 is flipped.
    EXPECT_LT(faceNormal(s.mesh, 0).y, 0.0);
    EXPECT_GT(faceNormal(s.mesh, 1).y, 0.0);
    const glm::dvec3 column_centre(0, kColumnCentreY, 1.5);
    for (uint32_t f = kColumnFirstFace; f < kColumnFirstFace + 12; ++f) {
        const glm::uvec3 v = s.mesh.faces[f];
        const glm::dvec3 mid = (s.mesh.positions[v.x] + s.mesh.positions[v.y] + s.mesh.positions[v.z]) / 3.0;
        const double outward = glm::dot(faceNormal(s.mesh, f), mid - column_centre);
        if (f == kColumnFlippedFace)
            EXPECT_LT(outward, 0.0);
        else
            EXPECT_GT(outward, 0.0) << f;
    }
}

// (a) Every sampled pixel whose ray meets the wall clear of borders, checker
// edges and the column shows the analytic colour, in every camera.
TEST(SyntheticWallScene, WallPixelsShowTheAnalyticColour) {
    const SyntheticScene s = wallWithColumnScene();
    for (size_t i = 0; i < s.cameras.size(); ++i) {
        const Photo photo = renderPhoto(s, i);
        ASSERT_EQ(photo.width, 320);
        ASSERT_EQ(photo.height, 240);
        size_t checked = 0;
        for (int y = 0; y < photo.height; y += 3)
            for (int x = 0; x < photo.width; x += 3) {
                const glm::dvec2 pixel(x + 0.5, y + 0.5);
                const auto p = clearWallHit(pixelRay(s, i, pixel));
                if (!p) continue;
                ++checked;
                ASSERT_LE(maxDiff(pixelAt(photo, pixel), expectedBytes(*p)), 1)
                    << s.photo_names[i] << " pixel " << x << "," << y << " wall point " << p->x << "," << p->z;
            }
        EXPECT_GT(checked, 800u) << s.photo_names[i];
    }
}

// Pixels across a checker edge are the mean of their 4 x 4 samples (sample
// (sx, sy) at offset ((sx + 0.5) / 4, (sy + 0.5) / 4) in the pixel), rounded.
TEST(SyntheticWallScene, EdgePixelsAverageTheirSamples) {
    constexpr int kSupersample = 4;
    constexpr double kSampleMargin = 1e-9;  // rounding only: a sample is a point
    const SyntheticScene s = wallWithColumnScene();
    for (const size_t i : {kWallFrontCamera, size_t{3}}) {
        const Photo photo = renderPhoto(s, i, kSupersample);
        size_t mixed = 0;
        for (int y = 0; y < photo.height; ++y)
            for (int x = 0; x < photo.width; ++x) {
                glm::dvec3 sum(0.0);
                std::set<std::array<int, 3>> colours;
                bool clear = true;
                for (int sy = 0; sy < kSupersample && clear; ++sy)
                    for (int sx = 0; sx < kSupersample && clear; ++sx) {
                        const glm::dvec2 at(x + (sx + 0.5) / kSupersample, y + (sy + 0.5) / kSupersample);
                        const Ray r = pixelRay(s, i, at);
                        const auto p = clearWallHit(r, 0.0);
                        clear = p && !columnEntry(r, kMargin);
                        if (!clear) break;
                        // Exactly on a boundary the side is a matter of rounding.
                        clear = checkerEdgeDistance(*p) > kSampleMargin;
                        sum += glm::dvec3(checkerAlbedo(*p));
                        colours.insert(expectedBytes(*p));
                    }
                if (!clear || colours.size() < 2) continue;
                ++mixed;
                const glm::dvec3 mean = sum * (255.0 / (kSupersample * kSupersample));
                const std::array<int, 3> expected = {int(std::lround(mean.x)), int(std::lround(mean.y)),
                                                     int(std::lround(mean.z))};
                ASSERT_LE(maxDiff(pixelAt(photo, {x + 0.5, y + 0.5}), expected), 1)
                    << s.photo_names[i] << " pixel " << x << "," << y;
            }
        EXPECT_GT(mixed, 1000u) << s.photo_names[i];
    }
}

// (b) In the front camera the column hides the wall behind the image centre.
TEST(SyntheticWallScene, ColumnOccludesTheWallInTheFrontCamera) {
    const SyntheticScene s = wallWithColumnScene();
    const size_t i = kWallFrontCamera;
    const glm::dvec2 pixel(160.5, 120.5);
    const Ray r = pixelRay(s, i, pixel);
    const glm::dvec3 on_column = r.origin + ((kColumnCentreY - kColumnHalfSize - r.origin.y) / r.dir.y) * r.dir;
    const glm::dvec3 on_wall = r.origin + (-r.origin.y / r.dir.y) * r.dir;
    ASSERT_GT(checkerEdgeDistance(on_column), kMargin);
    ASSERT_GT(checkerEdgeDistance(on_wall), kMargin);
    ASSERT_GE(std::abs(expectedBytes(on_column)[0] - expectedBytes(on_wall)[0]), 25);  // adjacent cells in y
    const auto seen = pixelAt(renderPhoto(s, i), pixel);
    EXPECT_LE(maxDiff(seen, expectedBytes(on_column)), 1);
    EXPECT_GT(maxDiff(seen, expectedBytes(on_wall)), 1);
}

// Every wall point is seen unoccluded (and inside the frame) by some camera,
// while the front camera misses some: what end-to-end tests rely on.
TEST(SyntheticWallScene, EveryWallPointSeenUnoccludedBySomeCamera) {
    const SyntheticScene s = wallWithColumnScene();
    size_t hidden_in_front = 0;
    for (double x = -1.98; x <= 1.98; x += 0.04)
        for (double z = 0.02; z <= 2.98; z += 0.04) {
            const glm::dvec3 p(x, 0.0, z);
            bool seen = false;
            for (size_t i = 0; i < s.cameras.size(); ++i) {
                const glm::dvec3 c = s.poses[i].toCamera(p);
                const auto px = s.cameras[i].project(c);
                const bool in_frame = px && px->x > 0 && px->y > 0 && px->x < 320 && px->y < 240;
                const bool clear = !columnEntry({s.poses[i].centre(), p - s.poses[i].centre()}, 0.0);
                if (i == kWallFrontCamera && in_frame && !clear) ++hidden_in_front;
                seen = seen || (in_frame && clear);
            }
            EXPECT_TRUE(seen) << x << " " << z;
        }
    EXPECT_GT(hidden_in_front, 500u);
}

// (c) The written scene directory reads back through the engine unchanged.
TEST(SyntheticWallScene, WriteSceneDirReadsBack) {
    for (const bool distortion : {false, true}) {
        const SyntheticScene s = wallWithColumnScene(distortion);
        const TempDir dir;
        writeSceneDir(s, dir.path(), 1);
        SceneOptions options;
        options.scene_dir = dir.path();
        const Scene scene = loadScene(options);
        ASSERT_EQ(scene.model.cameras.size(), s.cameras.size());
        ASSERT_EQ(scene.model.images.size(), s.cameras.size());
        EXPECT_EQ(scene.photosFound(), s.cameras.size());
        for (size_t i = 0; i < s.cameras.size(); ++i) {
            const Camera& cam = scene.model.cameras[i];
            EXPECT_EQ(cam.id, s.cameras[i].id);
            EXPECT_EQ(cam.model, s.cameras[i].model);
            EXPECT_EQ(cam.width, 320);
            ASSERT_EQ(cam.params.size(), s.cameras[i].params.size());
            for (size_t k = 0; k < cam.params.size(); ++k) EXPECT_NEAR(cam.params[k], s.cameras[i].params[k], 1e-12);
            const ColmapImage& image = scene.model.images[i];
            EXPECT_EQ(image.name, s.photo_names[i]);
            EXPECT_EQ(image.camera_id, cam.id);
            for (int k = 0; k < 4; ++k) EXPECT_NEAR(image.pose.rotation[k], s.poses[i].rotation[k], 1e-12);
            EXPECT_LT(glm::length(image.pose.translation - s.poses[i].translation), 1e-12);
            EXPECT_TRUE(scene.photos[i].found);
        }
        const Photo back = loadPhoto(scene.photos[1].path);
        EXPECT_EQ(back.rgba8, renderPhoto(s, 1, 1).rgba8);  // PNG is lossless
        const Mesh mesh = loadMesh(dir.path() / "mesh.ply");
        EXPECT_EQ(mesh.positions, s.mesh.positions);  // float-exact coordinates
        EXPECT_EQ(mesh.faces, s.mesh.faces);
    }
}

// The colour photo i must show at pixel (x, y) when the whole pixel sees one
// checker cell of the wall: the wall hits of the rays through its centre and
// its four corners (undistorted by the camera model) are clear of the column
// and the wall borders and all have the same colour. Every sample ray of the
// pixel lies (up to ~1e-4 px of interpolation) in the hull of the corner rays,
// so its hit is in that cell too: kHullMargin covers the difference.
std::optional<std::array<int, 3>> wholePixelColour(const SyntheticScene& s, size_t i, int x, int y) {
    constexpr double kHullMargin = 0.002;
    const Camera& cam = s.cameras[i];
    std::optional<std::array<int, 3>> colour;
    for (const glm::dvec2 at : {glm::dvec2(0.5, 0.5), glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(0, 1),
                                glm::dvec2(1, 1)}) {
        const glm::dvec2 ideal = cam.undistort(cam.pixelToNormalized(glm::dvec2(x, y) + at));
        const auto hit = clearWallHit(normalizedRay(s, i, ideal), kHullMargin);
        if (!hit || (colour && *colour != expectedBytes(*hit))) return std::nullopt;
        colour = expectedBytes(*hit);
    }
    return colour;
}

// (d) With distortion a pixel shows what its UNDISTORTED ray hits: where
// undistortion moves the ray by more than 2 px (towards the corners) each
// photo matches its own rays, and where that puts the pixel on another checker
// cell than the pinhole photo's, the two photos differ.
TEST(SyntheticWallScene, DistortedPhotoFollowsTheUndistortedRay) {
    const SyntheticScene distorted = wallWithColumnScene(true);
    const SyntheticScene pinhole = wallWithColumnScene(false);
    size_t shifted = 0, other_cell = 0;
    for (size_t i = 0; i < distorted.cameras.size(); ++i) {
        const Camera& cam = distorted.cameras[i];
        ASSERT_EQ(cam.model, CameraModel::OpenCV);
        ASSERT_EQ(pinhole.cameras[i].model, CameraModel::Pinhole);
        const Photo photo_d = renderPhoto(distorted, i), photo_p = renderPhoto(pinhole, i);
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                const glm::dvec2 pixel(x + 0.5, y + 0.5);
                const glm::dvec2 n = cam.pixelToNormalized(pixel);
                const glm::dvec2 ideal = cam.undistort(n);
                ASSERT_LT(glm::length(cam.distort(ideal) - n), 1e-12);
                if (glm::length(cam.normalizedToPixel(ideal) - pixel) <= 2.0) continue;
                const auto expected_d = wholePixelColour(distorted, i, x, y);
                const auto expected_p = wholePixelColour(pinhole, i, x, y);
                if (!expected_d || !expected_p) continue;
                ++shifted;
                const auto seen_d = pixelAt(photo_d, pixel), seen_p = pixelAt(photo_p, pixel);
                ASSERT_LE(maxDiff(seen_d, *expected_d), 1) << i << ": " << x << "," << y;
                ASSERT_LE(maxDiff(seen_p, *expected_p), 1) << i << ": " << x << "," << y;
                if (*expected_d == *expected_p) continue;
                ++other_cell;
                ASSERT_GT(maxDiff(seen_d, seen_p), 1) << i << ": " << x << "," << y;
            }
    }
    EXPECT_GT(shifted, 1000u);
    EXPECT_GT(other_cell, 50u) << shifted;
}

TEST(SyntheticCubeScene, LayoutWindingAndColours) {
    const SyntheticScene s = cubeScene();
    ASSERT_EQ(s.mesh.faces.size(), 12u);
    ASSERT_EQ(s.cameras.size(), 6u);
    const glm::dvec3 centre(0, 0, 0.5);
    for (uint32_t f = 0; f < 12; ++f) {
        const glm::uvec3 v = s.mesh.faces[f];
        const glm::dvec3 mid = (s.mesh.positions[v.x] + s.mesh.positions[v.y] + s.mesh.positions[v.z]) / 3.0;
        const double outward = glm::dot(faceNormal(s.mesh, f), mid - centre);
        if (f == kCubeFlippedFace)
            EXPECT_LT(outward, 0.0);
        else
            EXPECT_GT(outward, 0.0) << f;
    }
    std::set<int> sides_seen;  // 0..5 as -X, +X, -Y, +Y, -Z, +Z
    for (size_t i = 0; i < s.cameras.size(); ++i) {
        EXPECT_NEAR(glm::length(s.poses[i].centre() - centre), 4.0, 1e-12);
        const Photo photo = renderPhoto(s, i);
        size_t checked = 0;
        for (int y = 0; y < photo.height; y += 2)
            for (int x = 0; x < photo.width; x += 2) {
                const glm::dvec2 pixel(x + 0.5, y + 0.5);
                const Ray r = pixelRay(s, i, pixel);
                const auto t = boxEntry(r, {-0.5, -0.5, 0.0}, {0.5, 0.5, 1.0});
                if (!t) continue;
                const glm::dvec3 p = r.origin + *t * r.dir;
                int near_sides = 0, side = -1;
                for (int k = 0; k < 3; ++k) {
                    const double lo = k == 2 ? 0.0 : -0.5, hi = lo + 1.0;
                    if (std::abs(p[k] - lo) < 1e-9) side = 2 * k;
                    if (std::abs(p[k] - hi) < 1e-9) side = 2 * k + 1;
                    near_sides += (p[k] - lo < kMargin) + (hi - p[k] < kMargin);
                }
                if (near_sides > 1 || checkerEdgeDistance(p) < kMargin) continue;
                ++checked;
                sides_seen.insert(side);
                ASSERT_LE(maxDiff(pixelAt(photo, pixel), expectedBytes(p)), 1)
                    << s.photo_names[i] << " " << x << "," << y;
            }
        EXPECT_GT(checked, 600u) << s.photo_names[i];
    }
    EXPECT_EQ(sides_seen, (std::set<int>{0, 1, 2, 3, 4, 5}));
}

TEST(SyntheticRender, CastRayFindsTheNearestFace) {
    const SyntheticScene s = wallWithColumnScene();
    const glm::dvec3 eye = s.poses[kWallFrontCamera].centre();
    const auto wall = castRay(s.mesh, eye, glm::dvec3(1.0, 0.0, 2.0) - eye);
    ASSERT_TRUE(wall);
    EXPECT_LT(wall->face, kWallFaceCount);
    EXPECT_NEAR(wall->t, 1.0, 1e-12);
    EXPECT_LT(glm::length(wall->point - glm::dvec3(1.0, 0.0, 2.0)), 1e-12);
    // Towards the wall centre the column's front side (faces 6, 7) is in the way.
    const auto column = castRay(s.mesh, eye, glm::dvec3(0.02, 1.0, 0.05));
    ASSERT_TRUE(column);
    EXPECT_TRUE(column->face == kColumnFlippedFace || column->face == kColumnFlippedFace + 1) << column->face;
    EXPECT_NEAR(column->point.y, kColumnCentreY - kColumnHalfSize, 1e-12);
    EXPECT_FALSE(castRay(s.mesh, eye, glm::dvec3(0.0, -1.0, 0.0)));  // away from everything
    EXPECT_FALSE(castRay(s.mesh, eye, glm::dvec3(1.0, 0.0, 0.0)));   // parallel to the wall, beside it
}

TEST(SyntheticRender, BackgroundIsBlackAndBadArgumentsThrow) {
    const SyntheticScene s = wallWithColumnScene();
    const Photo photo = renderPhoto(s, kWallFrontCamera, 1);
    EXPECT_EQ(pixelAt(photo, {2.5, 2.5}), (std::array<int, 3>{0, 0, 0}));  // above-left of the wall
    EXPECT_EQ(photo.rgba8[3], 255);
    EXPECT_NE(errorOf([&] { renderPhoto(s, 5); }).find("photo 5 out of range"), std::string::npos);
    EXPECT_NE(errorOf([&] { renderPhoto(s, 0, 0); }).find("supersample must be >= 1, got 0"), std::string::npos);
    SyntheticScene broken = s;
    broken.photo_names.pop_back();
    const TempDir dir;
    EXPECT_NE(errorOf([&] { writeSceneDir(broken, dir.path()); }).find("got 5 and 4"), std::string::npos);
}

}  // namespace
}  // namespace vktex::test
