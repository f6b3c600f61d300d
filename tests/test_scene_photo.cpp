// Photo I/O: fixtures are written by the test itself with writeImageFile, then
// read back with readPhotoHeader / loadPhoto and compared sample by sample.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "core/error.h"
#include "scene/photo.h"
#include "scene/photo_stream.h"

namespace fs = std::filesystem;
using vktex::Error;

namespace {

class PhotoTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               (std::string("vktex_photo_") + info->name() + "_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

// Runs `f`, expects a vktex::Error and returns its message.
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

void writeBytes(const fs::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary) << bytes;
}

std::string readBytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Deterministic non-constant bytes so PNG data does not compress to nothing.
std::vector<uint8_t> noise(size_t n) {
    std::vector<uint8_t> v(n);
    uint32_t s = 12345u;
    for (auto& b : v) {
        s = s * 1664525u + 1013904223u;
        b = static_cast<uint8_t>(s >> 24);
    }
    return v;
}

// Writes an 8-bit JPEG with OpenImageIO (quality 90, `progressive` scans if
// asked) and returns what OpenImageIO's own reader decodes, widened to RGBA.
std::vector<uint8_t> writeJpegAndReadWithOiio(const fs::path& file, int w, int h, int channels, bool progressive) {
    const std::vector<uint8_t> px = noise(size_t(w) * h * channels);
    OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
    spec.attribute("CompressionQuality", 90);
    if (progressive) spec.attribute("jpeg:progressive", 1);
    auto out = OIIO::ImageOutput::create(file.string());
    EXPECT_TRUE(out && out->open(file.string(), spec) && out->write_image(OIIO::TypeDesc::UINT8, px.data()) &&
                out->close());
    auto in = OIIO::ImageInput::open(file.string());
    EXPECT_TRUE(in);
    std::vector<uint8_t> read(size_t(w) * h * channels);
    EXPECT_TRUE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, read.data()));
    std::vector<uint8_t> rgba(size_t(w) * h * 4);
    for (size_t i = 0; i < size_t(w) * h; ++i) {
        for (int c = 0; c < 3; ++c) rgba[4 * i + c] = read[i * channels + (channels == 1 ? 0 : c)];
        rgba[4 * i + 3] = 255;
    }
    return rgba;
}

}  // namespace

TEST_F(PhotoTest, JpegPixelsAreExactlyOpenImageIOs) {
    struct Case {
        const char* name;
        int w, h, channels;
        bool progressive;
    };
    // Odd sizes: partial MCUs at the right and bottom edges, chroma upsampling there.
    for (const Case& c : {Case{"rgb.jpg", 37, 23, 3, false}, Case{"grey.jpg", 21, 17, 1, false},
                          Case{"progressive.jpg", 45, 31, 3, true}}) {
        SCOPED_TRACE(c.name);
        const fs::path file = dir_ / c.name;
        const std::vector<uint8_t> expected = writeJpegAndReadWithOiio(file, c.w, c.h, c.channels, c.progressive);
        const vktex::Photo p = vktex::loadPhoto(file);
        EXPECT_EQ(p.width, c.w);
        EXPECT_EQ(p.height, c.h);
        EXPECT_EQ(p.bits, 8);
        EXPECT_TRUE(p.rgba16.empty());
        ASSERT_EQ(p.rgba8.size(), expected.size());
        size_t differing = 0;
        for (size_t i = 0; i < expected.size(); ++i) differing += p.rgba8[i] != expected[i];
        EXPECT_EQ(differing, 0u);
    }
}

TEST_F(PhotoTest, LoadPhotoIntoReusesTheBufferOfSameSizedPhotos) {
    const fs::path a = dir_ / "a.jpg", b = dir_ / "b.png";
    const std::vector<uint8_t> pb = noise(size_t{4} * 16 * 12);
    writeJpegAndReadWithOiio(a, 16, 12, 3, false);
    vktex::writeImageFile(b, 16, 12, 4, 8, pb.data());
    vktex::Photo p;
    vktex::loadPhotoInto(a, p);
    const uint8_t* buffer = p.rgba8.data();
    EXPECT_EQ(p.rgba8, vktex::loadPhoto(a).rgba8);
    // A JPEG after a JPEG decodes in place; a PNG replaces the pixels either way.
    vktex::loadPhotoInto(a, p);
    EXPECT_EQ(p.rgba8.data(), buffer);
    vktex::loadPhotoInto(b, p);
    EXPECT_EQ(p.rgba8, pb);
    EXPECT_EQ(p.width, 16);
    EXPECT_EQ(p.height, 12);
}

TEST_F(PhotoTest, PhotoStreamDecodesInOrderAndReusesRecycledBuffers) {
    std::vector<vktex::PhotoToDecode> list;
    for (int i = 0; i < 4; ++i) {
        const fs::path f = dir_ / ("p" + std::to_string(i) + ".jpg");
        writeJpegAndReadWithOiio(f, 24 + (i == 3 ? 8 : 0), 16, 3, false);
        list.push_back({f, {}});
    }
    for (bool prefetch : {true, false}) {
        SCOPED_TRACE(prefetch ? "prefetch" : "no prefetch");
        vktex::PhotoStream stream(list, prefetch);
        std::vector<const uint8_t*> buffers;
        for (size_t i = 0; i < list.size(); ++i) {
            vktex::DecodedPhoto d = stream.next();
            EXPECT_EQ(d.photo.rgba8, vktex::loadPhoto(list[i].path).rgba8) << i;
            buffers.push_back(d.photo.rgba8.data());
            stream.recycle(std::move(d));
        }
        // Each decode starts when the photo before comes back and reuses its
        // buffer, with prefetch or without: photos 0 to 2 share one. Photo 3
        // is larger: a new buffer.
        EXPECT_EQ(buffers[1], buffers[0]);
        EXPECT_EQ(buffers[2], buffers[0]);
        EXPECT_NE(buffers[3], buffers[2]);
    }
    // A caller that keeps its photos still gets every one, in order (each
    // decode then starts in next(), into fresh buffers).
    {
        vktex::PhotoStream stream(list, true);
        std::vector<vktex::DecodedPhoto> kept;
        for (size_t i = 0; i < list.size(); ++i) {
            kept.push_back(stream.next());
            EXPECT_EQ(kept.back().photo.rgba8, vktex::loadPhoto(list[i].path).rgba8) << i;
        }
        EXPECT_NE(kept[1].photo.rgba8.data(), kept[0].photo.rgba8.data());
    }
    // The prepare step runs on every photo, after the decode, on recycled ones too.
    vktex::PhotoStream prepared(list, true, [](vktex::DecodedPhoto& d) {
        d.gradient.assign(2, float(d.photo.width));
        d.gradient[1] = float(d.photo.rgba8[0]);
    });
    for (size_t i = 0; i < list.size(); ++i) {
        vktex::DecodedPhoto d = prepared.next();
        ASSERT_EQ(d.gradient.size(), 2u);
        EXPECT_EQ(d.gradient[0], float(d.photo.width));
        EXPECT_EQ(d.gradient[1], float(vktex::loadPhoto(list[i].path).rgba8[0]));
        prepared.recycle(std::move(d));
    }
}

TEST_F(PhotoTest, PngRgbaRoundTripsExactlyTopRowFirst) {
    const int w = 3, h = 2;
    // Every sample distinct, so a flipped, transposed or swizzled read shows.
    std::vector<uint8_t> px(4 * w * h);
    for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<uint8_t>(10 * i + 7);
    const fs::path file = dir_ / "rgba.png";
    vktex::writeImageFile(file, w, h, 4, 8, px.data());

    const vktex::PhotoHeader hd = vktex::readPhotoHeader(file);
    EXPECT_EQ(hd.width, 3);
    EXPECT_EQ(hd.height, 2);
    EXPECT_EQ(hd.channels, 4);
    EXPECT_EQ(hd.bits_per_channel, 8);

    const vktex::Photo p = vktex::loadPhoto(file);
    EXPECT_EQ(p.width, 3);
    EXPECT_EQ(p.height, 2);
    EXPECT_EQ(p.bits, 8);
    EXPECT_TRUE(p.rgba16.empty());
    EXPECT_EQ(p.rgba8, px);
}

TEST_F(PhotoTest, PngRgbGetsOpaqueAlpha) {
    const std::vector<uint8_t> rgb = {1, 2, 3, 250, 251, 252};  // 2x1
    const fs::path file = dir_ / "rgb.png";
    vktex::writeImageFile(file, 2, 1, 3, 8, rgb.data());
    EXPECT_EQ(vktex::readPhotoHeader(file).channels, 3);
    const vktex::Photo p = vktex::loadPhoto(file);
    EXPECT_EQ(p.rgba8, (std::vector<uint8_t>{1, 2, 3, 255, 250, 251, 252, 255}));
}

TEST_F(PhotoTest, GreyIsExpandedToRgbWithOpaqueAlpha) {
    const std::vector<uint8_t> grey = {0, 17, 200, 255};  // 2x2
    const fs::path file = dir_ / "grey.png";
    vktex::writeImageFile(file, 2, 2, 1, 8, grey.data());
    EXPECT_EQ(vktex::readPhotoHeader(file).channels, 1);
    const vktex::Photo p = vktex::loadPhoto(file);
    EXPECT_EQ(p.rgba8, (std::vector<uint8_t>{0, 0, 0, 255, 17, 17, 17, 255, 200, 200, 200, 255,
                                             255, 255, 255, 255}));
}

TEST_F(PhotoTest, GreyAlphaKeepsItsAlpha) {
    const std::vector<uint8_t> ga = {40, 128, 90, 0};  // 2x1, grey + alpha
    const fs::path file = dir_ / "ga.png";
    vktex::writeImageFile(file, 2, 1, 2, 8, ga.data());
    const vktex::Photo p = vktex::loadPhoto(file);
    EXPECT_EQ(p.rgba8, (std::vector<uint8_t>{40, 40, 40, 128, 90, 90, 90, 0}));
}

TEST_F(PhotoTest, Tiff16BitRoundTripsExactlyIntoRgba16) {
    // Values that an 8-bit detour would destroy (1, 257 + 1, 65534).
    const std::vector<uint16_t> rgb = {0, 1, 258, 40000, 65534, 65535};  // 1x2
    const fs::path file = dir_ / "deep.tif";
    vktex::writeImageFile(file, 1, 2, 3, 16, rgb.data());

    const vktex::PhotoHeader hd = vktex::readPhotoHeader(file);
    EXPECT_EQ(hd.width, 1);
    EXPECT_EQ(hd.height, 2);
    EXPECT_EQ(hd.channels, 3);
    EXPECT_EQ(hd.bits_per_channel, 16);

    const vktex::Photo p = vktex::loadPhoto(file);
    EXPECT_EQ(p.bits, 16);
    EXPECT_TRUE(p.rgba8.empty());
    EXPECT_EQ(p.rgba16, (std::vector<uint16_t>{0, 1, 258, 65535, 40000, 65534, 65535, 65535}));
}

TEST_F(PhotoTest, Png16BitGreyExpandsWithMaxAlpha) {
    const std::vector<uint16_t> grey = {300, 65000};  // 2x1
    const fs::path file = dir_ / "grey16.png";
    vktex::writeImageFile(file, 2, 1, 1, 16, grey.data());
    const vktex::Photo p = vktex::loadPhoto(file);
    EXPECT_EQ(p.bits, 16);
    EXPECT_EQ(p.rgba16, (std::vector<uint16_t>{300, 300, 300, 65535, 65000, 65000, 65000, 65535}));
}

TEST_F(PhotoTest, JpegHeaderAndNearlyExactFlatColour) {
    // A flat colour survives JPEG almost exactly; sizes not multiples of the
    // 8x8 block check the decoder crops the padding.
    const int w = 13, h = 9;
    std::vector<uint8_t> rgb;
    for (int i = 0; i < w * h; ++i) rgb.insert(rgb.end(), {200, 120, 40});
    const fs::path file = dir_ / "flat.jpg";
    vktex::writeImageFile(file, w, h, 3, 8, rgb.data());

    const vktex::PhotoHeader hd = vktex::readPhotoHeader(file);
    EXPECT_EQ(hd.width, 13);
    EXPECT_EQ(hd.height, 9);
    EXPECT_EQ(hd.channels, 3);
    EXPECT_EQ(hd.bits_per_channel, 8);

    const vktex::Photo p = vktex::loadPhoto(file);
    ASSERT_EQ(p.rgba8.size(), size_t{4} * w * h);
    const int tolerance = 3;  // chroma quantisation of a flat block
    for (size_t i = 0; i < p.rgba8.size(); i += 4) {
        EXPECT_NEAR(p.rgba8[i + 0], 200, tolerance);
        EXPECT_NEAR(p.rgba8[i + 1], 120, tolerance);
        EXPECT_NEAR(p.rgba8[i + 2], 40, tolerance);
        ASSERT_EQ(p.rgba8[i + 3], 255);
    }
}

TEST_F(PhotoTest, MissingFileIsAnErrorNamingIt) {
    const fs::path file = dir_ / "nope.jpg";
    EXPECT_NE(errorOf([&] { vktex::readPhotoHeader(file); }).find(file.string()),
              std::string::npos);
    EXPECT_NE(errorOf([&] { vktex::loadPhoto(file); }).find(file.string()), std::string::npos);
}

TEST_F(PhotoTest, GarbageFileIsAnErrorNamingIt) {
    for (const char* name : {"garbage.png", "garbage.jpg", "garbage.tif"}) {
        const fs::path file = dir_ / name;
        writeBytes(file, "this is not an image, just some text that is long enough\n");
        const std::string msg = errorOf([&] { vktex::readPhotoHeader(file); });
        EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
        EXPECT_NE(errorOf([&] { vktex::loadPhoto(file); }).find(file.string()),
                  std::string::npos);
    }
}

TEST_F(PhotoTest, TruncatedFileIsAnErrorNamingIt) {
    const int w = 64, h = 64;
    const std::vector<uint8_t> px = noise(size_t{3} * w * h);
    // PNG and JPEG through the engine's own decoders, TIFF through the
    // OpenImageIO module.
    for (const char* name : {"cut.jpg", "cut.png", "cut.tif"}) {
        const fs::path whole = dir_ / (std::string("whole_") + name);
        vktex::writeImageFile(whole, w, h, 3, 8, px.data());
        const std::string bytes = readBytes(whole);
        const fs::path cut = dir_ / name;
        writeBytes(cut, bytes.substr(0, bytes.size() / 2));
        // The header survives the cut, so only the decode can notice.
        EXPECT_EQ(vktex::readPhotoHeader(cut).width, w);
        const std::string msg = errorOf([&] { vktex::loadPhoto(cut); });
        EXPECT_NE(msg.find(cut.string()), std::string::npos) << msg;
        EXPECT_NE(msg.find("cannot decode image"), std::string::npos) << msg;
    }
}

TEST_F(PhotoTest, WriteReplacesAtomicallyAndLeavesNoTemporaries) {
    const fs::path file = dir_ / "out.png";
    const std::vector<uint8_t> a = {1, 2, 3, 4}, b = {9, 8, 7, 6};
    vktex::writeImageFile(file, 2, 2, 1, 8, a.data());
    vktex::writeImageFile(file, 2, 2, 1, 8, b.data());
    EXPECT_EQ(vktex::loadPhoto(file).rgba8[4 * 3], 6);
    size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++entries;
    EXPECT_EQ(entries, 1u);
}

TEST_F(PhotoTest, WriteErrorsNameTheFileAndLeaveNothing) {
    const std::vector<uint8_t> px = {1, 2, 3, 4};
    const fs::path unknown = dir_ / "out.nosuchformat";
    EXPECT_NE(errorOf([&] { vktex::writeImageFile(unknown, 2, 2, 1, 8, px.data()); })
                  .find(unknown.string()),
              std::string::npos);
    const fs::path png = dir_ / "bad.png";
    const std::string msg = errorOf([&] { vktex::writeImageFile(png, 2, 2, 5, 8, px.data()); });
    EXPECT_NE(msg.find(png.string()), std::string::npos);
    EXPECT_NE(msg.find("5 channels"), std::string::npos) << msg;
    EXPECT_NE(errorOf([&] { vktex::writeImageFile(png, 2, 2, 1, 12, px.data()); }).find("12 bits"),
              std::string::npos);
    const fs::path noDir = dir_ / "missing_dir" / "x.png";
    EXPECT_NE(errorOf([&] { vktex::writeImageFile(noDir, 2, 2, 1, 8, px.data()); })
                  .find(noDir.string()),
              std::string::npos);
    EXPECT_TRUE(fs::is_empty(dir_));
}

// Halving: each pixel the rounded mean of its 2 x 2 block (a last odd
// column or row averages what it has), masked where any of its block is.
TEST_F(PhotoTest, ReducePhotoAveragesBlocksAndKeepsMasks) {
    vktex::Photo p;
    p.width = 3;
    p.height = 3;
    p.bits = 8;
    const uint8_t grey[9] = {10, 20, 30, 40, 51, 60, 70, 80, 90};
    for (int i = 0; i < 9; ++i) p.rgba8.insert(p.rgba8.end(), {grey[i], grey[i], uint8_t(255 - grey[i]), 255});
    p.rgba8[4 * 5 + 3] = 0;  // pixel (2, 1) masked
    vktex::reducePhoto(p);
    ASSERT_EQ(p.width, 2);
    ASSERT_EQ(p.height, 2);
    ASSERT_EQ(p.rgba8.size(), 16u);
    EXPECT_EQ(p.rgba8[0], 30);   // (10 + 20 + 40 + 51 + 2) / 4, rounded
    EXPECT_EQ(p.rgba8[2], 225);  // 255 minus the same, rounded
    EXPECT_EQ(p.rgba8[3], 255);
    EXPECT_EQ(p.rgba8[4], 45);   // the odd column: (30 + 60) / 2
    EXPECT_EQ(p.rgba8[7], 0);    // its block holds the masked pixel
    EXPECT_EQ(p.rgba8[8], 75);   // the odd row: (70 + 80) / 2
    EXPECT_EQ(p.rgba8[12], 90);  // the corner alone
}

// A JPEG decoded at half size by libjpeg's scaled decode is close to the
// full decode halved (the scaled inverse DCT is a low-pass of its own);
// PhotoStream does it for a photo marked reduce = 2.
TEST_F(PhotoTest, HalfSizeJpegDecodeMatchesTheHalvedFullDecode) {
    const fs::path jpeg = fs::path(VKTEX_TEST_DATA_DIR) / "sceaux_small" / "images" / "00000.jpg";
    vktex::Photo full = vktex::loadPhoto(jpeg);
    const int w = full.width, h = full.height;
    vktex::reducePhoto(full);
    vktex::PhotoStream stream({{jpeg, {}, 2}}, false);
    const vktex::DecodedPhoto half = stream.next();
    ASSERT_EQ(half.photo.width, (w + 1) / 2);
    ASSERT_EQ(half.photo.height, (h + 1) / 2);
    ASSERT_EQ(half.photo.rgba8.size(), full.rgba8.size());
    double sum = 0;
    for (size_t i = 0; i < full.rgba8.size(); ++i) sum += std::abs(int(full.rgba8[i]) - int(half.photo.rgba8[i]));
    EXPECT_LT(sum / double(full.rgba8.size()), 2.5);  // mean absolute difference, 8-bit levels
    EXPECT_EQ(errorOf([&] { vktex::PhotoStream({{jpeg, {}, 3}}, false).next(); }),
              jpeg.string() + ": photos decode whole or at half size, not 1/3");
}
