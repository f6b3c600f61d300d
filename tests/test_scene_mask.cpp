// Per-photo masks: found by COLMAP's naming convention, applied to the photo's alpha.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "scene/colmap.h"
#include "scene/mask.h"
#include "scene/photo.h"
#include "scene/scene.h"
#include "support/cli_run.h"

namespace vktex {
namespace {

namespace fs = std::filesystem;

Photo greyPhoto(int w, int h, uint8_t value) {
    Photo p;
    p.width = w;
    p.height = h;
    p.rgba8.assign(static_cast<size_t>(4) * w * h, value);
    for (size_t i = 3; i < p.rgba8.size(); i += 4) p.rgba8[i] = 255;
    return p;
}

TEST(Mask, ZeroMaskPixelsZeroThePhotosAlpha) {
    test::TempDir tmp;
    std::vector<uint8_t> mask(8 * 4, 255);
    mask[0] = 0;
    mask[8 * 3 + 7] = 0;
    writeImageFile(tmp.path() / "m.png", 8, 4, 1, 8, mask.data());
    Photo photo = greyPhoto(8, 4, 100);
    EXPECT_EQ(applyMask(photo, tmp.path() / "m.png"), 2u);
    EXPECT_EQ(photo.rgba8[3], 0);
    EXPECT_EQ(photo.rgba8[4 * 31 + 3], 0);
    EXPECT_EQ(photo.rgba8[4 * 1 + 3], 255);
    EXPECT_EQ(photo.rgba8[0], 100);  // colour untouched
}

TEST(Mask, SizeMismatchNamesBothSizes) {
    test::TempDir tmp;
    std::vector<uint8_t> mask(4 * 4, 255);
    writeImageFile(tmp.path() / "m.png", 4, 4, 1, 8, mask.data());
    Photo photo = greyPhoto(8, 4, 100);
    std::string error;
    try {
        applyMask(photo, tmp.path() / "m.png");
    } catch (const Error& e) {
        error = e.what();
    }
    EXPECT_NE(error.find("m.png is 4x4, expected the photo's size 8x4"), std::string::npos) << error;
}

TEST(Mask, SceneFindsMasksByColmapNaming) {
    const fs::path sample = fs::path(VKTEX_TEST_DATA_DIR) / "sceaux_small";
    test::TempDir tmp;
    fs::create_directories(tmp.path() / "masks");
    const Scene plain = loadScene({sample, std::nullopt, std::nullopt});
    ASSERT_GE(plain.photos.size(), 2u);
    EXPECT_TRUE(plain.masks_dir.empty());
    const std::string name = plain.model.images[plain.photos[1].image_index].name;
    std::vector<uint8_t> mask(4, 255);
    writeImageFile(tmp.path() / "masks" / (name + ".png"), 2, 2, 1, 8, mask.data());
    const Scene masked = loadScene({sample, std::nullopt, tmp.path() / "masks"});
    EXPECT_EQ(masked.photos[1].mask_path, tmp.path() / "masks" / (name + ".png"));
    EXPECT_TRUE(masked.photos[0].mask_path.empty());
    std::string error;
    try {
        loadScene({sample, std::nullopt, tmp.path() / "nowhere"});
    } catch (const Error& e) {
        error = e.what();
    }
    EXPECT_NE(error.find("mask directory"), std::string::npos) << error;
}

}  // namespace
}  // namespace vktex
