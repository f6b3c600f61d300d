// The engine's own image codecs (engine/image/): PNG encoding in bands over
// threads, PNG decoding of every layout libpng can store, JPEG encoding, and
// the OpenImageIO module that handles the other formats. OpenImageIO's own
// readers are the independent reference the decoded samples are compared with.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "image/image_file.h"
#include "image/jpeg_decode.h"
#include "image/jpeg_encode.h"
#include "image/oiio_plugin.h"
#include "image/png_decode.h"
#include "image/png_encode.h"
#include "support/error_text.h"

namespace fs = std::filesystem;
using vktex::RgbaImage;

namespace {

class ImageCodecs : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / (std::string("vktex_image_") + info->name() + "_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

using vktex::test::errorOf;  // "no error" when nothing is thrown

void writeBytes(const fs::path& file, const std::vector<uint8_t>& bytes) {
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// A smooth ramp plus noise: compressible like a photo, not like a flat colour.
template <class T>
std::vector<T> photoLike(size_t n, uint32_t seed, unsigned max) {
    std::vector<T> v(n);
    uint32_t s = seed;
    for (size_t i = 0; i < n; ++i) {
        s = s * 1664525u + 1013904223u;
        v[i] = static_cast<T>(((i / 7) * 3 + (s >> 28)) % (max + 1));
    }
    return v;
}

// The samples of `channels` per pixel widened to RGBA (grey to R = G = B,
// opaque alpha where there is none).
template <class T>
std::vector<T> widened(const std::vector<T>& px, int channels, T opaque) {
    const size_t n = px.size() / size_t(channels);
    std::vector<T> rgba(n * 4);
    for (size_t i = 0; i < n; ++i) {
        const T* p = px.data() + i * size_t(channels);
        const bool grey = channels <= 2;
        rgba[4 * i + 0] = p[0];
        rgba[4 * i + 1] = grey ? p[0] : p[1];
        rgba[4 * i + 2] = grey ? p[0] : p[2];
        rgba[4 * i + 3] = channels == 2 ? p[1] : (channels == 4 ? p[3] : opaque);
    }
    return rgba;
}

// What OpenImageIO reads from `file`, widened to RGBA like rgba_image.h says:
// the independent reference for the engine's decoders.
template <class T>
std::vector<T> oiioRgba(const fs::path& file, int& w, int& h) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(file.string(), &config);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return {};
    const OIIO::ImageSpec& spec = in->spec();
    w = spec.width;
    h = spec.height;
    const int n = std::min(spec.nchannels, 4);
    std::vector<T> px(size_t(w) * h * n);
    const OIIO::TypeDesc type = sizeof(T) == 1 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
    EXPECT_TRUE(in->read_image(0, 0, 0, n, type, px.data())) << in->geterror();
    return widened<T>(px, n, sizeof(T) == 1 ? T(255) : T(65535));
}

// Writes a PNG with libpng itself, for the layouts the engine's encoder never
// produces (palettes, tRNS, fewer than 8 bits, Adam7 interlacing).
struct PngLayout {
    int width, height, colour_type, bit_depth;
    bool interlaced;
    std::vector<png_color> palette;
    std::vector<png_byte> trns_alpha;  // palette: alpha per entry
    bool grey_trns = false;            // grey: sample value 0 is transparent
};

bool writeWithLibpng(const fs::path& file, const PngLayout& layout, const std::vector<std::vector<png_byte>>& rows) {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) return false;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        std::fclose(f);
        return false;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, png_uint_32(layout.width), png_uint_32(layout.height), layout.bit_depth,
                 layout.colour_type, layout.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (!layout.palette.empty()) png_set_PLTE(png, info, layout.palette.data(), int(layout.palette.size()));
    png_color_16 grey_key{};
    if (!layout.trns_alpha.empty())
        png_set_tRNS(png, info, layout.trns_alpha.data(), int(layout.trns_alpha.size()), nullptr);
    if (layout.grey_trns) png_set_tRNS(png, info, nullptr, 0, &grey_key);
    png_write_info(png, info);
    std::vector<png_bytep> pointers;
    for (const auto& r : rows) pointers.push_back(const_cast<png_bytep>(r.data()));
    png_write_image(png, pointers.data());
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return std::fclose(f) == 0;
}

TEST_F(ImageCodecs, PngIsTheSameBytesWhateverTheThreadCountAndDecodesExactly) {
    // 700 x 900 RGB: 1.9 MB of filtered rows, so two bands and a short last one.
    const int w = 700, h = 900;
    const std::vector<uint8_t> px = photoLike<uint8_t>(size_t(w) * h * 3, 7u, 255);
    vktex::PngEncodeOptions options;
    options.threads = 1;
    const std::vector<uint8_t> one = vktex::encodePng(px.data(), w, h, 3, 8, options);
    for (int threads : {2, 3, 8}) {
        options.threads = threads;
        EXPECT_EQ(vktex::encodePng(px.data(), w, h, 3, 8, options), one) << threads << " threads";
    }
    const fs::path file = dir_ / "bands.png";
    writeBytes(file, one);
    RgbaImage mine;
    ASSERT_EQ(vktex::decodePng(file, mine), vktex::PngDecode::Done);
    EXPECT_EQ(mine.bits, 8);
    EXPECT_EQ(mine.rgba8, widened<uint8_t>(px, 3, 255));
    int ow = 0, oh = 0;
    EXPECT_EQ(oiioRgba<uint8_t>(file, ow, oh), mine.rgba8);
    EXPECT_EQ(ow, w);
    EXPECT_EQ(oh, h);
}

TEST_F(ImageCodecs, PngRoundTripsEveryChannelCountAt8And16Bits) {
    for (int bits : {8, 16})
        for (int channels = 1; channels <= 4; ++channels)
            for (const auto& [w, h] : {std::pair{1, 1}, std::pair{5, 3}, std::pair{300, 1000}}) {
                SCOPED_TRACE(testing::Message() << bits << " bits, " << channels << " channels, " << w << "x" << h);
                const size_t n = size_t(w) * h * channels;
                const fs::path file = dir_ / "round.png";
                RgbaImage mine;
                int ow = 0, oh = 0;
                if (bits == 8) {
                    const std::vector<uint8_t> px = photoLike<uint8_t>(n, 11u + unsigned(channels), 255);
                    writeBytes(file, vktex::encodePng(px.data(), w, h, channels, 8));
                    ASSERT_EQ(vktex::decodePng(file, mine), vktex::PngDecode::Done);
                    EXPECT_EQ(mine.rgba8, widened<uint8_t>(px, channels, 255));
                    EXPECT_EQ(oiioRgba<uint8_t>(file, ow, oh), mine.rgba8);
                } else {
                    const std::vector<uint16_t> px = photoLike<uint16_t>(n, 13u + unsigned(channels), 65535);
                    writeBytes(file, vktex::encodePng(px.data(), w, h, channels, 16));
                    ASSERT_EQ(vktex::decodePng(file, mine), vktex::PngDecode::Done);
                    EXPECT_EQ(mine.bits, 16);
                    EXPECT_TRUE(mine.rgba8.empty());
                    EXPECT_EQ(mine.rgba16, widened<uint16_t>(px, channels, 65535));
                    EXPECT_EQ(oiioRgba<uint16_t>(file, ow, oh), mine.rgba16);
                }
                vktex::ImageHeader header;
                ASSERT_EQ(vktex::readPngHeader(file, header), vktex::PngDecode::Done);
                EXPECT_EQ(header.width, w);
                EXPECT_EQ(header.height, h);
                EXPECT_EQ(header.channels, channels);
                EXPECT_EQ(header.bits_per_channel, bits);
            }
}

TEST_F(ImageCodecs, PngEncoderNamesWhatIsWrong) {
    const std::vector<uint8_t> px(16, 0);
    EXPECT_NE(errorOf([&] { vktex::encodePng(px.data(), 2, 2, 5, 8); }).find("5 channels"), std::string::npos);
    EXPECT_NE(errorOf([&] { vktex::encodePng(px.data(), 0, 2, 1, 8); }).find("0x2"), std::string::npos);
    EXPECT_NE(errorOf([&] { vktex::encodePng(px.data(), 2, 2, 1, 12); }).find("12 bits"), std::string::npos);
    vktex::PngEncodeOptions bad;
    bad.level = 0;
    EXPECT_NE(errorOf([&] { vktex::encodePng(px.data(), 2, 2, 1, 8, bad); }).find("level must be 1..9, got 0"),
              std::string::npos);
}

TEST_F(ImageCodecs, PngPalettesTransparencyLowBitsAndInterlacingDecodeLikeOpenImageIO) {
    struct Case {
        const char* name;
        PngLayout layout;
        std::vector<std::vector<png_byte>> rows;
        int channels, bits;  // what the header says
    };
    std::vector<Case> cases;
    // 4-bit palette, entries 0 and 2 partly transparent: 5 x 3 pixels, two per byte.
    cases.push_back({"palette4_trns.png",
                     {5, 3, PNG_COLOR_TYPE_PALETTE, 4, false, {{10, 20, 30}, {200, 100, 50}, {0, 255, 0}}, {0, 255, 128}},
                     {{0x01, 0x20, 0x10}, {0x12, 0x01, 0x20}, {0x22, 0x11, 0x00}},
                     4,
                     8});
    // 1-bit grey, 10 pixels a row: 0 -> 0, 1 -> 255.
    cases.push_back({"grey1.png", {10, 2, PNG_COLOR_TYPE_GRAY, 1, false, {}, {}}, {{0xA5, 0xC0}, {0x0F, 0x40}}, 1, 1});
    // 8-bit grey with value 0 transparent (tRNS key).
    PngLayout grey_key{3, 1, PNG_COLOR_TYPE_GRAY, 8, false, {}, {}};
    grey_key.grey_trns = true;
    cases.push_back({"grey_trns.png", grey_key, {{0, 90, 255}}, 2, 8});
    // Adam7-interlaced RGB, 8 x 8 so every pass holds pixels.
    std::vector<std::vector<png_byte>> rgb_rows;
    for (int y = 0; y < 8; ++y) {
        std::vector<png_byte> r;
        for (int x = 0; x < 8; ++x) r.insert(r.end(), {png_byte(31 * x), png_byte(29 * y), png_byte(7 * x * y)});
        rgb_rows.push_back(r);
    }
    cases.push_back({"adam7.png", {8, 8, PNG_COLOR_TYPE_RGB, 8, true, {}, {}}, rgb_rows, 3, 8});
    // Adam7-interlaced 16-bit grey + alpha (big-endian samples in the rows).
    std::vector<std::vector<png_byte>> ga_rows;
    for (int y = 0; y < 5; ++y) {
        std::vector<png_byte> r;
        for (int x = 0; x < 6; ++x) {
            const unsigned g = 9000u * unsigned(x) + 77u * unsigned(y), a = 65535u - 5000u * unsigned(y);
            r.insert(r.end(), {png_byte(g >> 8), png_byte(g), png_byte(a >> 8), png_byte(a)});
        }
        ga_rows.push_back(r);
    }
    cases.push_back({"ga16_adam7.png", {6, 5, PNG_COLOR_TYPE_GRAY_ALPHA, 16, true, {}, {}}, ga_rows, 2, 16});

    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const fs::path file = dir_ / c.name;
        ASSERT_TRUE(writeWithLibpng(file, c.layout, c.rows));
        vktex::ImageHeader header;
        ASSERT_EQ(vktex::readPngHeader(file, header), vktex::PngDecode::Done);
        EXPECT_EQ(header.width, c.layout.width);
        EXPECT_EQ(header.height, c.layout.height);
        EXPECT_EQ(header.channels, c.channels);
        EXPECT_EQ(header.bits_per_channel, c.bits);
        RgbaImage mine;
        ASSERT_EQ(vktex::decodePng(file, mine), vktex::PngDecode::Done);
        int ow = 0, oh = 0;
        if (c.layout.bit_depth == 16) {
            EXPECT_EQ(mine.rgba16, oiioRgba<uint16_t>(file, ow, oh));
        } else {
            EXPECT_EQ(mine.rgba8, oiioRgba<uint8_t>(file, ow, oh));
        }
    }
    // The expected samples spelled out for two of them.
    RgbaImage p;
    ASSERT_EQ(vktex::decodePng(dir_ / "palette4_trns.png", p), vktex::PngDecode::Done);
    EXPECT_EQ(std::vector<uint8_t>(p.rgba8.begin(), p.rgba8.begin() + 8),
              (std::vector<uint8_t>{10, 20, 30, 0, 200, 100, 50, 255}));
    ASSERT_EQ(vktex::decodePng(dir_ / "grey1.png", p), vktex::PngDecode::Done);
    EXPECT_EQ(p.rgba8[0], 255);  // 0xA5: 1 0 1 0 ...
    EXPECT_EQ(p.rgba8[4], 0);
    EXPECT_EQ(p.rgba8[3], 255);
}

TEST_F(ImageCodecs, TruncatedOrCorruptPngIsAnErrorNamingTheFile) {
    const int w = 64, h = 64;
    const std::vector<uint8_t> px = photoLike<uint8_t>(size_t(w) * h * 3, 3u, 255);
    const std::vector<uint8_t> whole = vktex::encodePng(px.data(), w, h, 3, 8);
    const fs::path cut = dir_ / "cut.png";
    writeBytes(cut, std::vector<uint8_t>(whole.begin(), whole.begin() + std::ptrdiff_t(whole.size() / 2)));
    vktex::ImageHeader header;
    ASSERT_EQ(vktex::readPngHeader(cut, header), vktex::PngDecode::Done);  // the header survives the cut
    EXPECT_EQ(header.width, w);
    RgbaImage image;
    std::string msg = errorOf([&] { vktex::decodePng(cut, image); });
    EXPECT_NE(msg.find(cut.string() + ": cannot decode image: "), std::string::npos) << msg;
    // One flipped byte inside the image data: the deflate stream or the
    // chunk's CRC breaks, whichever libpng meets first.
    std::vector<uint8_t> flipped = whole;
    flipped[whole.size() / 2] ^= 0x40;
    const fs::path bad = dir_ / "flipped.png";
    writeBytes(bad, flipped);
    msg = errorOf([&] { vktex::decodePng(bad, image); });
    EXPECT_EQ(msg.rfind(bad.string() + ": cannot decode image: ", 0), 0u) << msg;
    // From memory, the error names what the caller said.
    msg = errorOf([&] { vktex::decodePng(flipped.data(), flipped.size(), "image 3", image); });
    EXPECT_EQ(msg.rfind("image 3: cannot decode image: ", 0), 0u) << msg;
    // Not a PNG at all: left to the caller.
    const std::vector<uint8_t> text = {'h', 'e', 'l', 'l', 'o', ' ', 'p', 'n', 'g', '!'};
    EXPECT_EQ(vktex::decodePng(text.data(), text.size(), "x", image), vktex::PngDecode::NotHandled);
}

TEST_F(ImageCodecs, PngFromMemoryEqualsPngFromFile) {
    const std::vector<uint16_t> px = photoLike<uint16_t>(size_t(9) * 7 * 4, 5u, 65535);
    const std::vector<uint8_t> bytes = vktex::encodePng(px.data(), 9, 7, 4, 16);
    writeBytes(dir_ / "m.png", bytes);
    RgbaImage from_file, from_memory;
    ASSERT_EQ(vktex::decodePng(dir_ / "m.png", from_file), vktex::PngDecode::Done);
    ASSERT_EQ(vktex::decodePng(bytes.data(), bytes.size(), "m", from_memory), vktex::PngDecode::Done);
    EXPECT_EQ(from_memory.rgba16, from_file.rgba16);
    EXPECT_EQ(from_memory.rgba16, px);
}

TEST_F(ImageCodecs, JpegEncoderRoundTripsAFlatColourAndRejectsBadQuality) {
    const int w = 19, h = 11;
    std::vector<uint8_t> rgb;
    for (int i = 0; i < w * h; ++i) rgb.insert(rgb.end(), {30, 160, 220});
    const std::vector<uint8_t> bytes = vktex::encodeJpeg(rgb.data(), w, h, 3, 90);
    ASSERT_TRUE(vktex::hasJpegMagic(bytes.data(), bytes.size()));
    std::vector<uint8_t> rgba;
    int dw = 0, dh = 0;
    ASSERT_EQ(vktex::decodeJpegRgba(bytes.data(), bytes.size(), "page", rgba, dw, dh), vktex::JpegDecode::Done);
    EXPECT_EQ(dw, w);
    EXPECT_EQ(dh, h);
    for (size_t i = 0; i < rgba.size(); i += 4) {
        EXPECT_NEAR(rgba[i + 0], 30, 3);
        EXPECT_NEAR(rgba[i + 1], 160, 3);
        EXPECT_NEAR(rgba[i + 2], 220, 3);
        ASSERT_EQ(rgba[i + 3], 255);
    }
    EXPECT_NE(errorOf([&] { vktex::encodeJpeg(rgb.data(), w, h, 3, 0); }).find("quality must be 1..100, got 0"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { vktex::encodeJpeg(rgb.data(), w, h, 4, 90); }).find("4 channels"), std::string::npos);
    // A cut stream from memory names the caller's label.
    const std::string msg = errorOf([&] {
        vktex::decodeJpegRgba(bytes.data(), bytes.size() / 2, "page 1", rgba, dw, dh);
    });
    EXPECT_EQ(msg.rfind("page 1: cannot decode image: ", 0), 0u) << msg;
}

TEST_F(ImageCodecs, OiioModuleLoadNamesEveryPlaceLookedAndWhy) {
    const std::string missing = (dir_ / "libvktex_oiio.so").string();
    vktex::OiioPluginLoad load = vktex::loadOiioPlugin({missing});
    EXPECT_EQ(load.api, nullptr);
    EXPECT_NE(load.failure.find(missing + ": not found"), std::string::npos) << load.failure;
    // A shared library that is not the module.
    const std::string other = VKTEX_TEST_NOT_A_MODULE;
    load = vktex::loadOiioPlugin({missing, other});
    EXPECT_EQ(load.api, nullptr);
    EXPECT_NE(load.failure.find(other + ": not a vktex OpenImageIO module"), std::string::npos) << load.failure;
    EXPECT_NE(load.failure.find(missing + ": not found"), std::string::npos) << load.failure;
    // The real one, after both.
    load = vktex::loadOiioPlugin({missing, other, VKTEX_TEST_OIIO_MODULE});
    ASSERT_NE(load.api, nullptr) << load.failure;
    EXPECT_TRUE(load.failure.empty());
}

TEST_F(ImageCodecs, TiffGoesThroughTheModuleBothWays) {
    const std::vector<uint8_t> rgba = {1, 2, 3, 4, 250, 251, 252, 0};  // 2 x 1, straight alpha
    const fs::path file = dir_ / "t.tif";
    vktex::writeImageFile(file, 2, 1, 4, 8, rgba.data());
    const vktex::ImageHeader header = vktex::readImageHeader(file);
    EXPECT_EQ(header.channels, 4);
    RgbaImage back;
    vktex::readImageInto(file, back);
    EXPECT_EQ(back.rgba8, rgba);
    int ow = 0, oh = 0;
    EXPECT_EQ(oiioRgba<uint8_t>(file, ow, oh), rgba);
}

TEST_F(ImageCodecs, JpegFileDropsAlphaAndKeepsTheColour) {
    const int w = 16, h = 8;
    std::vector<uint8_t> rgba;
    for (int i = 0; i < w * h; ++i) rgba.insert(rgba.end(), {200, 40, 90, 7});
    const fs::path file = dir_ / "a.jpg";
    vktex::writeImageFile(file, w, h, 4, 8, rgba.data());
    const vktex::ImageHeader header = vktex::readImageHeader(file);
    EXPECT_EQ(header.channels, 3);
    RgbaImage back;
    vktex::readImageInto(file, back);
    ASSERT_EQ(back.rgba8.size(), rgba.size());
    for (size_t i = 0; i < back.rgba8.size(); i += 4) {
        EXPECT_NEAR(back.rgba8[i + 0], 200, 3);
        EXPECT_NEAR(back.rgba8[i + 1], 40, 3);
        EXPECT_NEAR(back.rgba8[i + 2], 90, 3);
        ASSERT_EQ(back.rgba8[i + 3], 255);
    }
}

}  // namespace
