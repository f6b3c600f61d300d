// GpuFaceStats (face_stats.h) and its CPU reference (face_stats_cpu.h): the
// gradient shader against a CPU Sobel, GPU against CPU on synthetic scenes
// (visible pixels exact), banding invariance, hand-computed answers (constant
// photo, step edge, pixels outside the photo), sub-pixel faces, bad input.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "face_stats_shared.h"
#include "spv/photo_gradient_spv.h"
#include "support/stats_compare.h"
#include "support/vk_test.h"
#include "visibility/cpu_raster.h"
#include "visibility/face_stats.h"
#include "visibility/face_stats_cpu.h"
#include "visibility/gpu_raster.h"
#include "visibility_shared.h"
#include "vk/descriptor_set.h"
#include "vk/pipeline.h"
#include "vk/transfer.h"

namespace vktex {
namespace {

constexpr float kNear = 0.01f;
constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;

using Rgb = std::array<uint8_t, 3>;

struct TestScene {
    RasterMesh mesh;
    RasterView view;
    Camera camera;
    Photo photo;
};

Camera pinhole(int w, int h, double f) {
    Camera c;
    c.id = 1;
    c.model = CameraModel::Pinhole;
    c.width = w;
    c.height = h;
    c.params = {f, f, w / 2.0, h / 2.0};
    return c;
}

// The ideal frame of `camera` grown by `margin` pixels on every side.
RasterView viewOf(const Camera& camera, int margin) {
    RasterView v;
    v.rotation_rows[0] = {1, 0, 0, 0};
    v.rotation_rows[1] = {0, 1, 0, 0};
    v.rotation_rows[2] = {0, 0, 1, 0};
    v.translation = {0, 0, 0, 0};
    v.frame = IdealFrame{camera.fx(), camera.fy(), camera.cx() + margin, camera.cy() + margin,
                         camera.width + 2 * margin, camera.height + 2 * margin};
    v.near_plane = kNear;
    return v;
}

Photo makePhoto(int w, int h, const std::function<Rgb(int, int)>& colour) {
    Photo p;
    p.width = w;
    p.height = h;
    p.rgba8.resize(static_cast<size_t>(w) * h * 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Rgb c = colour(x, y);
            uint8_t* t = &p.rgba8[(static_cast<size_t>(y) * w + x) * 4];
            t[0] = c[0], t[1] = c[1], t[2] = c[2], t[3] = 255;
        }
    return p;
}

// Camera space = world space here (identity pose).
void addTriangle(RasterMesh& m, glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    const auto base = static_cast<uint32_t>(m.positions.size());
    for (const glm::vec3& p : {a, b, c}) m.positions.emplace_back(p, 0.0f);
    for (uint32_t k = 0; k < 3; ++k) m.indices.push_back(base + k);
}

// A point at depth z that projects to ideal-frame pixel position (px, py).
glm::vec3 atPixel(const RasterView& v, double px, double py, double z) {
    const glm::dvec2 n = v.frame.toNormalized({px, py});
    return glm::vec3(glm::dvec3(n.x * z, n.y * z, z));
}

// A fronto-parallel rectangle over ideal pixel positions [x0, x1] x [y0, y1], two triangles.
void addRect(RasterMesh& m, const RasterView& v, double x0, double y0, double x1, double y1, double z) {
    addTriangle(m, atPixel(v, x0, y0, z), atPixel(v, x1, y0, z), atPixel(v, x1, y1, z));
    addTriangle(m, atPixel(v, x0, y0, z), atPixel(v, x1, y1, z), atPixel(v, x0, y1, z));
}

// A right triangle of `size` pixels with its corner at (px, py): covers no
// pixel centre when it stays inside one pixel's centre-free area.
void addTiny(RasterMesh& m, const RasterView& v, double px, double py, double z, double size = 0.15) {
    addTriangle(m, atPixel(v, px, py, z), atPixel(v, px + size, py, z), atPixel(v, px, py + size, z));
}

Rgb texture(int x, int y) {
    uint32_t h = static_cast<uint32_t>(x) * 73856093u ^ static_cast<uint32_t>(y) * 19349663u;
    h ^= h >> 13;
    return {static_cast<uint8_t>((x * 5 + y * 2) & 255), static_cast<uint8_t>(h & 255),
            static_cast<uint8_t>(((h >> 8) & 127) + 64)};
}

// Overlapping faces at several depths and slants, one with reversed winding,
// one crossing the near plane, and a few tiny ones: every code path at once.
TestScene overlapScene(const Camera& camera, int margin) {
    TestScene s;
    s.camera = camera;
    s.view = viewOf(camera, margin);
    s.photo = makePhoto(camera.width, camera.height, texture);
    const double w = s.view.frame.width, h = s.view.frame.height;
    // A slanted back wall (depth 20 at the left, 30 at the right), beyond every corner.
    const glm::vec3 tl = atPixel(s.view, -5, -5, 20), tr = atPixel(s.view, w + 5, -5, 30);
    const glm::vec3 br = atPixel(s.view, w + 5, h + 5, 30), bl = atPixel(s.view, -5, h + 5, 20);
    addTriangle(s.mesh, tl, tr, br);
    addTriangle(s.mesh, tl, br, bl);
    addTriangle(s.mesh, atPixel(s.view, 10, 8, 8), atPixel(s.view, 50, 12, 12), atPixel(s.view, 22, 45, 9));
    addTriangle(s.mesh, atPixel(s.view, 30.3, 5.7, 6), atPixel(s.view, 18.9, 30.2, 7), atPixel(s.view, 60.1, 33.3, 5));
    addTriangle(s.mesh, atPixel(s.view, 40, 20, 3), atPixel(s.view, 70, 40, 14), atPixel(s.view, 45, 50, 3.5));
    // Crosses the near plane: one corner behind the camera.
    addTriangle(s.mesh, atPixel(s.view, 5, 40, 4), glm::vec3(0.5f, 1.0f, -1.0f), atPixel(s.view, 25, 55, 4));
    addTiny(s.mesh, s.view, 12.6, 20.6, 5);   // in front of everything
    addTiny(s.mesh, s.view, 33.6, 40.6, 50);  // behind the wall
    addTiny(s.mesh, s.view, 3.6, 3.6, 2);     // near the corner
    return s;
}

struct Rasterized {
    VisibilityBuffer buffer;
    std::vector<FaceRaster> faces;
};

Rasterized rasterize(const TestScene& s) {
    Rasterized r;
    r.buffer = rasterizeCpu(s.mesh, s.view, &r.faces);
    return r;
}

// The statistics on the GPU from a CPU-rasterized buffer, uploaded band by band
// into one keys buffer as the rasterizer would leave it.
// `host_gradient`: hand beginPhoto the CPU Sobel instead of running the shader.
// `with_gmi` false: statistics made without the gradient integral.
std::vector<FaceViewStats> gpuStats(vk::Context& ctx, const TestScene& s, const Rasterized& r, int band_rows,
                                    uint32_t photo_index = 0, bool host_gradient = false, bool with_gmi = true) {
    const IdealFrame& f = s.view.frame;
    std::vector<shader::GpuCameraVertex> vertices(s.mesh.positions.size());
    for (size_t i = 0; i < vertices.size(); ++i) {
        const glm::vec3 c = shader::toCameraSpace(glm::vec3(s.mesh.positions[i]), s.view.rotation_rows[0],
                                                  s.view.rotation_rows[1], s.view.rotation_rows[2], s.view.translation);
        vertices[i] = {};
        vertices[i].camera = glm::vec4(c, c.z >= kNear ? 1.0f / c.z : 0.0f);
    }
    std::vector<shader::GpuFaceRaster> faces(r.faces.size());
    for (size_t i = 0; i < faces.size(); ++i) {
        faces[i] = {};
        faces[i].projected_area = r.faces[i].projected_area;
        faces[i].flags = (r.faces[i].in_front ? shader::kFaceInFront : 0u) |
                         (r.faces[i].back_facing ? shader::kFaceBackFacing : 0u);
    }
    vk::Buffer vb(ctx, vertices.size() * sizeof(vertices[0]), kStorage, vk::MemoryKind::DeviceLocal, "test vertices");
    vk::Buffer ib(ctx, s.mesh.indices.size() * 4, kStorage, vk::MemoryKind::DeviceLocal, "test indices");
    vk::Buffer fb(ctx, faces.size() * sizeof(faces[0]), kStorage, vk::MemoryKind::DeviceLocal, "test faces");
    const size_t row_keys = static_cast<size_t>(f.width);
    vk::Buffer kb(ctx, row_keys * band_rows * 8, kStorage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT,
                  vk::MemoryKind::DeviceLocal, "test keys");
    vk::uploadSpan<shader::GpuCameraVertex>(ctx, vb, vertices);
    vk::uploadSpan<uint32_t>(ctx, ib, s.mesh.indices);
    vk::uploadSpan<shader::GpuFaceRaster>(ctx, fb, faces);

    GpuFaceStats stats(ctx, s.mesh.faceCount(), with_gmi);
    const std::vector<float> gradient = host_gradient ? photoGradientCpu(s.photo) : std::vector<float>();
    stats.beginPhoto(s.photo, s.camera, nullptr, gradient);
    for (int y0 = 0; y0 < f.height; y0 += band_rows) {
        const int rows = std::min(band_rows, f.height - y0);
        vk::upload(ctx, kb, &r.buffer.keys[y0 * row_keys], rows * row_keys * 8);
        stats.accumulateBand(GpuFaceStats::BandBuffers{&kb, &vb, &ib, &fb}, s.view, RasterBand{y0, rows});
    }
    return stats.finishPhoto(photo_index, r.faces);
}

// `band_rows`: the band height the GPU side used (its GMI surface test sees
// one band at a time), 0 = one band.
std::vector<FaceViewStats> cpuStats(const TestScene& s, const Rasterized& r, uint32_t photo_index = 0,
                                    int band_rows = 0) {
    return faceStatsCpu(s.mesh, s.view, r.buffer, r.faces, s.photo, s.camera, photo_index, band_rows);
}

using test::expectSameStats;  // support/stats_compare.h

std::optional<FaceViewStats> find(const std::vector<FaceViewStats>& stats, uint32_t face) {
    for (const FaceViewStats& s : stats)
        if (s.face == face) return s;
    return std::nullopt;
}

template <class F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

// ---- Host pieces.

TEST(FaceStatsHost, PacksPhotosAndRounds16BitSamples) {
    Photo p;
    p.width = 2;
    p.height = 1;
    p.bits = 16;
    p.rgba16 = {0, 128, 129, 65535, 257, 385, 386, 32767};
    const std::vector<uint32_t> t = packPhotoRgba8(p);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0], 0xFF010000u);  // 0 -> 0, 128 -> 0, 129 -> 1, 65535 -> 255
    EXPECT_EQ(t[1], 0x7F020101u);  // 257 -> 1, 385 -> 1, 386 -> 2, 32767 -> 127 (127.498)
    p.rgba16.pop_back();
    EXPECT_NE(errorOf([&] { packPhotoRgba8(p); }).find("expected 8 16-bit samples for a 2x1 RGBA photo, got 7"),
              std::string::npos);
}

TEST(FaceStatsHost, CompactionConvertsFixedPointAndKeepsOnlyFacesSeen) {
    const double one = shader::kFixedScale;
    FaceStatsSums sums(4);
    // Face 0: 4 pixels. Face 1: nothing. Face 2: a sub-pixel sample. Face 3: the
    // flag set, but it has pixels (a later band): not sub-pixel.
    sums.visible = {4, 0, 0, 2};
    sums.subpixel = {0, 0, 1, 1};
    sums.gmi = {static_cast<uint64_t>(3 * one), 0, static_cast<uint64_t>(0.25 * one), 0};
    sums.cos = {static_cast<uint64_t>(2 * one), 0, static_cast<uint64_t>(0.5 * one), static_cast<uint64_t>(one)};
    sums.r = {static_cast<uint64_t>(one), 0, static_cast<uint64_t>(0.75 * one), 0};
    std::vector<FaceRaster> faces(4);
    faces[0].projected_area = 8;
    faces[0].back_facing = true;
    faces[2].projected_area = 0.1f;
    faces[3].projected_area = 0;
    const std::vector<FaceViewStats> s = compactFaceStats(sums, faces, 9);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s[0].face, 0u);
    EXPECT_EQ(s[0].photo, 9u);
    EXPECT_EQ(s[0].visible_pixels, 4u);
    EXPECT_EQ(s[0].visible_fraction, 0.5f);
    EXPECT_EQ(s[0].gmi, 3.0);
    EXPECT_EQ(s[0].mean_cos, 0.5f);
    EXPECT_EQ(s[0].mean_colour, glm::vec3(0.25f, 0, 0));
    EXPECT_TRUE(s[0].back_facing);
    EXPECT_FALSE(s[0].subpixel);
    EXPECT_EQ(s[1].face, 2u);
    EXPECT_TRUE(s[1].subpixel);
    EXPECT_EQ(s[1].visible_pixels, 0u);
    EXPECT_EQ(s[1].visible_fraction, 1.0f);  // one sample against 0.1 px
    EXPECT_EQ(s[1].mean_cos, 0.5f);
    EXPECT_EQ(s[1].mean_colour.x, 0.75f);
    EXPECT_EQ(s[2].face, 3u);
    EXPECT_FALSE(s[2].subpixel);
    EXPECT_EQ(s[2].visible_fraction, 1.0f);  // no projected area recorded
    EXPECT_NE(errorOf([&] { compactFaceStats(sums, std::vector<FaceRaster>(3), 0); })
                  .find("expected the FaceRaster of each of the 4 faces, got 3"),
              std::string::npos);
}

// A vertical step from black to white between columns 4 and 5: the two columns
// beside it respond with half the contrast (Sobel / 8), all others with 0,
// including the clamped border.
TEST(FaceStatsHost, SobelOfAStepEdge) {
    const Photo p = makePhoto(10, 4, [](int x, int) { return x < 5 ? Rgb{0, 0, 0} : Rgb{255, 255, 255}; });
    const std::vector<float> g = photoGradientCpu(p);
    const float white = shader::luminance8(0xFFFFFFFFu);
    EXPECT_NEAR(white, 1.0f, 1e-6f);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 10; ++x)
            EXPECT_EQ(g[y * 10 + x], (x == 4 || x == 5) ? 0.5f * white : 0.0f) << x << ", " << y;
}

// The sliding-row Sobel against the definition evaluated tap by tap with
// clamped coordinates, exactly: odd sizes, one-pixel-wide and -high photos,
// and a 16-bit photo (reduced to 8 bits first).
TEST(FaceStatsHost, SobelMatchesItsDefinitionExactly) {
    auto definition = [](const Photo& p) {
        const std::vector<uint32_t> t = packPhotoRgba8(p);
        std::vector<float> out(t.size());
        auto lum = [&](int x, int y) {
            return shader::luminance8(t[size_t(std::clamp(y, 0, p.height - 1)) * size_t(p.width) +
                                        size_t(std::clamp(x, 0, p.width - 1))]);
        };
        for (int y = 0; y < p.height; ++y)
            for (int x = 0; x < p.width; ++x)
                out[size_t(y) * size_t(p.width) + size_t(x)] = shader::sobelMagnitude(
                    glm::vec3(lum(x - 1, y - 1), lum(x, y - 1), lum(x + 1, y - 1)),
                    glm::vec3(lum(x - 1, y), lum(x, y), lum(x + 1, y)),
                    glm::vec3(lum(x - 1, y + 1), lum(x, y + 1), lum(x + 1, y + 1)));
        return out;
    };
    for (const auto& [w, h] : {std::pair{37, 23}, std::pair{1, 9}, std::pair{11, 1}, std::pair{1, 1}}) {
        const Photo p = makePhoto(w, h, texture);
        EXPECT_EQ(photoGradientCpu(p), definition(p)) << w << "x" << h;
    }
    Photo wide = makePhoto(19, 7, texture);
    wide.bits = 16;
    for (uint8_t v : wide.rgba8) wide.rgba16.push_back(uint16_t(v * 257 + (v & 3)));
    wide.rgba8.clear();
    EXPECT_EQ(photoGradientCpu(wide), definition(wide));
    // Reusing an output of another size.
    std::vector<float> reused(5, -1.0f);
    photoGradientCpu(makePhoto(37, 23, texture), reused);
    EXPECT_EQ(reused, definition(makePhoto(37, 23, texture)));
}

// ---- The GPU.

class FaceStats : public test::VulkanTest {};

TEST_F(FaceStats, GradientShaderMatchesCpuSobel) {
    const Photo p = makePhoto(37, 23, texture);  // odd sizes: partial 8 x 8 tiles
    const std::vector<uint32_t> texels = packPhotoRgba8(p);
    vk::ComputePipeline pipeline(ctx(), "photo_gradient", photo_gradient_spv, 2, sizeof(shader::PhotoGradientPush));
    vk::Buffer in(ctx(), texels.size() * 4, kStorage, vk::MemoryKind::DeviceLocal, "photo");
    vk::Buffer out(ctx(), texels.size() * 4, kStorage, vk::MemoryKind::DeviceLocal, "gradient");
    vk::uploadSpan<uint32_t>(ctx(), in, texels);
    vk::DescriptorSet set(ctx(), pipeline);
    set.bindBuffer(shader::kGradientBindingPhoto, in);
    set.bindBuffer(shader::kGradientBindingGradient, out);
    const shader::PhotoGradientPush push{37, 23, 0, 0};
    ctx().submitAndWait([&](VkCommandBuffer cmd) {
        pipeline.bind(cmd, set);
        pipeline.push(cmd, push);
        pipeline.dispatch(cmd, vk::groupCount(37, shader::kGradientGroupSide),
                          vk::groupCount(23, shader::kGradientGroupSide));
    });
    const std::vector<float> gpu = vk::downloadVector<float>(ctx(), out, texels.size());
    const std::vector<float> cpu = photoGradientCpu(p);
    float largest = 0;
    for (size_t i = 0; i < cpu.size(); ++i) {
        ASSERT_NEAR(gpu[i], cpu[i], 1e-6f) << "pixel " << i % 37 << ", " << i / 37;
        largest = std::max(largest, cpu[i]);
    }
    EXPECT_GT(largest, 0.1f);  // the texture has edges
}

TEST_F(FaceStats, GpuMatchesCpuReference) {
    const TestScene s = overlapScene(pinhole(80, 60, 60), 0);
    const Rasterized r = rasterize(s);
    const std::vector<FaceViewStats> cpu = cpuStats(s, r, 3);
    ASSERT_GE(cpu.size(), 6u);
    expectSameStats(gpuStats(ctx(), s, r, s.view.frame.height, 3), cpu);
    // With the gradient computed on the host (what a CPU device does), too.
    expectSameStats(gpuStats(ctx(), s, r, s.view.frame.height, 3, true), cpu);
    for (const uint32_t tiny : {6u, 8u}) {  // in front of everything
        const std::optional<FaceViewStats> f = find(cpu, tiny);
        ASSERT_TRUE(f.has_value()) << tiny;
        EXPECT_TRUE(f->subpixel) << tiny;
    }
    EXPECT_FALSE(find(cpu, 7).has_value());  // the tiny face behind the wall
}

// Without GMI (the specialised shaders, no gradient image): the same counts,
// cosines and colours, band by band too, and a gradient integral of 0; a
// gradient image handed in anyway is refused.
TEST_F(FaceStats, WithoutGmiTheOtherStatisticsStayTheSame) {
    const TestScene s = overlapScene(pinhole(80, 60, 60), 0);
    const Rasterized r = rasterize(s);
    std::vector<FaceViewStats> cpu = cpuStats(s, r, 3);
    bool some_gmi = false;
    for (FaceViewStats& f : cpu) {
        some_gmi = some_gmi || f.gmi > 0.0;
        f.gmi = 0.0;
    }
    ASSERT_TRUE(some_gmi);  // else the comparison below would prove nothing about the gradient
    expectSameStats(gpuStats(ctx(), s, r, s.view.frame.height, 3, false, false), cpu);
    std::vector<FaceViewStats> banded_cpu = cpuStats(s, r, 3, 7);
    for (FaceViewStats& f : banded_cpu) f.gmi = 0.0;
    expectSameStats(gpuStats(ctx(), s, r, 7, 3, false, false), banded_cpu);
    EXPECT_NE(errorOf([&] { gpuStats(ctx(), s, r, s.view.frame.height, 3, true, false); })
                  .find("a gradient image was given to statistics made without GMI"),
              std::string::npos);
}

// A distorted camera whose ideal frame is larger than the photo: pixels whose
// distorted centre falls outside are not counted, on both sides alike.
TEST_F(FaceStats, GpuMatchesCpuReferenceWithDistortionAndALargerFrame) {
    Camera camera = pinhole(80, 60, 60);
    camera.model = CameraModel::OpenCV;
    camera.params = {60, 62, 40.5, 29.5, -0.18, 0.04, 2e-3, -1e-3};
    const TestScene s = overlapScene(camera, 6);
    const Rasterized r = rasterize(s);
    const std::vector<FaceViewStats> cpu = cpuStats(s, r);
    uint64_t counted = 0;
    for (const FaceViewStats& f : cpu) counted += f.visible_pixels;
    uint64_t covered = 0;
    for (uint64_t k : r.buffer.keys) covered += k != VisibilityBuffer::kEmptyKey;
    EXPECT_LT(counted, covered);                            // the margin is excluded ...
    EXPECT_GT(counted, uint64_t{80 * 60} * 9 / 10);         // ... not the photo
    expectSameStats(gpuStats(ctx(), s, r, s.view.frame.height), cpu);
}

TEST_F(FaceStats, BandsGiveTheSameStatsAsOneBand) {
    const TestScene s = overlapScene(pinhole(80, 60, 60), 0);
    const Rasterized r = rasterize(s);
    const std::vector<FaceViewStats> whole = gpuStats(ctx(), s, r, s.view.frame.height);
    for (const int rows : {7, 1}) {
        SCOPED_TRACE(cat("bands of ", rows, " rows"));
        const std::vector<FaceViewStats> banded = gpuStats(ctx(), s, r, rows);
        ASSERT_EQ(banded.size(), whole.size());
        for (size_t i = 0; i < whole.size(); ++i) {  // fixed-point sums: bit for bit
            EXPECT_EQ(banded[i].face, whole[i].face);
            EXPECT_EQ(banded[i].visible_pixels, whole[i].visible_pixels);
            EXPECT_EQ(banded[i].subpixel, whole[i].subpixel);
            EXPECT_EQ(banded[i].mean_cos, whole[i].mean_cos);
            EXPECT_EQ(banded[i].mean_colour, whole[i].mean_colour);
        }
        // GMI's surface test sees one band at a time (face_stats_shared.h
        // sameSurface): the same as the CPU reference told the band height.
        expectSameStats(banded, cpuStats(s, r, 0, rows));
    }
}

// f = 64 and an integer principal point make pixel -> photo mapping exact
// (u = x + 0.5), so the bilinear sample is the texel itself.
constexpr int kW = 64, kH = 48;
constexpr double kF = 64;
// The rectangle of pixel positions [10.25, 40.75] x [8.25, 30.75]: pixel
// centres of columns 10..40 and rows 8..30.
constexpr double kX0 = 10.25, kY0 = 8.25, kX1 = 40.75, kY1 = 30.75;
constexpr int kCols = 31, kRows = 23;

TestScene quadScene(const std::function<Rgb(int, int)>& colour) {
    TestScene s;
    s.camera = pinhole(kW, kH, kF);
    s.view = viewOf(s.camera, 0);
    s.photo = makePhoto(kW, kH, colour);
    addRect(s.mesh, s.view, kX0, kY0, kX1, kY1, 4);
    return s;
}

TEST_F(FaceStats, FrontoParallelQuadInAConstantPhoto) {
    const TestScene s = quadScene([](int, int) { return Rgb{51, 102, 204}; });
    const Rasterized r = rasterize(s);
    const std::vector<FaceViewStats> stats = gpuStats(ctx(), s, r, kH);
    ASSERT_EQ(stats.size(), 2u);
    EXPECT_EQ(stats[0].visible_pixels + stats[1].visible_pixels, uint32_t{kCols * kRows});
    double cos_sum = 0, expected_cos = 0;
    for (const FaceViewStats& f : stats) {
        EXPECT_FALSE(f.subpixel);
        EXPECT_EQ(f.gmi, 0.0);
        EXPECT_NEAR(f.mean_colour.x, 0.2f, 1e-6f);
        EXPECT_NEAR(f.mean_colour.y, 0.4f, 1e-6f);
        EXPECT_NEAR(f.mean_colour.z, 0.8f, 1e-6f);
        EXPECT_GT(f.visible_fraction, 0.95f);
        EXPECT_LE(f.visible_fraction, 1.0f);
        EXPECT_GT(f.mean_cos, 0.9f);  // the quad is near the optical axis
        EXPECT_LT(f.mean_cos, 1.0f);
        cos_sum += double{f.mean_cos} * f.visible_pixels;
    }
    // cos of a fronto-parallel face along the ray through pixel (x, y).
    for (int y = 8; y <= 30; ++y)
        for (int x = 10; x <= 40; ++x) {
            const double nx = (x + 0.5 - kW / 2) / kF, ny = (y + 0.5 - kH / 2) / kF;
            expected_cos += 1.0 / std::sqrt(1 + nx * nx + ny * ny);
        }
    EXPECT_NEAR(cos_sum / (kCols * kRows), expected_cos / (kCols * kRows), 1e-6);
    expectSameStats(stats, cpuStats(s, r));
}

// Black left of column 26, white from it on: the gradient is Sobel/8 of a unit
// step = 0.5 on each of columns 25 and 26, so over the 23 rows the quad spans
// gmi = 23 px of edge x (2 x 0.5) x contrast.
TEST_F(FaceStats, StepEdgeGivesEdgeLengthTimesSobelResponse) {
    constexpr int kEdge = 26;
    const TestScene s = quadScene([](int x, int) { return x < kEdge ? Rgb{0, 0, 0} : Rgb{255, 255, 255}; });
    const Rasterized r = rasterize(s);
    const std::vector<FaceViewStats> stats = gpuStats(ctx(), s, r, kH);
    ASSERT_EQ(stats.size(), 2u);
    const double contrast = shader::luminance8(0xFFFFFFFFu);
    // The quad's top and bottom rows border empty pixels (its silhouette):
    // their gradient is not counted (sameSurface), the other rows' is.
    const double expected_gmi = (kRows - 2) * (2 * 0.5) * contrast;
    EXPECT_NEAR(stats[0].gmi + stats[1].gmi, expected_gmi, 1e-6);
    // Columns 26..40 of 10..40 are white.
    double red = 0;
    for (const FaceViewStats& f : stats) red += double{f.mean_colour.x} * f.visible_pixels;
    EXPECT_NEAR(red / (kCols * kRows), 15.0 / kCols, 1e-6);
    expectSameStats(stats, cpuStats(s, r));
}

// An undistorted camera with an ideal frame 5 px larger on each side and a wall
// over all of it: exactly the photo's pixels count.
// Masks (scene/mask.h) zero the photo's alpha: those pixels count for
// nothing, in the GPU pass and the CPU reference alike.
TEST_F(FaceStats, MaskedPixelsAreNotCounted) {
    TestScene s = quadScene([](int, int) { return Rgb{51, 102, 204}; });
    const Rasterized r = rasterize(s);
    const std::vector<FaceViewStats> unmasked = gpuStats(ctx(), s, r, kH);
    uint32_t before = 0;
    for (const FaceViewStats& f : unmasked) before += f.visible_pixels;
    ASSERT_EQ(before, uint32_t{kCols * kRows});
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < 20; ++x) s.photo.rgba8[4 * (static_cast<size_t>(y) * kW + x) + 3] = 0;  // columns 0..19
    const std::vector<FaceViewStats> masked = gpuStats(ctx(), s, r, kH);
    uint32_t after = 0;
    for (const FaceViewStats& f : masked) after += f.visible_pixels;
    EXPECT_EQ(after, uint32_t{(kCols - 10) * kRows});  // columns 10..19 of the quad's 10..40 are masked
    expectSameStats(masked, cpuStats(s, r));
}

TEST_F(FaceStats, PixelsOutsideThePhotoAreNotCounted) {
    TestScene s;
    s.camera = pinhole(kW, kH, kF);
    s.view = viewOf(s.camera, 5);
    s.photo = makePhoto(kW, kH, texture);
    addRect(s.mesh, s.view, -1, -1, kW + 11, kH + 11, 10);
    const Rasterized r = rasterize(s);
    const std::vector<FaceViewStats> stats = gpuStats(ctx(), s, r, 9);
    ASSERT_EQ(stats.size(), 2u);
    EXPECT_EQ(stats[0].visible_pixels + stats[1].visible_pixels, uint32_t{kW * kH});
    expectSameStats(stats, cpuStats(s, r, 0, 9));
}

// A wall at depth 10 over the left part of the frame and sub-pixel faces: in
// front (visible), behind (hidden), behind within / beyond the tolerance of
// 2 footprints = 2/64 relative, and over the empty part (visible).
TEST_F(FaceStats, SubpixelFacesPassTheCentroidDepthTest) {
    TestScene s;
    s.camera = pinhole(kW, kH, kF);
    s.view = viewOf(s.camera, 0);
    s.photo = makePhoto(kW, kH, [](int x, int) { return Rgb{static_cast<uint8_t>(4 * x), 0, 0}; });
    addRect(s.mesh, s.view, 0, 0, 50, kH, 10);                 // faces 0, 1
    addTiny(s.mesh, s.view, 20.6, 20.6, 5);                    // 2: in front
    addTiny(s.mesh, s.view, 30.6, 20.6, 15);                   // 3: behind
    addTiny(s.mesh, s.view, 40.6, 20.6, 10 * (1 + 1.0 / 64));  // 4: behind, within the tolerance
    addTiny(s.mesh, s.view, 40.6, 30.6, 10 * (1 + 3.0 / 64));  // 5: behind, beyond it
    addTiny(s.mesh, s.view, 55.6, 10.6, 30);                   // 6: nothing under it
    // 7: hidden just behind the wall, within the depth tolerance, but 8 px
    // large (kSubpixelMaxArea): a face that size that wins no pixel is hidden.
    addTiny(s.mesh, s.view, 10.6, 30.6, 10 * (1 + 1.0 / 64), 4.0);
    const Rasterized r = rasterize(s);
    for (uint32_t f = 2; f < 8; ++f) ASSERT_TRUE(r.faces[f].in_front) << f;
    EXPECT_GT(r.faces[7].projected_area, kSubpixelMaxArea);
    for (const int rows : {kH, 21, 5}) {  // 21: the band edge right below row 20
        SCOPED_TRACE(cat("bands of ", rows, " rows"));
        const std::vector<FaceViewStats> stats = gpuStats(ctx(), s, r, rows);
        expectSameStats(stats, cpuStats(s, r, 0, rows));
        std::vector<uint32_t> seen;
        for (const FaceViewStats& f : stats) seen.push_back(f.face);
        EXPECT_EQ(seen, (std::vector<uint32_t>{0, 1, 2, 4, 6}));
        const std::optional<FaceViewStats> tiny = find(stats, 2);
        ASSERT_TRUE(tiny.has_value());
        EXPECT_TRUE(tiny->subpixel);
        EXPECT_EQ(tiny->visible_pixels, 0u);
        EXPECT_EQ(tiny->visible_fraction, 1.0f);
        const double nx = (20.65 - kW / 2) / kF, ny = (20.65 - kH / 2) / kF;  // the ray to the centroid
        EXPECT_NEAR(tiny->mean_cos, 1 / std::sqrt(1 + nx * nx + ny * ny), 1e-5);
        // Red = 4 x at texel x, sampled bilinearly at the centroid (20.65, 20.65).
        EXPECT_NEAR(tiny->mean_colour.x, 4 * (20.65 - 0.5) / 255, 1e-4);
        const std::optional<FaceViewStats> wall = find(stats, 0);
        ASSERT_TRUE(wall.has_value());
        EXPECT_FALSE(wall->subpixel);
        EXPECT_GT(wall->visible_pixels, 0u);
    }
}

TEST_F(FaceStats, MatchesTheGpuRasterizerEndToEnd) {
    const TestScene s = overlapScene(pinhole(80, 60, 60), 0);
    const Rasterized r = rasterize(s);
    GpuRasterizer raster(ctx(), s.mesh);
    raster.setMaxBandBytes(uint64_t{80} * 8 * 16);  // 16-row bands
    const std::vector<RasterBand> bands = raster.bands(s.view.frame);
    ASSERT_GT(bands.size(), 1u);
    GpuFaceStats stats(ctx(), s.mesh.faceCount());
    stats.beginPhoto(s.photo, s.camera);
    for (const RasterBand& band : bands) {
        raster.rasterizeBand(s.view, band);
        stats.accumulateBand(raster, s.view, band);
    }
    expectSameStats(stats.finishPhoto(0, r.faces), cpuStats(s, r, 0, bands[0].height));
}

TEST_F(FaceStats, RejectsBadInput) {
    const TestScene s = quadScene([](int, int) { return Rgb{1, 2, 3}; });
    const Rasterized r = rasterize(s);
    GpuFaceStats stats(ctx(), s.mesh.faceCount());
    vk::Buffer keys(ctx(), kW * kH * 8, kStorage, vk::MemoryKind::DeviceLocal, "keys");
    const GpuFaceStats::BandBuffers buffers{&keys, &keys, &keys, &keys};
    EXPECT_NE(errorOf([&] { stats.accumulateBand(buffers, s.view, RasterBand{0, kH}); })
                  .find("accumulateBand called without beginPhoto"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { stats.finishPhoto(0, r.faces); }).find("finishPhoto called without beginPhoto"),
              std::string::npos);
    const Photo small = makePhoto(10, 10, texture);
    EXPECT_NE(errorOf([&] { stats.beginPhoto(small, s.camera); }).find("the photo is 10x10 but camera 1 expects 64x48"),
              std::string::npos);
    const std::vector<float> short_gradient(10);
    EXPECT_NE(errorOf([&] { stats.beginPhoto(s.photo, s.camera, nullptr, short_gradient); })
                  .find("expected a gradient image of 64x48 values, got 10"),
              std::string::npos);
    stats.beginPhoto(s.photo, s.camera);
    EXPECT_NE(errorOf([&] { stats.accumulateBand(buffers, s.view, RasterBand{40, 10}); })
                  .find("rows inside the 64x48 ideal frame, got rows 40 .. 49"),
              std::string::npos);
    const GpuFaceStats::BandBuffers null_keys{nullptr, &keys, &keys, &keys};
    EXPECT_NE(errorOf([&] { stats.accumulateBand(null_keys, s.view, RasterBand{0, 8}); }).find("got a null one"),
              std::string::npos);
    vk::Buffer short_keys(ctx(), kW * 8, kStorage, vk::MemoryKind::DeviceLocal, "short keys");
    const GpuFaceStats::BandBuffers too_short{&short_keys, &keys, &keys, &keys};
    EXPECT_NE(errorOf([&] { stats.accumulateBand(too_short, s.view, RasterBand{0, 2}); })
                  .find("the band keys buffer holds 512 bytes, expected at least 1024"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { stats.finishPhoto(0, std::vector<FaceRaster>(5)); })
                  .find("FaceRaster of each of the 2 faces, got 5"),
              std::string::npos);

    // A photo that needs more than one storage-buffer binding can hold: refused
    // before any pixel is read (this one has none).
    const VkDeviceSize range = ctx().limits().maxStorageBufferRange;
    Photo huge;
    huge.width = 65536;
    huge.height = static_cast<int>(std::min<VkDeviceSize>(range / (4 * 65536) + 1, 65536));
    if (VkDeviceSize{4} * huge.width * huge.height <= range) GTEST_SKIP() << "device binds 16 GiB";
    Camera camera = pinhole(huge.width, huge.height, 1000);
    const std::string e = errorOf([&] { stats.beginPhoto(huge, camera); });
    EXPECT_NE(e.find(cat("a 65536x", huge.height, " photo needs")), std::string::npos) << e;
    EXPECT_NE(e.find(cat("maxStorageBufferRange of ", range, " bytes")), std::string::npos) << e;
}

}  // namespace
}  // namespace vktex
