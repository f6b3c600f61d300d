// COLMAP sparse model reading and writing (scene/colmap.h).
#include "core/error.h"
#include "core/log.h"
#include "scene/colmap.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <unordered_map>

namespace vktex {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class TempDir {
public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() /
                cat("vktex_colmap_", info->test_suite_name(), "_", info->name(), "_", ::getpid());
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ignored;
        fs::remove_all(path_, ignored);
    }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

void writeFile(const fs::path& path, const std::string& content) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << content;
    ASSERT_TRUE(out.good()) << path;
}

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

template <class F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "<no Error thrown>";
}

#define EXPECT_CONTAINS(haystack, needle) EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
    << "message: " << (haystack)

const char* kGoodCameras =
    "# Camera list with one line of data per camera:\n"
    "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
    "\n"
    "2 OPENCV 4000 3000 3000 3010 2000 1500 -0.1 0.03 0.001 -0.002\n"
    "   # an indented comment\n"
    "1 PINHOLE 2832 2128 2985.5 2985.25 1452.625 1125.5\n";

const char* kGoodImages =
    "# Image list with two lines of data per image:\n"
    "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
    "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
    "7 2 0 0 0 1 2 3 1 first.jpg\n"
    "\n"  // image 7's POINTS2D line is empty: not a separator
    "3 1 0 0 0 -1 -2 -3 2 sub dir/with space.jpg  \n"
    "10.5 20.25 4 30 40 -1\n"
    "\n"
    "# a comment between images\n"
    "5 0.5 0.5 0.5 0.5 0 0 0 1 last.jpg\n"
    "\n";

struct TextModel {
    std::string cameras = kGoodCameras;
    std::string images = kGoodImages;
};

// Writes the files and returns the reader's error message.
std::string textError(const TempDir& dir, const TextModel& m) {
    writeFile(dir.path() / "cameras.txt", m.cameras);
    writeFile(dir.path() / "images.txt", m.images);
    return errorOf([&] { readColmapText(dir.path()); });
}

std::string camerasTxt(const TempDir& d) { return (d.path() / "cameras.txt").string(); }
std::string imagesTxt(const TempDir& d) { return (d.path() / "images.txt").string(); }

TEST(ColmapText, ReadsCommentsBlankLinesAndEmptyPointLines) {
    TempDir dir;
    writeFile(dir.path() / "cameras.txt", kGoodCameras);
    writeFile(dir.path() / "images.txt", kGoodImages);
    const ColmapModel m = readColmapText(dir.path());

    ASSERT_EQ(m.cameras.size(), 2u);  // sorted by id
    EXPECT_EQ(m.cameras[0].id, 1u);
    EXPECT_EQ(m.cameras[0].model, CameraModel::Pinhole);
    EXPECT_EQ(m.cameras[0].width, 2832);
    EXPECT_EQ(m.cameras[0].height, 2128);
    EXPECT_EQ(m.cameras[0].params, (std::vector<double>{2985.5, 2985.25, 1452.625, 1125.5}));
    EXPECT_EQ(m.cameras[1].id, 2u);
    EXPECT_EQ(m.cameras[1].model, CameraModel::OpenCV);
    EXPECT_EQ(m.cameras[1].params, (std::vector<double>{3000, 3010, 2000, 1500, -0.1, 0.03, 0.001, -0.002}));

    ASSERT_EQ(m.images.size(), 3u);  // file order
    EXPECT_EQ(m.images[0].id, 7u);
    EXPECT_EQ(m.images[0].camera_id, 1u);
    EXPECT_EQ(m.images[0].name, "first.jpg");
    // (2, 0, 0, 0) normalises to the identity.
    EXPECT_EQ(m.images[0].pose.rotation, glm::dquat(1, 0, 0, 0));
    EXPECT_EQ(m.images[0].pose.translation, glm::dvec3(1, 2, 3));
    EXPECT_EQ(m.images[1].id, 3u);
    EXPECT_EQ(m.images[1].name, "sub dir/with space.jpg");
    EXPECT_EQ(m.images[1].camera_id, 2u);
    EXPECT_EQ(m.images[2].id, 5u);
    EXPECT_EQ(m.images[2].pose.rotation, glm::dquat(0.5, 0.5, 0.5, 0.5));
    EXPECT_EQ(&m.cameraOf(m.images[1]), &m.cameras[1]);
    EXPECT_EQ(m.findCamera(9), nullptr);
}

TEST(ColmapText, AcceptsCrlfAndAFinalImageWithoutPointsLine) {
    TempDir dir;
    writeFile(dir.path() / "cameras.txt", "1 SIMPLE_PINHOLE 100 50 80 50 25\r\n");
    writeFile(dir.path() / "images.txt", "1 1 0 0 0 0 0 0 1 a.jpg\r\n\r\n2 1 0 0 0 0 0 1 1 b.jpg");
    const ColmapModel m = readColmapText(dir.path());
    ASSERT_EQ(m.images.size(), 2u);
    EXPECT_EQ(m.images[0].name, "a.jpg");
    EXPECT_EQ(m.images[1].name, "b.jpg");
    EXPECT_EQ(m.cameras[0].params, (std::vector<double>{80, 50, 25}));
}

TEST(ColmapText, CameraErrorsNameFileAndLine) {
    TempDir dir;
    const std::string cams = camerasTxt(dir);
    auto withCamera = [](const std::string& line) {
        TextModel m;
        m.cameras = "# header\n#\n#\n" + line + "\n";  // the camera is on line 4
        m.images = "";
        return m;
    };
    EXPECT_EQ(textError(dir, withCamera("1 PINHOLE 2832 2128 1 2 3")),
              cams + ":4: PINHOLE expects 4 parameters (fx fy cx cy), got 3");
    EXPECT_EQ(textError(dir, withCamera("1 FOO 2832 2128 1 2 3")), cams + ":4: unknown camera model 'FOO'");
    EXPECT_CONTAINS(textError(dir, withCamera("1 OPENCV_FISHEYE 2832 2128 1 2 3 4 0 0 0 0")),
                    cams + ":4: unsupported camera model OPENCV_FISHEYE (supported: SIMPLE_PINHOLE");
    EXPECT_EQ(textError(dir, withCamera("1 PINHOLE 0 2128 1 2 3 4")),
              cams + ":4: expected WIDTH as a positive integer, got '0'");
    EXPECT_EQ(textError(dir, withCamera("1 PINHOLE 2832 -5 1 2 3 4")),
              cams + ":4: expected HEIGHT as a positive integer, got '-5'");
    EXPECT_EQ(textError(dir, withCamera("1 PINHOLE 2832")),
              cams + ":4: expected at least 4 fields (CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]), got 3");
    EXPECT_EQ(textError(dir, withCamera("1.5 PINHOLE 2832 2128 1 2 3 4")),
              cams + ":4: expected CAMERA_ID as an unsigned 32-bit integer, got '1.5'");
    EXPECT_EQ(textError(dir, withCamera("4294967296 PINHOLE 2832 2128 1 2 3 4")),
              cams + ":4: expected CAMERA_ID as an unsigned 32-bit integer, got '4294967296'");
    EXPECT_EQ(textError(dir, withCamera("1 PINHOLE 2832 2128 1 2x 3 4")),
              cams + ":4: expected parameter fy as a number, got '2x'");
    EXPECT_EQ(textError(dir, withCamera("1 PINHOLE 2832 2128 1 2 inf 4")),
              cams + ":4: expected parameter cx as a finite number, got 'inf'");
    EXPECT_EQ(textError(dir, withCamera("1 PINHOLE 2832 2128 0 2 3 4")),
              cams + ":4: PINHOLE focal length fx must be positive, got 0");
    EXPECT_EQ(textError(dir, withCamera("1 PINHOLE 2832 2128 1 2 3 4\n\n1 PINHOLE 10 10 1 2 3 4")),
              cams + ":6: duplicate CAMERA_ID 1 (first defined on line 4)");
}

TEST(ColmapText, ImageErrorsNameFileAndLine) {
    TempDir dir;
    const std::string imgs = imagesTxt(dir);
    auto withImage = [](const std::string& lines) {
        TextModel m;
        m.images = "# 1\n# 2\n# 3\n# 4\n" + lines;  // the first image is on line 5
        return m;
    };
    EXPECT_EQ(textError(dir, withImage("1 1 0 0 0 0 0\n\n")),
              imgs + ":5: expected 10 fields (IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME), got 7");
    EXPECT_EQ(textError(dir, withImage("1 1 abc 0 0 0 0 0 1 a.jpg\n\n")),
              imgs + ":5: expected QX as a number, got 'abc'");
    EXPECT_EQ(textError(dir, withImage("1 1 0 0 0 nan 0 0 1 a.jpg\n\n")),
              imgs + ":5: expected TX as a finite number, got 'nan'");
    EXPECT_CONTAINS(textError(dir, withImage("1 0 0 0 0 0 0 0 1 a.jpg\n\n")),
                    imgs + ":5: quaternion (QW QX QY QZ) = (0 0 0 0) has (near) zero length");
    EXPECT_EQ(textError(dir, withImage("1 1 0 0 0 0 0 0 9 a.jpg\n\n")),
              imgs + ":5: image 1 references CAMERA_ID 9, which " + camerasTxt(dir) + " does not define");
    EXPECT_EQ(textError(dir, withImage("1 1 0 0 0 0 0 0 1 a.jpg\n\n1 1 0 0 0 0 0 0 1 b.jpg\n\n")),
              imgs + ":7: duplicate IMAGE_ID 1 (first defined on line 5)");
    // Issue 18, defect 6: two entries naming one photo (two poses) were both used.
    EXPECT_EQ(textError(dir, withImage("1 1 0 0 0 0 0 0 1 a.jpg\n\n2 1 0 0 0 0 0 0 1 a.jpg\n\n")),
              imgs + ":7: image 2 names the photo 'a.jpg' that line 5 already gave a pose");
    EXPECT_EQ(textError(dir, withImage("x 1 0 0 0 0 0 0 1 a.jpg\n\n")),
              imgs + ":5: expected IMAGE_ID as an unsigned 32-bit integer, got 'x'");
    // A missing POINTS2D line makes the next image line its points line.
    EXPECT_EQ(textError(dir, withImage("1 1 0 0 0 0 0 0 1 a.jpg\n2 1 0 0 0 0 0 0 1 b.jpg\n\n")),
              imgs + ":6: expected the POINTS2D line of image 1 (line 5) as X Y POINT3D_ID triples, got 10 "
                     "fields (is the line after an image line missing?)");
    EXPECT_CONTAINS(textError(dir, withImage("1 1 0 0 0 0 0 0 1 a.jpg\n1 2\n")), imgs + ":6: expected the POINTS2D");
    // A following image line whose name has two spaces has 12 fields, a whole
    // number of triples; its non-integer QX still gives it away.
    EXPECT_EQ(textError(dir, withImage("1 1 0 0 0 0 0 0 1 a.jpg\n2 0.5 0.5 0.5 0.5 0 0 0 1 b c d.jpg\n\n")),
              imgs + ":6: expected the POINTS2D line of image 1 (line 5) as X Y POINT3D_ID triples, got '0.5' as "
                     "field 3 (POINT3D_ID) (is the line after an image line missing?)");
    EXPECT_CONTAINS(textError(dir, withImage("1 1 0 0 0 0 0 0 1 a.jpg\n1.5 x 3\n")),
                    "got 'x' as field 2 (coordinate)");
}

TEST(ColmapText, MissingFilesAreNamed) {
    TempDir dir;
    EXPECT_EQ(errorOf([&] { readColmapText(dir.path()); }), "cannot open " + camerasTxt(dir) + " for reading");
    writeFile(dir.path() / "cameras.txt", kGoodCameras);
    EXPECT_EQ(errorOf([&] { readColmapText(dir.path()); }), "cannot open " + imagesTxt(dir) + " for reading");
}

ColmapModel sampleModel() {
    ColmapModel m;
    uint32_t id = 1;
    const std::vector<std::pair<CameraModel, std::vector<double>>> cams = {
        {CameraModel::SimplePinhole, {1000.125, 320, 240}},
        {CameraModel::Pinhole, {1000.1, 1000.2, 319.9, 240.1}},
        {CameraModel::SimpleRadial, {900, 320, 240, -0.05}},
        {CameraModel::Radial, {900, 320, 240, -0.05, 0.01}},
        {CameraModel::OpenCV, {900, 901, 320, 240, -0.05, 0.01, 1e-4, -2e-4}},
        {CameraModel::FullOpenCV, {900, 901, 320, 240, -0.05, 0.01, 1e-4, -2e-4, 1e-3, 0.02, -1e-3, 1e-5}},
    };
    for (const auto& [model, params] : cams) {
        Camera c;
        c.id = id++ * 10;
        c.model = model;
        c.width = 640;
        c.height = 480;
        c.params = params;
        m.cameras.push_back(c);
    }
    const char* names[] = {"b.jpg", "a dir/with spaces.png", "0.jpg"};
    for (uint32_t i = 0; i < 3; ++i) {
        ColmapImage img;
        img.id = 100 - i;
        img.camera_id = m.cameras[i * 2].id;
        img.name = names[i];
        img.pose = Pose::fromColmap(0.3 + i, -0.1 * i, 0.7, 0.1, {0.1 * i, -1.0 / 3.0, 2.5e-7});
        m.images.push_back(img);
    }
    return m;
}

TEST(ColmapBinary, WriteThenReadIsIdentical) {
    TempDir dir;
    const ColmapModel m = sampleModel();
    writeColmapBinary(m, dir.path());
    EXPECT_EQ(readColmapBinary(dir.path()), m);
    EXPECT_EQ(readFile(dir.path() / "points3D.bin"), std::string(8, '\0'));
    for (const auto& entry : fs::directory_iterator(dir.path()))
        EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

TEST(ColmapText, WriteThenReadIsIdentical) {
    TempDir dir;
    const ColmapModel m = sampleModel();
    writeColmapText(m, dir.path() / "new" / "sub");
    EXPECT_EQ(readColmapText(dir.path() / "new" / "sub"), m);
    EXPECT_TRUE(fs::exists(dir.path() / "new" / "sub" / "points3D.txt"));
    EXPECT_FALSE(fs::exists(dir.path() / "new" / "sub" / "images.txt.tmp"));
}

TEST(ColmapWrite, RejectsModelsThatWouldNotReadBack) {
    TempDir dir;
    ColmapModel m = sampleModel();
    m.images[1].name = "two\nlines.jpg";
    EXPECT_CONTAINS(errorOf([&] { writeColmapText(m, dir.path()); }), "image 99");
    m = sampleModel();
    m.images[0].name = " leading.jpg";
    EXPECT_CONTAINS(errorOf([&] { writeColmapBinary(m, dir.path()); }), "leading or trailing whitespace");
    m = sampleModel();
    std::swap(m.cameras[0], m.cameras[1]);
    EXPECT_CONTAINS(errorOf([&] { writeColmapText(m, dir.path()); }), "cameras must be sorted by id");
    m = sampleModel();
    m.images[2].camera_id = 77;
    EXPECT_CONTAINS(errorOf([&] { writeColmapBinary(m, dir.path()); }), "references camera 77");
    EXPECT_FALSE(fs::exists(dir.path() / "cameras.bin"));
}

// Little-endian builder for hand-made binary files.
struct Bytes {
    std::string data;
    template <class T>
    Bytes& put(T v) {
        using U = std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>;
        const U bits = std::bit_cast<U>(v);
        for (size_t i = 0; i < sizeof(U); ++i) data.push_back(static_cast<char>((bits >> (8 * i)) & 0xFF));
        return *this;
    }
    Bytes& str(const std::string& s) {
        data += s;
        data += '\0';
        return *this;
    }
};

Bytes oneCamera(int32_t model_id, uint64_t width = 640, uint64_t height = 480) {
    Bytes b;
    b.put<uint64_t>(1).put<uint32_t>(1).put<int32_t>(model_id).put<uint64_t>(width).put<uint64_t>(height);
    for (double p : {500.0, 320.0, 240.0}) b.put(p);  // SIMPLE_PINHOLE f cx cy
    return b;
}

void putImage(Bytes& b, uint32_t id, double qw, uint32_t camera_id, const std::string& name, uint64_t points) {
    b.put(id).put(qw).put(0.0).put(0.0).put(0.0).put(1.0).put(2.0).put(3.0).put(camera_id).str(name);
    b.put(points);
    for (uint64_t i = 0; i < points; ++i) b.put(1.5).put(2.5).put<int64_t>(-1);
}

TEST(ColmapBinary, SkipsPoints2D) {
    TempDir dir;
    writeFile(dir.path() / "cameras.bin", oneCamera(0).data);
    Bytes images;
    images.put<uint64_t>(2);
    putImage(images, 4, 1.0, 1, "x.jpg", 3);
    putImage(images, 2, 1.0, 1, "y.jpg", 0);
    writeFile(dir.path() / "images.bin", images.data);
    const ColmapModel m = readColmapBinary(dir.path());
    ASSERT_EQ(m.images.size(), 2u);
    EXPECT_EQ(m.images[0].id, 4u);
    EXPECT_EQ(m.images[0].name, "x.jpg");
    EXPECT_EQ(m.images[0].pose.translation, glm::dvec3(1, 2, 3));
    EXPECT_EQ(m.images[1].name, "y.jpg");
    ASSERT_EQ(m.cameras.size(), 1u);
    EXPECT_EQ(m.cameras[0].model, CameraModel::SimplePinhole);
    EXPECT_EQ(m.cameras[0].params, (std::vector<double>{500, 320, 240}));
}

TEST(ColmapBinary, TruncatedAtEveryByteIsAnErrorNamingTheFile) {
    TempDir dir;
    const ColmapModel m = sampleModel();
    writeColmapBinary(m, dir.path());
    for (const char* name : {"cameras.bin", "images.bin"}) {
        const fs::path path = dir.path() / name;
        const std::string full = readFile(path);
        ASSERT_GT(full.size(), 16u);
        // Stride 3 visits every offset residue within the 4- and 8-byte fields.
        for (size_t cut = 0; cut < full.size(); cut += 3) {
            SCOPED_TRACE(cat(name, " cut at ", cut));
            writeFile(path, full.substr(0, cut));
            const std::string e = errorOf([&] { readColmapBinary(dir.path()); });
            EXPECT_CONTAINS(e, path.string() + ":");
            EXPECT_CONTAINS(e, "byte offset");
            EXPECT_CONTAINS(e, "remain");
        }
        writeFile(path, full);
    }
    // One cut point in full: inside the parameters of a second, larger
    // record (so the count check, which assumes minimal records, passes).
    Bytes cams = oneCamera(0);
    cams.data[0] = 2;
    cams.put<uint32_t>(2).put<int32_t>(6).put<uint64_t>(640).put<uint64_t>(480);  // FULL_OPENCV
    cams.put(500.0).put(501.0).put(320.0);                                        // 3 of 12 parameters
    writeFile(dir.path() / "cameras.bin", cams.data);
    EXPECT_EQ(errorOf([&] { readColmapBinary(dir.path()); }),
              (dir.path() / "cameras.bin").string() +
                  ": truncated at byte offset 104: camera parameter of camera record 2 of 2 (starting at byte "
                  "offset 56) needs 8 bytes but only 0 remain (file is 104 bytes)");
}

TEST(ColmapBinary, AbsurdCountsAreRejectedWithoutAllocating) {
    TempDir dir;
    Bytes cams;
    cams.put<uint64_t>(uint64_t{1} << 62);
    writeFile(dir.path() / "cameras.bin", cams.data);
    writeFile(dir.path() / "images.bin", Bytes().put<uint64_t>(0).data);
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }),
                    (dir.path() / "cameras.bin").string() + ": header: camera count 4611686018427387904 at byte "
                                                            "offset 0 needs at least 48 bytes each");

    writeFile(dir.path() / "cameras.bin", oneCamera(0).data);
    Bytes images;
    images.put<uint64_t>(~uint64_t{0});
    writeFile(dir.path() / "images.bin", images.data);
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }), "images.bin: header: image count");

    Bytes points;
    points.put<uint64_t>(1);
    putImage(points, 1, 1.0, 1, "a.jpg", 0);
    points.data.resize(points.data.size() - 8);
    points.put<uint64_t>(uint64_t{1} << 60);  // num_points2D
    writeFile(dir.path() / "images.bin", points.data);
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }),
                    "images.bin: image record 1 of 1: num_points2D 1152921504606846976");
}

TEST(ColmapBinary, BadRecordsNameFileRecordAndOffset) {
    TempDir dir;
    const std::string cams = (dir.path() / "cameras.bin").string();
    const std::string imgs = (dir.path() / "images.bin").string();
    writeFile(imgs, Bytes().put<uint64_t>(0).data);

    writeFile(cams, oneCamera(5).data);
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }),
                    cams + ": camera record 1 of 1 (byte offset 8): camera 1: unsupported camera model "
                           "OPENCV_FISHEYE (model_id 5");
    writeFile(cams, oneCamera(42).data);
    EXPECT_EQ(errorOf([&] { readColmapBinary(dir.path()); }),
              cams + ": camera record 1 of 1 (byte offset 8): camera 1: unknown camera model_id 42");
    writeFile(cams, oneCamera(0, 0).data);
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }), "camera 1: expected width and height in 1..");

    Bytes two = oneCamera(0);
    two.data[0] = 2;  // count 2, same record twice
    two.data += two.data.substr(8);
    writeFile(cams, two.data);
    EXPECT_EQ(errorOf([&] { readColmapBinary(dir.path()); }),
              cams + ": camera record 2 of 2 (byte offset 56): duplicate CAMERA_ID 1 (first in record 1)");

    writeFile(cams, oneCamera(0).data);
    Bytes images;
    images.put<uint64_t>(1);
    putImage(images, 3, 0.0, 1, "a.jpg", 0);
    writeFile(imgs, images.data);
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }),
                    imgs + ": image record 1 of 1 (byte offset 8): image 3: quaternion");
    images = Bytes();
    images.put<uint64_t>(1);
    putImage(images, 3, 1.0, 8, "a.jpg", 0);
    writeFile(imgs, images.data);
    EXPECT_EQ(errorOf([&] { readColmapBinary(dir.path()); }),
              imgs + ": image record 1 of 1 (byte offset 8): image 3 references CAMERA_ID 8, which " + cams +
                  " does not define");
    images = Bytes();
    images.put<uint64_t>(1);
    putImage(images, 3, NAN, 1, "a.jpg", 0);
    writeFile(imgs, images.data);
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }), "non-finite");
    // Issue 18, defect 6: two records naming one photo.
    images = Bytes();
    images.put<uint64_t>(2);
    putImage(images, 3, 1.0, 1, "a.jpg", 0);
    putImage(images, 4, 1.0, 1, "a.jpg", 0);
    writeFile(imgs, images.data);
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }),
                    ": image 4 names the photo 'a.jpg' that record 1 already gave a pose");
    EXPECT_CONTAINS(errorOf([&] { readColmapBinary(dir.path()); }), imgs + ": image record 2 of 2");
}

TEST(ColmapBinary, WarnsAboutTrailingBytes) {
    TempDir dir;
    writeColmapBinary(sampleModel(), dir.path());
    writeFile(dir.path() / "images.bin", readFile(dir.path() / "images.bin") + "xyz");
    std::vector<std::string> warnings;
    log::setSink([&](log::Level level, std::string_view msg) {
        if (level == log::Level::Warn) warnings.emplace_back(msg);
    });
    const ColmapModel m = readColmapBinary(dir.path());
    log::setSink({});
    EXPECT_EQ(m, sampleModel());
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_CONTAINS(warnings[0], "images.bin: ignoring 3 bytes after the last record");
}

TEST(ColmapModel, ReadsTextOrBinaryAndBothOnlyWhenTheyAgree) {
    TempDir dir;
    EXPECT_EQ(errorOf([&] { readColmapModel(dir.path()); }),
              "no COLMAP sparse model in " + dir.path().string() +
                  ": expected cameras.txt + images.txt (text) or cameras.bin + images.bin (binary), found "
                  "neither cameras.txt nor cameras.bin");
    ColmapModel bin = sampleModel();
    writeColmapBinary(bin, dir.path());
    EXPECT_EQ(readColmapModel(dir.path()), bin);
    // Issue 18, defect 7: both in one folder. The same model is read (from
    // the text files); models that disagree are an error naming the folder
    // and the first difference.
    writeColmapText(bin, dir.path());
    EXPECT_EQ(readColmapModel(dir.path()), bin);
    ColmapModel txt = sampleModel();
    txt.images.pop_back();
    writeColmapText(txt, dir.path());
    EXPECT_EQ(errorOf([&] { readColmapModel(dir.path()); }),
              dir.path().string() + " holds a text model (cameras.txt, images.txt) and a binary one (cameras.bin, "
                                    "images.bin) that disagree (" +
                  std::to_string(txt.images.size()) + " images against " + std::to_string(bin.images.size()) +
                  "); remove the one that is out of date");
    txt = sampleModel();
    txt.images[0].pose.translation.x += 0.5;
    writeColmapText(txt, dir.path());
    EXPECT_NE(errorOf([&] { readColmapModel(dir.path()); }).find("(image " + std::to_string(txt.images[0].id)),
              std::string::npos);
}

// ---- Real data: ../shared/scenes/sceaux/sparse (text export of COLMAP) ----

fs::path sceauxSparse() { return fs::path(VKTEX_SHARED_SCENES_DIR) / "sceaux" / "sparse"; }

TEST(ColmapRealData, SceauxReadsAndRoundTripsThroughBothFormats) {
    if (!fs::exists(sceauxSparse() / "cameras.txt")) GTEST_SKIP() << "no " << sceauxSparse();
    const ColmapModel m = readColmapModel(sceauxSparse());
    ASSERT_EQ(m.cameras.size(), 1u);
    EXPECT_EQ(m.cameras[0].model, CameraModel::Pinhole);
    EXPECT_EQ(m.cameras[0].width, 2832);
    EXPECT_EQ(m.cameras[0].height, 2128);
    EXPECT_EQ(m.cameras[0].fx(), 2985.3283429154812);
    EXPECT_EQ(m.cameras[0].cy(), 1125.5339388744535);
    ASSERT_EQ(m.images.size(), 11u);
    EXPECT_EQ(m.images[0].id, 11u);  // file order, not id order
    EXPECT_EQ(m.images[0].name, "00010.jpg");
    EXPECT_EQ(m.images[0].pose.translation, glm::dvec3(-0.94307584240305875, -0.69239865353512364, 6.2430536294009098));

    TempDir dir;
    writeColmapBinary(m, dir.path() / "bin");
    const ColmapModel from_bin = readColmapBinary(dir.path() / "bin");
    EXPECT_EQ(from_bin, m);
    writeColmapText(from_bin, dir.path() / "txt");
    EXPECT_EQ(readColmapText(dir.path() / "txt"), m);
}

TEST(ColmapRealData, SceauxPointsReprojectOntoTheirObservations) {
    if (!fs::exists(sceauxSparse() / "points3D.txt")) GTEST_SKIP() << "no " << sceauxSparse();
    const ColmapModel m = readColmapText(sceauxSparse());

    std::unordered_map<int64_t, glm::dvec3> points;
    {
        std::ifstream in(sceauxSparse() / "points3D.txt");
        std::string line;
        while (std::getline(in, line)) {
            if (line.empty() || line[0] == '#') continue;
            std::istringstream s(line);
            int64_t id;
            glm::dvec3 p;
            s >> id >> p.x >> p.y >> p.z;
            points[id] = p;
        }
    }
    ASSERT_GT(points.size(), 10000u);

    // POINTS2D lines hold "x y point3D_id" triples (id -1: not triangulated).
    std::ifstream in(sceauxSparse() / "images.txt");
    std::string line;
    size_t image_index = 0, checked = 0;
    double worst = 0.0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        ASSERT_LT(image_index, m.images.size());
        const ColmapImage& image = m.images[image_index++];
        ASSERT_EQ(std::stoul(line.substr(0, line.find(' '))), image.id);
        ASSERT_TRUE(std::getline(in, line));
        std::istringstream s(line);
        double x, y;
        int64_t id;
        while (s >> x >> y >> id) {
            if (id < 0) continue;
            const auto px = m.cameraOf(image).project(image.pose.toCamera(points.at(id)));
            ASSERT_TRUE(px.has_value());
            worst = std::max(worst, glm::length(*px - glm::dvec2(x, y)));
            ++checked;
        }
    }
    EXPECT_EQ(image_index, m.images.size());
    EXPECT_GT(checked, 40000u);
    // This scene's observations are exact projections stored as float32
    // (measured worst error < 1e-3 px), so a tight bound pins the pose
    // convention (R vs R^T, sign of t, quaternion order) and the pixel origin
    // (a half-pixel offset would show as 0.7 px).
    EXPECT_LT(worst, 0.05);
}

}  // namespace
}  // namespace vktex
