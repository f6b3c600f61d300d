// renderModel and compareWithPhoto (virtual rephotography) on hand-built
// textured quads: exact page colours where bilinear sampling cannot blend,
// background and coverage elsewhere, GPU and CPU rasterizers giving the same
// image, distortion applied exactly (each pixel against its analytic mapping),
// and the comparison statistics on known differences.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "render/model_render.h"
#include "support/raster_scenes.h"
#include "support/vk_test.h"

namespace vktex {
namespace {

// A georeferenced-like origin: the renderer must cancel it in double.
const glm::dvec3 kOrigin{512000.0, 5400000.0, 300.0};
const glm::u8vec3 kBackground{7, 8, 9};
constexpr double kQuadDepth = 4.0;
constexpr int kPageSide = 4;  // texels; quadrants of 2x2 texels

// Camera at world kOrigin looking along +Z: camera space = model positions.
Pose poseAtOrigin() {
    Pose pose;
    pose.translation = -kOrigin;
    return pose;
}

// Appends a quad with corners tl, tr, bl, br (camera space), UVs spanning the
// whole page, as triangles (tl, bl, br) and (tl, br, tr) in a new primitive.
void addQuad(TexturedModel& model, const std::array<glm::dvec3, 4>& corners, uint32_t page) {
    const auto first = static_cast<uint32_t>(model.positions.size());
    const glm::vec2 uvs[4] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
    for (int i = 0; i < 4; ++i) {
        model.positions.emplace_back(corners[static_cast<size_t>(i)]);
        model.normals.emplace_back(0.0f, 0.0f, -1.0f);
        model.uvs.push_back(uvs[i]);
    }
    model.primitives.push_back({page, {first, first + 2, first + 3, first, first + 3, first + 1}});
}

std::array<glm::dvec3, 4> pixelQuad(const Camera& camera, test::PixelRect r) {
    return {test::pointAtPixel(camera, {r.x0, r.y0}, kQuadDepth), test::pointAtPixel(camera, {r.x1, r.y0}, kQuadDepth),
            test::pointAtPixel(camera, {r.x0, r.y1}, kQuadDepth), test::pointAtPixel(camera, {r.x1, r.y1}, kQuadDepth)};
}

RgbImage pageOf(int width, int height, glm::u8vec3 (*colour)(int x, int y)) {
    RgbImage page;
    page.width = width;
    page.height = height;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const glm::u8vec3 c = colour(x, y);
            page.rgb.insert(page.rgb.end(), {c.x, c.y, c.z});
        }
    return page;
}

const glm::u8vec3 kQuadrantColours[4] = {{200, 10, 20}, {30, 180, 40}, {50, 60, 170}, {250, 240, 5}};
glm::u8vec3 quadrantTexel(int x, int y) { return kQuadrantColours[(y >= kPageSide / 2) * 2 + (x >= kPageSide / 2)]; }
// Every texel different, so any error in the sample position shows.
glm::u8vec3 gradientTexel(int x, int y) {
    return {static_cast<uint8_t>(10 + 60 * x + 7 * y), static_cast<uint8_t>(230 - 50 * y - 9 * x),
            static_cast<uint8_t>(40 + 31 * ((x * 3 + y * 5) % 7))};
}

glm::u8vec3 pixelAt(const RenderedView& v, int x, int y) {
    const size_t i = 3 * (static_cast<size_t>(y) * static_cast<size_t>(v.width) + static_cast<size_t>(x));
    return {v.rgb[i], v.rgb[i + 1], v.rgb[i + 2]};
}
bool coveredAt(const RenderedView& v, int x, int y) {
    return v.covered[static_cast<size_t>(y) * static_cast<size_t>(v.width) + static_cast<size_t>(x)] != 0;
}
std::string str(glm::u8vec3 c) { return cat("(", int(c.x), ", ", int(c.y), ", ", int(c.z), ")"); }

// The quadrant quad spans pixels [16, 48) x [8, 40); a second primitive with a
// 1x1 page spans [52, 60) x [4, 12).
const test::PixelRect kQuadRect{16, 8, 48, 40};
const test::PixelRect kSolidRect{52, 4, 60, 12};
const glm::u8vec3 kSolidColour{90, 100, 110};

TexturedModel quadrantModel(const Camera& camera) {
    TexturedModel model;
    model.origin = kOrigin;
    model.pages.push_back(pageOf(kPageSide, kPageSide, quadrantTexel));
    model.pages.push_back(pageOf(1, 1, [](int, int) { return kSolidColour; }));
    addQuad(model, pixelQuad(camera, kQuadRect), 0);
    addQuad(model, pixelQuad(camera, kSolidRect), 1);
    return model;
}

// A surface tilted in depth (z = 4 + X / 2), so perspective matters, made of a
// grid of kTiltCells^2 quads (two triangles each) with UVs affine over the
// whole surface, so the analytic mapping holds across every edge; vertices
// exactly representable in float. The many edges, most far from the principal
// point where distortion is strong, put photo pixels whose nearest ideal pixel
// belongs to the neighbour face on every seam.
constexpr double kTiltLeft = -1.25, kTiltRight = 1.25, kTiltTop = -0.75, kTiltBottom = 1.25, kTiltSlope = 0.5;
constexpr int kTiltCells = 4;
TexturedModel tiltedModel() {
    TexturedModel model;
    model.origin = kOrigin;
    model.pages.push_back(pageOf(kPageSide, kPageSide, gradientTexel));
    constexpr int n = kTiltCells + 1;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double u = double(i) / kTiltCells, v = double(j) / kTiltCells;
            const double x = kTiltLeft + u * (kTiltRight - kTiltLeft), y = kTiltTop + v * (kTiltBottom - kTiltTop);
            model.positions.emplace_back(x, y, kQuadDepth + kTiltSlope * x);
            model.normals.emplace_back(0.0f, 0.0f, -1.0f);
            model.uvs.emplace_back(u, v);
        }
    TexturedModel::Primitive prim;
    for (uint32_t j = 0; j < kTiltCells; ++j)
        for (uint32_t i = 0; i < kTiltCells; ++i) {
            const uint32_t tl = j * n + i, tr = tl + 1, bl = tl + n, br = bl + 1;
            prim.indices.insert(prim.indices.end(), {tl, bl, br, tl, br, tr});
        }
    model.primitives.push_back(prim);
    return model;
}

Camera opencvCamera() {
    Camera c;
    c.id = 3;
    c.model = CameraModel::OpenCV;
    c.width = 64;
    c.height = 48;
    // Strong barrel distortion (about 4 px at the corners), all terms distinct.
    c.params = {50.0, 52.0, 31.7, 24.2, -0.3, 0.08, 0.002, -0.001};
    return c;
}

// Independent bilinear reference: texel centres at half-integers, clamp to edge.
glm::u8vec3 referenceSample(const RgbImage& page, glm::dvec2 uv) {
    const double sx = uv.x * page.width - 0.5, sy = uv.y * page.height - 0.5;
    const double x0 = std::floor(sx), y0 = std::floor(sy);
    const double ax = sx - x0, ay = sy - y0;
    const auto texel = [&](double x, double y, int ch) {
        const int xi = static_cast<int>(std::min(std::max(x, 0.0), page.width - 1.0));
        const int yi = static_cast<int>(std::min(std::max(y, 0.0), page.height - 1.0));
        return double(page.rgb[static_cast<size_t>(3 * (yi * page.width + xi) + ch)]);
    };
    glm::u8vec3 out;
    for (int ch = 0; ch < 3; ++ch) {
        const double v = (1 - ay) * ((1 - ax) * texel(x0, y0, ch) + ax * texel(x0 + 1, y0, ch)) +
                         ay * ((1 - ax) * texel(x0, y0 + 1, ch) + ax * texel(x0 + 1, y0 + 1, ch));
        out[ch] = static_cast<uint8_t>(std::lround(v));
    }
    return out;
}

// Where the ray of ideal normalized point `n` meets the tilted quad's plane, in
// the quad's (X, Y).
glm::dvec2 tiltedPlanePoint(glm::dvec2 n) {
    const double t = kQuadDepth / (1.0 - kTiltSlope * n.x);  // z = t = 4 + 0.5 t n.x
    return {t * n.x, t * n.y};
}
glm::dvec2 tiltedUv(glm::dvec2 p) {
    return {(p.x - kTiltLeft) / (kTiltRight - kTiltLeft), (p.y - kTiltTop) / (kTiltBottom - kTiltTop)};
}

::testing::AssertionResult sameImage(const RenderedView& a, const RenderedView& b) {
    if (a.width != b.width || a.height != b.height)
        return ::testing::AssertionFailure() << a.width << "x" << a.height << " vs " << b.width << "x" << b.height;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            if (pixelAt(a, x, y) != pixelAt(b, x, y) || coveredAt(a, x, y) != coveredAt(b, x, y))
                return ::testing::AssertionFailure() << "pixel (" << x << ", " << y << "): " << str(pixelAt(a, x, y))
                                                     << " covered " << coveredAt(a, x, y) << " vs "
                                                     << str(pixelAt(b, x, y)) << " covered " << coveredAt(b, x, y);
    return ::testing::AssertionSuccess();
}

TEST(RenderModel, QuadrantsHaveTheirPageColourAndUncoveredPixelsAreBackground) {
    const Camera camera = test::simpleCamera();
    const RenderedView view = renderModel(nullptr, quadrantModel(camera), camera, poseAtOrigin(), {kBackground});
    ASSERT_EQ(view.width, 64);
    ASSERT_EQ(view.height, 48);
    ASSERT_EQ(view.rgb.size(), 3u * 64 * 48);
    EXPECT_EQ(view.coveredPixels(), 32u * 32 + 8 * 8);
    // Texel-centre coordinate of a pixel centre along one axis of the quad;
    // between 1 and 2 the two quadrants blend, elsewhere the colour is pure.
    const auto texelCoord = [](int pixel, double start) { return (pixel + 0.5 - start) / 32.0 * kPageSide - 0.5; };
    size_t pure = 0;
    for (int y = 0; y < view.height; ++y)
        for (int x = 0; x < view.width; ++x) {
            SCOPED_TRACE(cat("pixel (", x, ", ", y, ")"));
            const bool in_quad = x >= 16 && x < 48 && y >= 8 && y < 40;
            const bool in_solid = x >= 52 && x < 60 && y >= 4 && y < 12;
            ASSERT_EQ(coveredAt(view, x, y), in_quad || in_solid);
            if (in_solid) {
                ASSERT_EQ(str(pixelAt(view, x, y)), str(kSolidColour));
            } else if (!in_quad) {
                ASSERT_EQ(str(pixelAt(view, x, y)), str(kBackground));
            }
            if (!in_quad) continue;
            const double sx = texelCoord(x, 16), sy = texelCoord(y, 8);
            if ((sx > 1 && sx < 2) || (sy > 1 && sy < 2)) continue;
            ASSERT_EQ(str(pixelAt(view, x, y)), str(quadrantTexel(sx >= 2 ? 2 : 0, sy >= 2 ? 2 : 0)));
            ++pure;
        }
    EXPECT_EQ(pure, 4u * 12 * 12);  // per quadrant: 12 columns x 12 rows away from the blend band
    // The blend band really blends: halfway between the top quadrants.
    const glm::u8vec3 mid = pixelAt(view, 32, 12);
    EXPECT_NE(mid, kQuadrantColours[0]);
    EXPECT_NE(mid, kQuadrantColours[1]);
}

TEST(RenderModel, DistortedPixelsMatchTheirAnalyticMapping) {
    const Camera camera = opencvCamera();
    const TexturedModel model = tiltedModel();
    const RenderedView view = renderModel(nullptr, model, camera, poseAtOrigin(), {kBackground});
    // Margin in the quad's plane: about 2.5 ideal pixels (pixel ~ z / f ~ 0.09).
    constexpr double kMargin = 0.25;
    size_t interior = 0, exterior = 0, distortion_visible = 0;
    for (int y = 0; y < view.height; ++y)
        for (int x = 0; x < view.width; ++x) {
            SCOPED_TRACE(cat("pixel (", x, ", ", y, ")"));
            const glm::dvec2 distorted = camera.pixelToNormalized({x + 0.5, y + 0.5});
            const glm::dvec2 ideal = camera.undistort(distorted);
            ASSERT_LT(glm::length(camera.distort(ideal) - distorted), 1e-12);
            const glm::dvec2 p = tiltedPlanePoint(ideal);
            // Distance outside the quad along each axis (negative inside).
            const double out_x = std::max(kTiltLeft - p.x, p.x - kTiltRight);
            const double out_y = std::max(kTiltTop - p.y, p.y - kTiltBottom);
            if (out_x > kMargin || out_y > kMargin) {
                ASSERT_FALSE(coveredAt(view, x, y));
                ASSERT_EQ(str(pixelAt(view, x, y)), str(kBackground));
                ++exterior;
            } else if (out_x < -kMargin && out_y < -kMargin) {
                ASSERT_TRUE(coveredAt(view, x, y));
                const glm::u8vec3 expected = referenceSample(model.pages[0], tiltedUv(p));
                ASSERT_EQ(str(pixelAt(view, x, y)), str(expected));
                ++interior;
                // Ignoring the lens would sample elsewhere.
                if (referenceSample(model.pages[0], tiltedUv(tiltedPlanePoint(distorted))) != expected)
                    ++distortion_visible;
            }
        }
    EXPECT_GT(interior, 400u);
    EXPECT_GT(exterior, 1000u);
    EXPECT_GT(distortion_visible, 100u);
}

TEST(RenderModel, InvalidModelOrCameraIsAnError) {
    const Camera camera = test::simpleCamera();
    TexturedModel model = quadrantModel(camera);
    model.primitives[0].indices[4] = 99;
    try {
        renderModel(nullptr, model, camera, poseAtOrigin());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
    Camera bad = camera;
    bad.params.pop_back();
    try {
        renderModel(nullptr, quadrantModel(camera), bad, poseAtOrigin());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("camera 1: PINHOLE expects 4 parameters"), std::string::npos)
            << e.what();
    }
    TexturedModel empty = quadrantModel(camera);
    for (TexturedModel::Primitive& prim : empty.primitives) prim.indices.clear();
    try {
        renderModel(nullptr, empty, camera, poseAtOrigin());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no triangle"), std::string::npos) << e.what();
    }
}

using RenderModelGpu = test::VulkanTest;

TEST_F(RenderModelGpu, GpuAndCpuRasterizersGiveTheSameImage) {
    const Camera pinhole = test::simpleCamera();
    const RenderedView gpu = renderModel(&ctx(), quadrantModel(pinhole), pinhole, poseAtOrigin(), {kBackground});
    const RenderedView cpu = renderModel(nullptr, quadrantModel(pinhole), pinhole, poseAtOrigin(), {kBackground});
    EXPECT_TRUE(sameImage(gpu, cpu));
    EXPECT_EQ(gpu.coveredPixels(), 32u * 32 + 8 * 8);

    const Camera lens = opencvCamera();
    const RenderedView gpu_lens = renderModel(&ctx(), tiltedModel(), lens, poseAtOrigin(), {kBackground});
    const RenderedView cpu_lens = renderModel(nullptr, tiltedModel(), lens, poseAtOrigin(), {kBackground});
    EXPECT_TRUE(sameImage(gpu_lens, cpu_lens));
    EXPECT_GT(gpu_lens.coveredPixels(), 500u);
}

// --- compareWithPhoto ---

constexpr int kW = 4, kH = 3;

RenderedView solidRender(glm::u8vec3 c) {
    RenderedView v;
    v.width = kW;
    v.height = kH;
    for (int i = 0; i < kW * kH; ++i) v.rgb.insert(v.rgb.end(), {c.x, c.y, c.z});
    v.covered.assign(kW * kH, 1);
    return v;
}

Photo solidPhoto(glm::u8vec3 c, int width = kW, int height = kH) {
    Photo p;
    p.width = width;
    p.height = height;
    for (int i = 0; i < width * height; ++i) p.rgba8.insert(p.rgba8.end(), {c.x, c.y, c.z, 255});
    return p;
}

TEST(CompareWithPhoto, IdenticalImagesHaveZeroErrorAndInfinitePsnr) {
    const ViewComparison c = compareWithPhoto(solidRender({12, 130, 250}), solidPhoto({12, 130, 250}));
    EXPECT_EQ(c.pixels, size_t(kW * kH));
    EXPECT_EQ(c.rmse, 0.0);
    EXPECT_EQ(c.mean_abs, 0.0);
    EXPECT_EQ(c.coverage, 1.0);
    EXPECT_TRUE(std::isinf(c.psnr_db) && c.psnr_db > 0);
}

TEST(CompareWithPhoto, AnOffsetOfTenInEveryChannelIsRmseTen) {
    Photo photo = solidPhoto({22, 140, 240});
    photo.rgba8[4] = 2;  // pixel 1, red: -10 instead of +10
    const ViewComparison c = compareWithPhoto(solidRender({12, 130, 250}), photo);
    EXPECT_EQ(c.pixels, size_t(kW * kH));
    EXPECT_EQ(c.rmse, 10.0);
    EXPECT_EQ(c.mean_abs, 10.0);
    EXPECT_DOUBLE_EQ(c.psnr_db, 20.0 * std::log10(25.5));
}

TEST(CompareWithPhoto, MaskedAndUncoveredPixelsAreNotCompared) {
    RenderedView render = solidRender({100, 100, 100});
    Photo photo = solidPhoto({100, 100, 100});
    photo.rgba8[0] = 0;      // pixel 0 differs, but is masked
    photo.rgba8[4 * 5] = 0;  // pixel 5 differs, but is not covered
    render.covered[5] = 0;
    std::vector<uint8_t> mask(kW * kH, 255);
    mask[0] = 0;
    const ViewComparison c = compareWithPhoto(render, photo, mask);
    EXPECT_EQ(c.pixels, size_t(kW * kH - 2));
    EXPECT_EQ(c.rmse, 0.0);
    EXPECT_DOUBLE_EQ(c.coverage, (kW * kH - 2.0) / (kW * kH - 1.0));
    // Without the mask, pixel 0 counts: one channel off by 100.
    const ViewComparison unmasked = compareWithPhoto(render, photo);
    EXPECT_EQ(unmasked.pixels, size_t(kW * kH - 1));
    EXPECT_DOUBLE_EQ(unmasked.rmse, std::sqrt(100.0 * 100.0 / (3.0 * (kW * kH - 1))));
    // Everything masked: nothing compared.
    const ViewComparison none = compareWithPhoto(render, photo, std::vector<uint8_t>(kW * kH, 0));
    EXPECT_EQ(none.pixels, 0u);
    EXPECT_EQ(none.coverage, 0.0);
    EXPECT_TRUE(std::isnan(none.psnr_db));
}

TEST(CompareWithPhoto, SixteenBitPhotosAreComparedAtEightBits) {
    Photo photo;
    photo.width = kW;
    photo.height = kH;
    photo.bits = 16;
    // 257 * v is v at 16 bits exactly; 257 * 130 + 128 still rounds to 130.
    for (int i = 0; i < kW * kH; ++i) photo.rgba16.insert(photo.rgba16.end(), {257 * 12, 257 * 130 + 128, 65535, 65535});
    const ViewComparison c = compareWithPhoto(solidRender({12, 130, 255}), photo);
    EXPECT_EQ(c.rmse, 0.0);
}

TEST(CompareWithPhoto, SizeMismatchIsAnErrorNamingBothSizes) {
    try {
        compareWithPhoto(solidRender({0, 0, 0}), solidPhoto({0, 0, 0}, 5, 3));
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("render is 4x3 but the photo is 5x3"), std::string::npos) << e.what();
    }
    try {
        compareWithPhoto(solidRender({0, 0, 0}), solidPhoto({0, 0, 0}), std::vector<uint8_t>(5, 1));
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("mask has 5 pixels but the photo is 4x3"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace vktex
