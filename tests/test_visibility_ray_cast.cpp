// The ray caster (visibility/ray_cast.h): the hierarchy's structure, the
// occlusion test and its distance guard on hand-built occluders, face-sample
// counts worked out by hand (a half-shadowed face) and against a double-
// precision reference (a distorted camera), castFrame against the CPU
// rasterizer, bad input, and the GPU caster against the CPU one bit for bit
// (random scenes, all three queries, forced small batches).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "support/error_text.h"
#include "support/raster_scenes.h"
#include "support/vk_test.h"
#include "visibility/bvh.h"
#include "visibility/cpu_raster.h"
#include "visibility/ray_cast.h"

namespace vktex {
namespace {

// A RasterMesh with the local origin at the world origin.
RasterMesh meshOf(const std::vector<glm::vec3>& corners) {
    RasterMesh m;
    for (const glm::vec3& c : corners) {
        m.indices.push_back(static_cast<uint32_t>(m.positions.size()));
        m.positions.emplace_back(c, 0.0f);
    }
    return m;
}

// Appends the axis-aligned quad x in [x0, x1], y in [y0, y1] at depth z as two
// faces split along the diagonal (x0, y0) - (x1, y1).
void addQuad(std::vector<glm::vec3>& corners, float x0, float y0, float x1, float y1, float z) {
    corners.insert(corners.end(), {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y0, z}, {x1, y1, z}, {x0, y1, z}});
}

// simpleCamera's view from the local origin with the identity pose, so local
// coordinates are camera space.
RasterView identityView(const Camera& camera, float near_plane = 0.01f) {
    RasterView view;
    view.rotation_rows[0] = {1, 0, 0, 0};
    view.rotation_rows[1] = {0, 1, 0, 0};
    view.rotation_rows[2] = {0, 0, 1, 0};
    view.translation = {0, 0, 0, 0};
    view.frame = idealFrame(camera);
    view.near_plane = near_plane;
    return view;
}

using test::errorOf;

TEST(RayCastBvh, EveryFaceOnceBoxesNestedDeterministic) {
    const test::RasterInput in = test::makeRasterInput(test::randomScene(3, {.face_count = 600}));
    const Bvh bvh = buildBvh(in.mesh);
    ASSERT_EQ(bvh.triangles.size(), in.mesh.faceCount());
    EXPECT_LE(bvh.depth, shader::kBvhMaxDepth);
    std::vector<int> seen(in.mesh.faceCount(), 0);
    for (const shader::RayTriangle& t : bvh.triangles) ++seen[t.face];
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(seen.size()));
    auto inside = [](const shader::BvhNode& c, const shader::BvhNode& p) {
        return c.lo_x >= p.lo_x && c.lo_y >= p.lo_y && c.lo_z >= p.lo_z && c.hi_x <= p.hi_x && c.hi_y <= p.hi_y &&
               c.hi_z <= p.hi_z;
    };
    size_t leaf_triangles = 0;
    for (size_t i = 0; i < bvh.nodes.size(); ++i) {
        const shader::BvhNode& n = bvh.nodes[i];
        if (n.count > 0) {
            leaf_triangles += n.count;
            for (uint32_t k = n.first; k < n.first + n.count; ++k) {
                const shader::RayTriangle& t = bvh.triangles[k];
                for (float x : {t.v0x, t.v1x, t.v2x}) EXPECT_TRUE(x >= n.lo_x && x <= n.hi_x);
                for (float z : {t.v0z, t.v1z, t.v2z}) EXPECT_TRUE(z >= n.lo_z && z <= n.hi_z);
            }
        } else {
            ASSERT_LT(n.first, bvh.nodes.size());
            EXPECT_TRUE(inside(bvh.nodes[i + 1], n)) << "node " << i;
            EXPECT_TRUE(inside(bvh.nodes[n.first], n)) << "node " << i;
        }
    }
    EXPECT_EQ(leaf_triangles, bvh.triangles.size());
    const Bvh again = buildBvh(in.mesh);
    ASSERT_EQ(again.nodes.size(), bvh.nodes.size());
    EXPECT_EQ(std::memcmp(again.nodes.data(), bvh.nodes.data(), bvh.nodes.size() * sizeof(shader::BvhNode)), 0);
    EXPECT_EQ(std::memcmp(again.triangles.data(), bvh.triangles.data(),
                          bvh.triangles.size() * sizeof(shader::RayTriangle)),
              0);
}

// Coincident faces (all centroids equal) are halved, not left in one leaf.
TEST(RayCastBvh, CoincidentFacesStillSplit) {
    std::vector<glm::vec3> corners;
    for (int i = 0; i < 64; ++i) corners.insert(corners.end(), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    const Bvh bvh = buildBvh(meshOf(corners));
    for (const shader::BvhNode& n : bvh.nodes) EXPECT_LE(n.count, shader::kBvhLeafTriangles);
    EXPECT_EQ(bvh.depth, 4u);  // 64 -> 32 -> 16 -> 8 -> 4
}

TEST(RayCastBvh, FaceSampleOrderAndCentroids) {
    // Level 3: row 0 holds upright (0,0), inverted (0,0), upright (1,0), ...
    const uint32_t level = 3;
    auto near = [](shader::vec3 wf, double w1, double w2) {
        const glm::dvec3 w(wf);
        return std::abs(w.y - w1) < 1e-7 && std::abs(w.z - w2) < 1e-7 && std::abs(w.x + w.y + w.z - 1.0) < 1e-6;
    };
    EXPECT_TRUE(near(shader::faceSampleBarycentric(0, level), 1.0 / 9, 1.0 / 9));
    EXPECT_TRUE(near(shader::faceSampleBarycentric(1, level), 2.0 / 9, 2.0 / 9));
    EXPECT_TRUE(near(shader::faceSampleBarycentric(2, level), 4.0 / 9, 1.0 / 9));
    EXPECT_TRUE(near(shader::faceSampleBarycentric(5, level), 1.0 / 9, 4.0 / 9));  // row 1 starts at 1 * (6 - 1)
    EXPECT_TRUE(near(shader::faceSampleBarycentric(8, level), 1.0 / 9, 7.0 / 9));  // the top corner's triangle
    // Every centroid of the subdivision exactly once, at every level.
    for (uint32_t l : {1u, 2u, 5u, 64u}) {
        std::set<std::pair<long, long>> expected, got;
        for (uint32_t j = 0; j < l; ++j)
            for (uint32_t i = 0; i + j < l; ++i) {
                expected.emplace(3 * i + 1, 3 * j + 1);
                if (i + j + 1 < l) expected.emplace(3 * i + 2, 3 * j + 2);
            }
        for (uint32_t k = 0; k < l * l; ++k) {
            const glm::dvec3 w(shader::faceSampleBarycentric(k, l));
            got.emplace(std::lround(w.y * 3.0 * l), std::lround(w.z * 3.0 * l));
        }
        EXPECT_EQ(got, expected) << "level " << l;
    }
}

class RayCastCpu : public ::testing::Test {};

// A square occluder (two faces split along a diagonal) at z = 0 between
// points at z < 0 and the eye at (0, 0, 5).
TEST_F(RayCastCpu, OccluderBlocksBehindNotBeside) {
    std::vector<glm::vec3> corners;
    addQuad(corners, -1, -1, 1, 1, 0);
    const RasterMesh mesh = meshOf(corners);
    const auto caster = makeCpuRayCaster(mesh);
    const float eps = static_cast<float>(kRayEpsilonFraction * std::sqrt(8.0));  // diagonal 2 sqrt(2)
    const glm::vec3 eye(0, 0, 5);
    const std::vector<glm::vec4> points = {
        {0, 0, -5, 0},          // 0: behind the centre: blocked
        {3, 0, -5, 0},          // 1: crosses z = 0 at x = 1.5, beside: free
        {0.3f, 0.3f, -5, 0},    // 2: crosses on the shared diagonal: blocked (edges belong to both faces)
        {1, 1, 0, 0},           // 3: the corner both faces share: free (distance guard)
        {0.5f, -0.5f, 0, 0},    // 4: on face 0 itself: free
        {0, 0, -2 * eps, 0},    // 5: the occluder 2 eps away: blocked
        {0, 0, -0.5f * eps, 0}, // 6: the occluder 0.5 eps away: free
        {0, 0, 10, 0},          // 7: beyond the eye, the occluder behind both: free
    };
    const std::vector<uint8_t> expected = {1, 0, 1, 0, 0, 1, 0, 0};
    EXPECT_EQ(caster->pointsOccluded(points, eye), expected);
    // The occluder beyond the eye (seen from the point) does not count.
    EXPECT_EQ(caster->pointsOccluded(std::vector<glm::vec4>{{0, 0, -5, 0}}, glm::vec3(0, 0, -1)),
              std::vector<uint8_t>{0});
    EXPECT_EQ(caster->bvhNodes(), 1u);  // two faces: one leaf
}

// Face 0 (level 4) and face 1 (level 8): right triangles with legs of 1 along
// x and y at z = 4; faces 2, 3: a quad at z = 2 covering x < 0.125, which
// shadows x < 0.25 on the faces (seen from the origin). A sample with
// barycentric weight u of corner 1 lies at x = u; the samples' u are
// (3i + 1) / 3L and (3i + 2) / 3L (ray_cast_shared.h). Hidden: u < 1/4.
//   L = 4: u = 1/12 (4 upright, i = 0), 2/12 (3 inverted, i = 0) -> 7 of 16 hidden.
//   L = 8: upright i = 0, 1 (8 + 7), inverted i = 0, 1 (7 + 6) -> 28 of 64 hidden.
// 7/16 is also the hidden share of the area (1 - (3/4)^2): the samples are
// exact for a shadow line on the subdivision's grid.
TEST_F(RayCastCpu, HalfShadowedFaceCountsByHand) {
    std::vector<glm::vec3> corners = {{0, 0, 4}, {1, 0, 4}, {0, 1, 4}, {0, -1.5f, 4}, {1, -1.5f, 4}, {0, -0.5f, 4}};
    addQuad(corners, -1, -1, 0.125f, 1, 2);
    const RasterMesh mesh = meshOf(corners);
    const Camera camera = test::simpleCamera();  // 64 x 48, f = 50: the faces project inside the photo
    const RasterView view = identityView(camera);
    const std::vector<uint32_t> levels = {4, 8, 0, 0};
    const FaceSampleCounts counts = makeCpuRayCaster(mesh)->faceSamples({&view, &camera, levels});
    EXPECT_EQ(counts.in_front, (std::vector<uint32_t>{16, 64, 0, 0}));
    EXPECT_EQ(counts.in_photo, (std::vector<uint32_t>{16, 64, 0, 0}));
    EXPECT_EQ(counts.visible, (std::vector<uint32_t>{9, 36, 0, 0}));
}

// In-front and in-photo counts under strong OPENCV distortion, against a
// double-precision reference built from Camera::distort and the lattice
// centroids; the face spans the near plane and the photo border.
TEST_F(RayCastCpu, InPhotoWithDistortedCamera) {
    Camera camera;
    camera.model = CameraModel::OpenCV;
    camera.width = 64;
    camera.height = 48;
    camera.params = {50, 52, 31, 25, -0.25, 0.06, 0.004, -0.003};
    // Corners: one far outside the photo to the right, one behind the camera.
    const std::vector<glm::vec3> corners = {{-1.5f, -1, 3}, {4, 0.5f, 3}, {0, 1, -1}};
    const RasterMesh mesh = meshOf(corners);
    const RasterView view = identityView(camera, 0.05f);
    const double near_plane = view.near_plane;
    const uint32_t level = 16;
    const std::vector<uint32_t> levels = {level};
    const FaceSampleCounts counts = makeCpuRayCaster(mesh)->faceSamples({&view, &camera, levels});

    uint32_t in_front = 0, in_photo = 0, pinhole_in_photo = 0;
    double closest_to_border = 1e9;
    for (uint32_t j = 0; j < level; ++j)
        for (uint32_t i = 0; i + j < level; ++i)
            for (int inverted = 0; inverted < 2; ++inverted) {
                if (inverted && i + j + 1 >= level) continue;
                const double u = (3.0 * i + 1 + inverted) / (3.0 * level), v = (3.0 * j + 1 + inverted) / (3.0 * level);
                const glm::dvec3 p = (1 - u - v) * glm::dvec3(corners[0]) + u * glm::dvec3(corners[1]) +
                                     v * glm::dvec3(corners[2]);
                if (!(p.z > near_plane)) continue;
                ++in_front;
                const glm::dvec2 ideal(p.x / p.z, p.y / p.z);
                const glm::dvec2 d = camera.distort(ideal);
                const double px = camera.fx() * d.x + camera.cx(), py = camera.fy() * d.y + camera.cy();
                const double pin_x = camera.fx() * ideal.x + camera.cx(), pin_y = camera.fy() * ideal.y + camera.cy();
                in_photo += px >= 0 && py >= 0 && px < camera.width && py < camera.height;
                pinhole_in_photo += pin_x >= 0 && pin_y >= 0 && pin_x < camera.width && pin_y < camera.height;
                for (double gap : {px, py, camera.width - px, camera.height - py})
                    closest_to_border = std::min(closest_to_border, std::abs(gap));
                closest_to_border = std::min(closest_to_border, std::abs(p.z - near_plane));
            }
    ASSERT_GT(closest_to_border, 1e-3);  // no sample within rounding of a border: the reference is exact
    ASSERT_LT(in_front, level * level);
    ASSERT_LT(in_photo, in_front);
    ASSERT_NE(in_photo, pinhole_in_photo);  // the distortion matters here
    EXPECT_EQ(counts.in_front[0], in_front);
    EXPECT_EQ(counts.in_photo[0], in_photo);
    EXPECT_EQ(counts.visible[0], in_photo);  // nothing else in the scene
}

// Pixels where both buffers hold the same face in the whole 3 x 3 neighbourhood.
bool uniform3x3(const VisibilityBuffer& b, int x, int y) {
    const uint32_t f = b.face(x, y);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int nx = std::clamp(x + dx, 0, b.width - 1), ny = std::clamp(y + dy, 0, b.height - 1);
            if (b.face(nx, ny) != f) return false;
        }
    return true;
}

struct FrameAgreement {
    size_t pixels = 0, same = 0, interior_covered = 0;
};

// castFrame and rasterizeCpu on one scene: wherever both buffers are uniform
// over the 3 x 3 neighbourhood (no edge nearby, where the rasterizer's
// 1/256-pixel snapping and the top-left rule decide), the same face and, where
// covered, the same depth (the rasterizer interpolates 1/z in float).
FrameAgreement compareWithRaster(const test::RasterInput& in, const char* label) {
    const VisibilityBuffer raster = rasterizeCpu(in.mesh, in.view);
    const VisibilityBuffer cast = makeCpuRayCaster(in.mesh)->castFrame(in.view);
    FrameAgreement a;
    EXPECT_EQ(cast.width, raster.width);
    EXPECT_EQ(cast.height, raster.height);
    if (cast.width != raster.width || cast.height != raster.height) return a;
    a.pixels = cast.keys.size();
    for (int y = 0; y < cast.height; ++y)
        for (int x = 0; x < cast.width; ++x) {
            const bool equal = cast.face(x, y) == raster.face(x, y);
            a.same += equal;
            if (!uniform3x3(cast, x, y) || !uniform3x3(raster, x, y)) continue;
            EXPECT_TRUE(equal) << label << " pixel (" << x << ", " << y << "): cast face " << cast.face(x, y)
                               << ", raster face " << raster.face(x, y);
            if (equal && raster.face(x, y) != VisibilityBuffer::kNoFace) {
                ++a.interior_covered;
                EXPECT_NEAR(cast.depth(x, y), raster.depth(x, y), 1e-4 * double(raster.depth(x, y)))
                    << label << " pixel (" << x << ", " << y << ")";
            }
        }
    return a;
}

TEST_F(RayCastCpu, CastFrameMatchesRasterizerAwayFromEdges) {
    // Cluttered random soups (sub-pixel to huge faces, crossing the camera plane).
    for (uint32_t seed : {1u, 2u}) {
        const std::string label = cat("random scene ", seed);
        const FrameAgreement a = compareWithRaster(
            test::makeRasterInput(test::randomScene(seed, {.face_count = 800, .width = 96, .height = 72})),
            label.c_str());
        EXPECT_GE(a.same, a.pixels * 99 / 100) << label;
        EXPECT_GT(a.interior_covered, 0u) << label;
    }
    // Large surfaces: most pixels are away from edges.
    const FrameAgreement planes = compareWithRaster(test::makeRasterInput(test::twoPlanesScene()), "two planes");
    EXPECT_GT(planes.interior_covered, planes.pixels / 2);
    const FrameAgreement grid =
        compareWithRaster(test::makeRasterInput(test::gridScene({3.25, 2.25, 60.75, 45.75}, 4, 3, 7)), "grid");
    EXPECT_GT(grid.interior_covered, grid.pixels / 4);
    EXPECT_GE(grid.same, grid.pixels * 99 / 100);
}

TEST_F(RayCastCpu, RejectsBadInput) {
    EXPECT_NE(errorOf([] { makeCpuRayCaster(RasterMesh{}); }).find("at least one face"), std::string::npos);
    RasterMesh bad = meshOf({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    bad.indices[2] = 7;
    EXPECT_NE(errorOf([&] { makeCpuRayCaster(bad); }).find("face 0: vertex index 7 out of range (3 vertices)"),
              std::string::npos);
    bad.indices[2] = 2;
    bad.positions[1].y = std::nanf("");
    EXPECT_NE(errorOf([&] { makeCpuRayCaster(bad); }).find("vertex 1 (face 0) has non-finite"), std::string::npos);

    const RasterMesh mesh = meshOf({{0, 0, 4}, {1, 0, 4}, {0, 1, 4}, {0, 0, 5}, {1, 0, 5}, {0, 1, 5}});
    const auto caster = makeCpuRayCaster(mesh);
    const Camera camera = test::simpleCamera();
    const RasterView view = identityView(camera);
    const std::vector<uint32_t> one = {1};
    EXPECT_NE(errorOf([&] { caster->faceSamples({&view, &camera, one}); })
                  .find("expected one sample level per face (2), got 1"),
              std::string::npos);
    const std::vector<uint32_t> too_fine = {1, kMaxFaceSampleLevel + 1};
    EXPECT_NE(errorOf([&] { caster->faceSamples({&view, &camera, too_fine}); })
                  .find("face 1: expected a sample level of 0..64, got 65"),
              std::string::npos);
    const std::vector<uint32_t> two = {1, 1};
    EXPECT_NE(errorOf([&] { caster->faceSamples({nullptr, &camera, two}); }).find("needs a view and a camera"),
              std::string::npos);
    RasterView no_near = view;
    no_near.near_plane = 0;
    EXPECT_NE(errorOf([&] { caster->castFrame(no_near); }).find("positive finite near plane, got 0"),
              std::string::npos);
    const std::vector<glm::vec4> points = {{0, 0, 0, 0}, {0, INFINITY, 0, 0}};
    EXPECT_NE(errorOf([&] { caster->pointsOccluded(points, glm::vec3(0)); }).find("point 1 has non-finite"),
              std::string::npos);
}

// ---- GPU against CPU.

// Mesh corners (every 3rd) and points spread over the mesh's bounding box.
std::vector<glm::vec4> probePoints(const RasterMesh& mesh, size_t extra) {
    std::vector<glm::vec4> points;
    glm::vec3 lo(mesh.positions[0]), hi(mesh.positions[0]);
    for (size_t i = 0; i < mesh.indices.size(); i += 3) {
        const glm::vec4 p = mesh.positions[mesh.indices[i]];
        points.push_back(p);
        lo = glm::min(lo, glm::vec3(p));
        hi = glm::max(hi, glm::vec3(p));
    }
    uint32_t state = 12345;
    auto next = [&] {
        state = state * 1664525u + 1013904223u;  // LCG: any fixed sequence will do
        return static_cast<float>(state >> 8) / 16777216.0f;
    };
    for (size_t i = 0; i < extra; ++i) {
        const float x = next(), y = next(), z = next();
        points.emplace_back(lo.x + (hi.x - lo.x) * x, lo.y + (hi.y - lo.y) * y, lo.z + (hi.z - lo.z) * z, 0.0f);
    }
    return points;
}

// 0 (skipped), small, medium and a few of the finest levels.
std::vector<uint32_t> mixedLevels(uint32_t face_count) {
    static constexpr uint32_t kPattern[] = {0, 1, 2, 3, 5, 8, 16};
    std::vector<uint32_t> levels(face_count);
    for (uint32_t f = 0; f < face_count; ++f) levels[f] = f % 97 == 0 ? kMaxFaceSampleLevel : kPattern[f % 7];
    return levels;
}

glm::vec3 eyeOf(const RasterView& view) {
    const glm::vec4 e = viewParams(view, nullptr, 0.0f).eye;
    return glm::vec3(e);
}

// What the queries found (to check that a comparison saw every outcome).
struct QueryTotals {
    uint64_t points = 0, blocked = 0, in_front = 0, in_photo = 0, visible = 0;
};

QueryTotals expectSameQueries(RayCaster& gpu, RayCaster& cpu, const test::RasterInput& in, const Camera& camera,
                              const std::string& label) {
    EXPECT_EQ(gpu.bvhNodes(), cpu.bvhNodes()) << label;
    const VisibilityBuffer g = gpu.castFrame(in.view), c = cpu.castFrame(in.view);
    EXPECT_EQ(g.width, c.width);
    EXPECT_TRUE(g.keys == c.keys) << label << ": castFrame keys differ";

    QueryTotals totals;
    const std::vector<glm::vec4> points = probePoints(in.mesh, 500);
    const glm::vec3 eye = eyeOf(in.view);
    const std::vector<uint8_t> go = gpu.pointsOccluded(points, eye), co = cpu.pointsOccluded(points, eye);
    EXPECT_TRUE(go == co) << label << ": pointsOccluded differs";
    totals.points = co.size();
    totals.blocked = static_cast<uint64_t>(std::count(co.begin(), co.end(), uint8_t{1}));

    const std::vector<uint32_t> levels = mixedLevels(in.mesh.faceCount());
    const FaceSampleQuery query{&in.view, &camera, levels};
    const FaceSampleCounts gs = gpu.faceSamples(query), cs = cpu.faceSamples(query);
    EXPECT_TRUE(gs.in_front == cs.in_front) << label << ": in_front differs";
    EXPECT_TRUE(gs.in_photo == cs.in_photo) << label << ": in_photo differs";
    EXPECT_TRUE(gs.visible == cs.visible) << label << ": visible differs";
    for (size_t f = 0; f < cs.visible.size(); ++f) {
        totals.in_front += cs.in_front[f];
        totals.in_photo += cs.in_photo[f];
        totals.visible += cs.visible[f];
    }
    return totals;
}

void expectEveryOutcome(const QueryTotals& t, const std::string& label) {
    EXPECT_GT(t.blocked, 0u) << label;
    EXPECT_LT(t.blocked, t.points) << label;
    EXPECT_GT(t.visible, 0u) << label;
    EXPECT_LT(t.visible, t.in_photo) << label;
    EXPECT_LT(t.in_photo, t.in_front) << label;
}

class RayCastGpu : public test::VulkanTest {};

// Random soups (with faces crossing the camera plane right at the camera,
// which block most segments) and two planes, the near one hiding part of the
// far one (every outcome of every query).
TEST_F(RayCastGpu, MatchesCpuOnRandomScenes) {
    for (uint32_t seed : {4u, 5u}) {
        const test::RasterScene scene =
            test::randomScene(seed, {.face_count = 800, .width = 64, .height = 48, .distortion = seed == 5});
        const test::RasterInput in = test::makeRasterInput(scene);
        const auto gpu = makeGpuRayCaster(ctx(), in.mesh);
        const auto cpu = makeCpuRayCaster(in.mesh);
        expectSameQueries(*gpu, *cpu, in, scene.camera, cat("random scene ", seed));
    }
    const test::RasterScene planes = test::twoPlanesScene();
    const test::RasterInput in = test::makeRasterInput(planes);
    const auto gpu = makeGpuRayCaster(ctx(), in.mesh);
    const auto cpu = makeCpuRayCaster(in.mesh);
    expectEveryOutcome(expectSameQueries(*gpu, *cpu, in, planes.camera, "two planes"), "two planes");
}

// A cap of 100 items per batch: points in batches of 100, frames one row at a
// time, face samples in batches of 128 chunks (one level-64 face's worth).
TEST_F(RayCastGpu, SmallBatchesGiveTheSameAnswer) {
    const test::RasterScene scene = test::randomScene(6, {.face_count = 400, .width = 40, .height = 30});
    const test::RasterInput in = test::makeRasterInput(scene);
    const auto gpu = makeGpuRayCaster(ctx(), in.mesh, 100);
    const auto cpu = makeCpuRayCaster(in.mesh);
    const QueryTotals totals = expectSameQueries(*gpu, *cpu, in, scene.camera, "small batches");
    EXPECT_GT(totals.points, 500u);
    EXPECT_GT(totals.in_front, 128u * shader::kFaceSamplesPerChunk);  // more than one batch of samples
    EXPECT_TRUE(gpu->pointsOccluded({}, glm::vec3(0)).empty());
}

}  // namespace
}  // namespace vktex
