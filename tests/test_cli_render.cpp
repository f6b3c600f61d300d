// `vktex render` end to end on a scene written by the test: a textured quad
// (written with writeGlb) seen by one PINHOLE camera. The render's pixels, the
// --compare line against known photos (identical, offset by 10, masked), GPU
// against CPU, and bad input.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "output/gltf_writer.h"
#include "scene/colmap.h"
#include "scene/photo.h"
#include "support/cli_run.h"

namespace fs = std::filesystem;
using vktex::test::runCli;
using vktex::test::TempDir;

namespace {

constexpr int kWidth = 64, kHeight = 48;
constexpr double kFocal = 50.0, kDepth = 4.0;
const glm::dvec3 kOrigin{1000.0, 2000.0, 10.0};
// Quadrant colours of the 4x4 page (2x2 texels each), every channel <= 240 so
// the +10 photo does not clip.
const glm::u8vec3 kQuadrants[4] = {{200, 10, 20}, {30, 180, 40}, {50, 60, 170}, {240, 230, 5}};
// The quad covers pixels [16, 48) x [8, 40): 1024 of the 3072 pixels.
constexpr int kQuadX0 = 16, kQuadY0 = 8, kQuadSide = 32;

glm::vec3 cameraPointAtPixel(double px, double py) {
    return glm::vec3((px - kWidth / 2.0) / kFocal * kDepth, (py - kHeight / 2.0) / kFocal * kDepth, kDepth);
}

// DIR/model.glb, DIR/sparse (one camera, one image "photo.png" at world
// kOrigin looking along +Z), DIR/images/photo.png (black).
class CliRender : public ::testing::Test {
protected:
    void SetUp() override {
        vktex::TexturedModel model;
        model.origin = kOrigin;  // camera space = model positions (identity rotation, t = -origin)
        const double x1 = kQuadX0 + kQuadSide, y1 = kQuadY0 + kQuadSide;
        const std::array<glm::vec3, 4> corners = {cameraPointAtPixel(kQuadX0, kQuadY0), cameraPointAtPixel(x1, kQuadY0),
                                                  cameraPointAtPixel(kQuadX0, y1), cameraPointAtPixel(x1, y1)};
        const glm::vec2 uvs[4] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
        for (int i = 0; i < 4; ++i) {
            model.positions.push_back(corners[static_cast<size_t>(i)]);
            model.normals.emplace_back(0.0f, 0.0f, -1.0f);
            model.uvs.push_back(uvs[i]);
        }
        model.primitives.push_back({0, {0, 2, 3, 0, 3, 1}});
        vktex::RgbImage page;
        page.width = page.height = 4;
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) {
                const glm::u8vec3 c = kQuadrants[(y >= 2) * 2 + (x >= 2)];
                page.rgb.insert(page.rgb.end(), {c.x, c.y, c.z});
            }
        model.pages.push_back(page);
        vktex::writeGlb(modelPath(), model);

        vktex::ColmapModel colmap;
        vktex::Camera camera;
        camera.id = 1;
        camera.model = vktex::CameraModel::Pinhole;
        camera.width = kWidth;
        camera.height = kHeight;
        camera.params = {kFocal, kFocal, kWidth / 2.0, kHeight / 2.0};
        colmap.cameras.push_back(camera);
        vktex::ColmapImage image;
        image.id = 1;
        image.camera_id = 1;
        image.name = "photo.png";
        image.pose.translation = -kOrigin;
        colmap.images.push_back(image);
        vktex::writeColmapText(colmap, dir.path() / "sparse");
        fs::create_directories(dir.path() / "images");
        writePhoto(std::vector<uint8_t>(3 * kWidth * kHeight, 0));
    }

    fs::path modelPath() const { return dir.path() / "model.glb"; }
    fs::path viewPath() const { return dir.path() / "out" / "view.png"; }
    void writePhoto(const std::vector<uint8_t>& rgb) const {
        vktex::writeImageFile(dir.path() / "images" / "photo.png", kWidth, kHeight, 3, 8, rgb.data());
    }
    std::vector<std::string> renderArgs(const std::string& backend = "cpu") const {
        return {"render", "--model", modelPath().string(), "--scene", dir.path().string(), "--photo", "photo.png",
                "--out", viewPath().string(), "--backend", backend};
    }
    // The render as RGB (from the RGBA the loader returns).
    std::vector<uint8_t> loadView() const {
        const vktex::Photo p = vktex::loadPhoto(viewPath());
        EXPECT_EQ(p.width, kWidth);
        EXPECT_EQ(p.height, kHeight);
        std::vector<uint8_t> rgb;
        for (size_t i = 0; i < p.rgba8.size(); i += 4) rgb.insert(rgb.end(), {p.rgba8[i], p.rgba8[i + 1], p.rgba8[i + 2]});
        return rgb;
    }

    TempDir dir;
};

glm::u8vec3 rgbAt(const std::vector<uint8_t>& rgb, int x, int y) {
    const size_t i = 3 * static_cast<size_t>(y * kWidth + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

TEST_F(CliRender, RendersTheModelAndComparesWithAnIdenticalPhoto) {
    auto r = runCli(renderArgs());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "photo.png: 64x48, 1024 of 3072 pixels covered, written to " + viewPath().string() + "\n");
    const std::vector<uint8_t> view = loadView();
    // Quadrant centres have their page colour; outside the quad is black.
    EXPECT_EQ(rgbAt(view, 24, 16), kQuadrants[0]);
    EXPECT_EQ(rgbAt(view, 40, 16), kQuadrants[1]);
    EXPECT_EQ(rgbAt(view, 24, 32), kQuadrants[2]);
    EXPECT_EQ(rgbAt(view, 40, 32), kQuadrants[3]);
    EXPECT_EQ(rgbAt(view, 2, 2), glm::u8vec3(0, 0, 0));

    writePhoto(view);
    auto args = renderArgs();
    args.push_back("--compare");
    r = runCli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "photo.png pixels=1024 coverage=0.333333 rmse=0.0000 psnr=inf mae=0.0000\n");
}

TEST_F(CliRender, AnOffsetOfTenGivesRmseTenAndTheMaskExcludesPixels) {
    ASSERT_EQ(runCli(renderArgs()).exit_code, 0);
    std::vector<uint8_t> photo = loadView();
    for (uint8_t& v : photo) v = static_cast<uint8_t>(v + 10);
    writePhoto(photo);
    auto args = renderArgs();
    args.push_back("--compare");
    auto r = runCli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "photo.png pixels=1024 coverage=0.333333 rmse=10.0000 psnr=28.131 mae=10.0000\n");

    // Mask rows 0..15 (zero): the quad keeps rows 16..39, 24 x 32 pixels, of 2048 unmasked.
    // The photo is the render except in the masked rows, where it differs by 50.
    photo = loadView();
    for (size_t i = 0; i < 3u * kWidth * 16; ++i) photo[i] = static_cast<uint8_t>(photo[i] + 50);
    writePhoto(photo);
    std::vector<uint8_t> mask(kWidth * kHeight, 255);
    std::fill(mask.begin(), mask.begin() + kWidth * 16, uint8_t{0});
    fs::create_directories(dir.path() / "masks");
    vktex::writeImageFile(dir.path() / "masks" / "photo.png.png", kWidth, kHeight, 1, 8, mask.data());
    r = runCli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "photo.png pixels=768 coverage=0.375000 rmse=0.0000 psnr=inf mae=0.0000\n");
}

TEST_F(CliRender, GpuAndCpuBackendsWriteTheSameImage) {
    auto gpu_args = renderArgs("gpu");
    gpu_args.push_back("--validate");
    const auto r = runCli(gpu_args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
    const std::vector<uint8_t> gpu = loadView();
    ASSERT_EQ(runCli(renderArgs("cpu")).exit_code, 0);
    EXPECT_EQ(gpu, loadView());
}

TEST_F(CliRender, BadInputIsReported) {
    auto args = renderArgs();
    args[6] = "nope.png";
    auto r = runCli(args);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("photo 'nope.png' is not in the scene's model (1 photos: photo.png)"), std::string::npos)
        << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(viewPath()));

    args = renderArgs();
    args[2] = (dir.path() / "missing.glb").string();
    r = runCli(args);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("missing.glb"), std::string::npos) << r.err;

    r = runCli(renderArgs("metal"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--backend expects 'gpu' or 'cpu', got 'metal'"), std::string::npos) << r.err;

    r = runCli({"render", "--model", modelPath().string(), "--scene", dir.path().string(), "--out",
                viewPath().string()});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("missing required option --photo"), std::string::npos) << r.err;

    fs::remove(dir.path() / "images" / "photo.png");
    args = renderArgs();
    args.push_back("--compare");
    r = runCli(args);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("photo.png is missing or unreadable; --compare needs it"), std::string::npos) << r.err;
}

}  // namespace
