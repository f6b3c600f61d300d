// Scene layout: where the model is looked for, which photos are found, and the
// errors for photos that contradict their camera. Synthetic layouts are built
// in a temp dir (tiny PNG photos, hand-written COLMAP text); the real sceaux
// scene and the embedded half-size sample are checked at the end.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "scene/photo.h"
#include "scene/scene.h"

namespace fs = std::filesystem;
using vktex::Error;

namespace {

constexpr int kCamW = 8, kCamH = 6;  // the synthetic camera's image size

// Records warnings for the lifetime of the object.
struct WarningRecorder {
    std::vector<std::string> warnings;
    WarningRecorder() {
        vktex::log::setSink([this](vktex::log::Level level, std::string_view m) {
            if (level == vktex::log::Level::Warn) warnings.emplace_back(m);
        });
    }
    ~WarningRecorder() { vktex::log::setSink({}); }
    size_t countMentioning(const std::string& s) const {
        size_t n = 0;
        for (const auto& w : warnings) n += w.find(s) != std::string::npos;
        return n;
    }
};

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

void writeText(const fs::path& file, const std::string& text) {
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
}

// cameras.txt + images.txt with one PINHOLE camera and identity poses.
void writeModel(const fs::path& dir, const std::vector<std::string>& names) {
    writeText(dir / "cameras.txt", "# test camera\n1 PINHOLE " + std::to_string(kCamW) + " " +
                                       std::to_string(kCamH) + " 10 10 4 3\n");
    std::string images = "# test images\n";
    for (size_t i = 0; i < names.size(); ++i)
        images += std::to_string(i + 1) + " 1 0 0 0 0 0 0 1 " + names[i] + "\n\n";
    writeText(dir / "images.txt", images);
}

void writePhoto(const fs::path& file, int w, int h) {
    fs::create_directories(file.parent_path());
    const std::vector<uint8_t> grey(static_cast<size_t>(w) * static_cast<size_t>(h), 128);
    vktex::writeImageFile(file, w, h, 1, 8, grey.data());
}

class SceneLayoutTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               (std::string("vktex_layout_") + info->name() + "_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    // A complete scene with the model in `sparse` and photos a, b, c.
    void makeScene(const fs::path& sparse) {
        writeModel(sparse, names_);
        for (const auto& n : names_) writePhoto(dir_ / "images" / n, kCamW, kCamH);
    }
    vktex::SceneOptions options() const { return {dir_, std::nullopt, std::nullopt}; }

    fs::path dir_;
    const std::vector<std::string> names_ = {"a.png", "b.png", "c.png"};
};

void expectAllFound(const vktex::Scene& s, size_t n) {
    ASSERT_EQ(s.photos.size(), n);
    EXPECT_EQ(s.photosFound(), n);
    EXPECT_EQ(s.photosMissing(), 0u);
    for (size_t i = 0; i < n; ++i) {
        EXPECT_EQ(s.photos[i].image_index, i);
        EXPECT_TRUE(s.photos[i].found);
        EXPECT_EQ(s.photos[i].width, kCamW);
        EXPECT_EQ(s.photos[i].height, kCamH);
    }
}

}  // namespace

TEST_F(SceneLayoutTest, ModelInSparse) {
    makeScene(dir_ / "sparse");
    WarningRecorder rec;
    const vktex::Scene s = vktex::loadScene(options());
    EXPECT_EQ(s.sparse_dir, dir_ / "sparse");
    EXPECT_EQ(s.images_dir, dir_ / "images");
    ASSERT_EQ(s.model.images.size(), 3u);
    EXPECT_EQ(s.photos[1].path, dir_ / "images" / "b.png");
    expectAllFound(s, 3);
    EXPECT_TRUE(rec.warnings.empty());
}

TEST_F(SceneLayoutTest, ModelInSparseZero) {
    makeScene(dir_ / "sparse" / "0");
    EXPECT_EQ(vktex::findSparseDir(dir_), dir_ / "sparse" / "0");
    expectAllFound(vktex::loadScene(options()), 3);
}

TEST_F(SceneLayoutTest, ModelInSceneDirItself) {
    makeScene(dir_);
    EXPECT_EQ(vktex::findSparseDir(dir_), dir_);
    expectAllFound(vktex::loadScene(options()), 3);
}

TEST_F(SceneLayoutTest, SparseWinsOverSparseZeroAndBinaryCounts) {
    writeText(dir_ / "sparse" / "0" / "cameras.txt", "");
    writeText(dir_ / "cameras.txt", "");
    writeText(dir_ / "sparse" / "cameras.bin", "");  // findSparseDir does not parse
    EXPECT_EQ(vktex::findSparseDir(dir_), dir_ / "sparse");
}

TEST_F(SceneLayoutTest, NoModelListsEveryPlaceLooked) {
    fs::create_directories(dir_ / "sparse" / "0");
    writeText(dir_ / "sparse" / "0" / "images.txt", "");  // images alone are not a model
    const std::string msg = errorOf([&] { vktex::findSparseDir(dir_); });
    EXPECT_NE(msg.find("cameras.txt or cameras.bin"), std::string::npos) << msg;
    EXPECT_NE(msg.find((dir_ / "sparse").string() + ","), std::string::npos) << msg;
    EXPECT_NE(msg.find((dir_ / "sparse" / "0").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(" or " + dir_.string()), std::string::npos) << msg;
    EXPECT_EQ(errorOf([&] { vktex::loadScene(options()); }), msg);
}

TEST_F(SceneLayoutTest, MissingPhotoWarnsWithItsNameAndTheRestAreFound) {
    makeScene(dir_ / "sparse");
    fs::remove(dir_ / "images" / "b.png");
    WarningRecorder rec;
    const vktex::Scene s = vktex::loadScene(options());
    ASSERT_EQ(s.photos.size(), 3u);
    EXPECT_TRUE(s.photos[0].found);
    EXPECT_FALSE(s.photos[1].found);
    EXPECT_EQ(s.photos[1].width, 0);
    EXPECT_TRUE(s.photos[2].found);
    EXPECT_EQ(s.photosFound(), 2u);
    EXPECT_EQ(s.photosMissing(), 1u);
    ASSERT_EQ(rec.warnings.size(), 2u);
    EXPECT_NE(rec.warnings[0].find((dir_ / "images" / "b.png").string()), std::string::npos);
    EXPECT_NE(rec.warnings[0].find("missing"), std::string::npos) << rec.warnings[0];
    EXPECT_NE(rec.warnings[1].find("1 of 3 photos missing or unreadable"), std::string::npos)
        << rec.warnings[1];
}

// Issue 18, defect 4: a FIFO named like a photo blocked the header probe
// forever, a link to /dev/zero fed it without end. Both are skipped with a
// warning naming them, at once.
TEST_F(SceneLayoutTest, PhotosThatAreNotRegularFilesAreSkippedWithoutReadingThem) {
    makeScene(dir_ / "sparse");
    fs::remove(dir_ / "images" / "b.png");
    ASSERT_EQ(mkfifo((dir_ / "images" / "b.png").c_str(), 0600), 0);
    fs::remove(dir_ / "images" / "c.png");
    fs::create_symlink("/dev/zero", dir_ / "images" / "c.png");
    WarningRecorder rec;
    const vktex::Scene s = vktex::loadScene(options());
    ASSERT_EQ(s.photos.size(), 3u);
    EXPECT_TRUE(s.photos[0].found);
    EXPECT_FALSE(s.photos[1].found);
    EXPECT_FALSE(s.photos[2].found);
    ASSERT_EQ(rec.warnings.size(), 3u);
    EXPECT_NE(rec.warnings[0].find((dir_ / "images" / "b.png").string() + " is not a regular file"), std::string::npos)
        << rec.warnings[0];
    EXPECT_NE(rec.warnings[1].find((dir_ / "images" / "c.png").string() + " is not a regular file"), std::string::npos)
        << rec.warnings[1];
    EXPECT_NE(rec.warnings[2].find("2 of 3 photos missing or unreadable"), std::string::npos) << rec.warnings[2];
}

TEST_F(SceneLayoutTest, UnreadablePhotoWarnsWithNameAndReason) {
    makeScene(dir_ / "sparse");
    writeText(dir_ / "images" / "c.png", "not a png at all");
    WarningRecorder rec;
    const vktex::Scene s = vktex::loadScene(options());
    EXPECT_FALSE(s.photos[2].found);
    EXPECT_EQ(s.photosFound(), 2u);
    ASSERT_EQ(rec.warnings.size(), 2u);
    EXPECT_NE(rec.warnings[0].find((dir_ / "images" / "c.png").string()), std::string::npos);
    EXPECT_NE(rec.warnings[0].find("unreadable"), std::string::npos) << rec.warnings[0];
    EXPECT_NE(rec.warnings[0].find("Not a PNG"), std::string::npos) << rec.warnings[0];
}

TEST_F(SceneLayoutTest, AllPhotosMissingStillReturnsAndWarns) {
    writeModel(dir_ / "sparse", names_);
    fs::create_directories(dir_ / "images");
    WarningRecorder rec;
    const vktex::Scene s = vktex::loadScene(options());
    EXPECT_EQ(s.photos.size(), 3u);
    EXPECT_EQ(s.photosFound(), 0u);
    EXPECT_EQ(rec.countMentioning("3 of 3 photos missing or unreadable"), 1u);
}

TEST_F(SceneLayoutTest, SizeMismatchNamesPhotoAndBothSizes) {
    makeScene(dir_ / "sparse");
    writePhoto(dir_ / "images" / "b.png", 4, 3);
    const std::string msg = errorOf([&] { vktex::loadScene(options()); });
    EXPECT_NE(msg.find((dir_ / "images" / "b.png").string() + " is 4x3 but camera 1 is 8x6"),
              std::string::npos)
        << msg;
    EXPECT_EQ(msg.find("rotated"), std::string::npos) << msg;
}

TEST_F(SceneLayoutTest, RotatedPhotoIsASizeErrorThatSaysSo) {
    makeScene(dir_ / "sparse");
    writePhoto(dir_ / "images" / "a.png", kCamH, kCamW);
    const std::string msg = errorOf([&] { vktex::loadScene(options()); });
    EXPECT_NE(msg.find("a.png is 6x8 but camera 1 is 8x6"), std::string::npos) << msg;
    EXPECT_NE(msg.find("rotated"), std::string::npos) << msg;
    EXPECT_NE(msg.find("EXIF orientation is not applied"), std::string::npos) << msg;
}

TEST_F(SceneLayoutTest, ImagesDirOverride) {
    writeModel(dir_ / "sparse", names_);
    const fs::path elsewhere = dir_ / "photos_elsewhere";
    for (const auto& n : names_) writePhoto(elsewhere / n, kCamW, kCamH);
    const vktex::Scene s = vktex::loadScene({dir_, elsewhere, std::nullopt});
    EXPECT_EQ(s.images_dir, elsewhere);
    EXPECT_EQ(s.photos[0].path, elsewhere / "a.png");
    expectAllFound(s, 3);
}

TEST_F(SceneLayoutTest, MissingImagesDirIsAnErrorNamingIt) {
    writeModel(dir_ / "sparse", names_);
    EXPECT_EQ(errorOf([&] { vktex::loadScene(options()); }),
              "photo directory " + (dir_ / "images").string() + " does not exist");
    const fs::path other = dir_ / "nowhere";
    EXPECT_NE(errorOf([&] { vktex::loadScene({dir_, other, std::nullopt}); }).find(other.string()),
              std::string::npos);
}

TEST_F(SceneLayoutTest, AbsoluteImageNameIsAnError) {
    writeModel(dir_ / "sparse", {"a.png", "/etc/b.png"});
    writePhoto(dir_ / "images" / "a.png", kCamW, kCamH);
    const std::string msg = errorOf([&] { vktex::loadScene(options()); });
    EXPECT_NE(msg.find("image 2 has name '/etc/b.png'"), std::string::npos) << msg;
}

// Issue 18, defect 10: a name that climbs out of the photo folder was opened.
// A subfolder inside it, even through "..", is fine.
TEST_F(SceneLayoutTest, ImageNamesThatLeaveThePhotoFolderAreErrors) {
    for (const char* bad : {"../../../../etc/passwd", "sub/../../b.png", ".."}) {
        writeModel(dir_ / "sparse", {"a.png", bad});
        writePhoto(dir_ / "images" / "a.png", kCamW, kCamH);
        const std::string msg = errorOf([&] { vktex::loadScene(options()); });
        EXPECT_NE(msg.find(std::string("image 2 has name '") + bad + "', expected a path relative to the photo "
                           "directory and inside it"),
                  std::string::npos)
            << msg;
    }
    writeModel(dir_ / "sparse", {"a.png", "sub/x/../b.png"});
    fs::create_directories(dir_ / "images" / "sub");
    writePhoto(dir_ / "images" / "sub" / "b.png", kCamW, kCamH);
    const vktex::Scene s = vktex::loadScene(options());
    ASSERT_EQ(s.photos.size(), 2u);
    EXPECT_TRUE(s.photos[1].found);
}

// ---- real data --------------------------------------------------------------

namespace {

const fs::path kSceaux = fs::path(VKTEX_SHARED_SCENES_DIR) / "sceaux";
const fs::path kSample = fs::path(VKTEX_TEST_DATA_DIR) / "sceaux_small";
constexpr size_t kSceauxPhotos = 11;
// Camera 1 of sceaux/sparse/cameras.txt (PINHOLE fx fy cx cy).
constexpr double kSceauxFx = 2985.3283429154812, kSceauxCx = 1452.6358632578272,
                 kSceauxCy = 1125.5339388744535;

}  // namespace

TEST(SceneReal, SceauxFindsAllElevenPhotos) {
    if (!fs::exists(kSceaux)) GTEST_SKIP() << kSceaux << " not present";
    WarningRecorder rec;
    const vktex::Scene s = vktex::loadScene({kSceaux, std::nullopt, std::nullopt});
    EXPECT_EQ(s.sparse_dir, kSceaux / "sparse");
    ASSERT_EQ(s.photos.size(), kSceauxPhotos);
    EXPECT_EQ(s.photosFound(), kSceauxPhotos);
    for (const auto& p : s.photos) {
        EXPECT_EQ(p.width, 2832) << p.path;
        EXPECT_EQ(p.height, 2128) << p.path;
    }
    EXPECT_TRUE(rec.warnings.empty());
}

TEST_F(SceneLayoutTest, SceauxWithOnePhotoDeletedWarnsExactlyThatOne) {
    if (!fs::exists(kSceaux)) GTEST_SKIP() << kSceaux << " not present";
    fs::create_directory_symlink(kSceaux / "sparse", dir_ / "sparse");
    fs::create_directories(dir_ / "images");
    const std::string deleted = "00004.jpg";
    for (const auto& e : fs::directory_iterator(kSceaux / "images"))
        if (e.path().filename() != deleted)
            fs::create_symlink(e.path(), dir_ / "images" / e.path().filename());

    WarningRecorder rec;
    const vktex::Scene s = vktex::loadScene(options());
    EXPECT_EQ(s.photos.size(), kSceauxPhotos);
    EXPECT_EQ(s.photosFound(), kSceauxPhotos - 1);
    ASSERT_EQ(rec.warnings.size(), 2u);
    EXPECT_NE(rec.warnings[0].find((dir_ / "images" / deleted).string()), std::string::npos)
        << rec.warnings[0];
    for (const auto& p : s.photos) {
        const bool isDeleted = p.path.filename() == deleted;
        EXPECT_EQ(p.found, !isDeleted) << p.path;
        if (!isDeleted) {
            EXPECT_EQ(rec.countMentioning(p.path.filename().string()), 0u);
        }
    }
    EXPECT_NE(rec.warnings[1].find("1 of 11 photos missing or unreadable"), std::string::npos);
}

TEST(SceneReal, EmbeddedHalfSizeSample) {
    WarningRecorder rec;
    const vktex::Scene s = vktex::loadScene({kSample, std::nullopt, std::nullopt});
    ASSERT_EQ(s.photos.size(), kSceauxPhotos);
    EXPECT_EQ(s.photosFound(), kSceauxPhotos);
    for (const auto& p : s.photos) {
        EXPECT_EQ(p.width, 1416) << p.path;
        EXPECT_EQ(p.height, 1064) << p.path;
    }
    EXPECT_TRUE(rec.warnings.empty());
    ASSERT_EQ(s.model.cameras.size(), 1u);
    const vktex::Camera& cam = s.model.cameras[0];
    EXPECT_EQ(cam.id, 1u);
    EXPECT_EQ(cam.width, 1416);
    EXPECT_EQ(cam.height, 1064);
    // Halving is exact in binary floating point, so these compare exactly.
    EXPECT_EQ(cam.fx(), kSceauxFx / 2);
    EXPECT_EQ(cam.fy(), kSceauxFx / 2);
    EXPECT_EQ(cam.cx(), kSceauxCx / 2);
    EXPECT_EQ(cam.cy(), kSceauxCy / 2);

    if (!fs::exists(kSceaux)) return;  // the rest compares against the full scene
    const vktex::ColmapModel full = vktex::readColmapModel(kSceaux / "sparse");
    EXPECT_EQ(cam, full.cameras.at(0).scaled(0.5));
    ASSERT_EQ(full.images.size(), s.model.images.size());
    for (size_t i = 0; i < full.images.size(); ++i)
        EXPECT_EQ(s.model.images[i], full.images[i]) << full.images[i].name;
}
