// OBJ output: the OBJ text is parsed back here (v, vt with v flipped, vn, f,
// usemtl, mtllib) and checked value by value, the MTL names the page images,
// the images hold the pages, and loadMesh reads the same geometry. Failures
// remove what the call wrote.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "output/obj_writer.h"
#include "scene/mesh.h"
#include "scene/photo.h"
#include "support/cli_run.h"

namespace fs = std::filesystem;
using vktex::Error;
using vktex::TexturedModel;

namespace {

vktex::RgbImage pattern(int w, int h, int seed) {
    vktex::RgbImage img{w, h, {}};
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < 3; ++c) img.rgb.push_back(static_cast<uint8_t>((i * 37 + c * 90 + seed * 11) % 256));
    return img;
}

// A quad on page 0, a triangle on page 1, far from the world origin.
TexturedModel sampleModel() {
    TexturedModel m;
    m.origin = {500000.0, 5400000.0, 300.0};
    m.generator = "vktex test";
    m.positions = {{1.5f, -2.25f, 0.125f}, {3.0f, -2.25f, 0.125f}, {3.0f, 1.0f, 0.5f},
                   {1.5f, 1.0f, 0.5f},     {-4.0f, 0.0f, 2.0f},    {-3.0f, 0.5f, 2.0f},
                   {-3.5f, 1.5f, 3.0f}};
    m.normals = {{0, 0, 1}, {0, 0, 1}, {0.6f, 0, 0.8f}, {0.6f, 0, 0.8f}, {0, -1, 0}, {0, -1, 0}, {1, 0, 0}};
    m.uvs = {{0.1f, 0.2f}, {0.9f, 0.2f}, {0.9f, 0.8f}, {0.1f, 0.8f}, {0.0f, 0.0f}, {1.0f, 0.0f}, {0.5f, 1.0f}};
    m.primitives = {{0, {0, 1, 2, 0, 2, 3}}, {1, {4, 5, 6}}};
    m.pages = {pattern(5, 3, 0), pattern(2, 2, 1)};
    return m;
}

std::string contents(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<fs::path> listing(const fs::path& dir) {
    std::vector<fs::path> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
}

struct ParsedObj {
    std::vector<std::string> mtllibs;
    std::vector<glm::dvec3> v, vn;
    std::vector<glm::dvec2> vt;
    // Per usemtl group: material name and corners as (v, vt, vn), 1-based.
    struct Group {
        std::string material;
        std::vector<glm::uvec3> corners;
    };
    std::vector<Group> groups;
};

ParsedObj parseObj(const std::string& text) {
    ParsedObj obj;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
        std::istringstream in(line);
        std::string key;
        in >> key;
        if (key == "mtllib") {
            std::string name;
            in >> name;
            obj.mtllibs.push_back(name);
        } else if (key == "v") {
            glm::dvec3 p;
            in >> p.x >> p.y >> p.z;
            obj.v.push_back(p);
        } else if (key == "vn") {
            glm::dvec3 n;
            in >> n.x >> n.y >> n.z;
            obj.vn.push_back(n);
        } else if (key == "vt") {
            glm::dvec2 t;
            in >> t.x >> t.y;
            obj.vt.push_back(t);
        } else if (key == "usemtl") {
            obj.groups.emplace_back();
            in >> obj.groups.back().material;
        } else if (key == "f") {
            EXPECT_FALSE(obj.groups.empty()) << "face before usemtl";
            if (obj.groups.empty()) obj.groups.emplace_back();
            std::string corner;
            int corners = 0;
            while (in >> corner) {
                glm::uvec3 c(0);
                char slash1 = 0, slash2 = 0;
                std::istringstream cs(corner);
                cs >> c.x >> slash1 >> c.y >> slash2 >> c.z;
                EXPECT_EQ(slash1, '/');
                EXPECT_EQ(slash2, '/');
                obj.groups.back().corners.push_back(c);
                ++corners;
            }
            EXPECT_EQ(corners, 3) << line;
        }
    }
    return obj;
}

}  // namespace

TEST(ObjWriter, WritesObjMtlAndPagesThatParseBack) {
    vktex::test::TempDir dir;
    const TexturedModel model = sampleModel();
    vktex::writeObj(dir.path() / "model.obj", model);
    EXPECT_EQ(listing(dir.path()),
              (std::vector<fs::path>{"model.mtl", "model.obj", "model_page0.png", "model_page1.png"}));

    const ParsedObj obj = parseObj(contents(dir.path() / "model.obj"));
    EXPECT_EQ(obj.mtllibs, std::vector<std::string>{"model.mtl"});
    ASSERT_EQ(obj.v.size(), model.positions.size());
    ASSERT_EQ(obj.vt.size(), model.uvs.size());
    ASSERT_EQ(obj.vn.size(), model.normals.size());
    // Absolute world coordinates: the known first point, then all of them.
    EXPECT_NEAR(obj.v[0].x, 500001.5, 1e-9);
    EXPECT_NEAR(obj.v[0].y, 5399997.75, 1e-9);
    EXPECT_NEAR(obj.v[0].z, 300.125, 1e-9);
    for (size_t i = 0; i < obj.v.size(); ++i) {
        const glm::dvec3 want = model.origin + glm::dvec3(model.positions[i]);
        EXPECT_NEAR(obj.v[i].x, want.x, 1e-6) << i;
        EXPECT_NEAR(obj.v[i].y, want.y, 1e-6) << i;
        EXPECT_NEAR(obj.v[i].z, want.z, 1e-6) << i;
        EXPECT_NEAR(obj.vt[i].x, double(model.uvs[i].x), 1e-7) << i;
        EXPECT_NEAR(obj.vt[i].y, 1.0 - double(model.uvs[i].y), 1e-7) << i;  // OBJ's v grows upwards
        EXPECT_NEAR(glm::distance(obj.vn[i], glm::dvec3(model.normals[i])), 0.0, 1e-7) << i;
    }
    ASSERT_EQ(obj.groups.size(), 2u);
    for (size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(obj.groups[k].material, "page" + std::to_string(k));
        const std::vector<uint32_t>& indices = model.primitives[k].indices;
        ASSERT_EQ(obj.groups[k].corners.size(), indices.size());
        for (size_t i = 0; i < indices.size(); ++i)
            EXPECT_EQ(obj.groups[k].corners[i], glm::uvec3(indices[i] + 1)) << k << " " << i;
    }

    const std::string mtl = contents(dir.path() / "model.mtl");
    for (size_t k = 0; k < 2; ++k) {
        const size_t at = mtl.find("newmtl page" + std::to_string(k) + "\n");
        ASSERT_NE(at, std::string::npos) << mtl;
        const size_t map = mtl.find("map_Kd ", at);
        ASSERT_NE(map, std::string::npos) << mtl;
        EXPECT_EQ(mtl.substr(map, mtl.find('\n', map) - map), "map_Kd model_page" + std::to_string(k) + ".png");
        const vktex::Photo page = vktex::loadPhoto(dir.path() / ("model_page" + std::to_string(k) + ".png"));
        ASSERT_EQ(page.width, model.pages[k].width);
        ASSERT_EQ(page.height, model.pages[k].height);
        for (size_t i = 0; i < size_t(page.width * page.height); ++i)
            for (size_t c = 0; c < 3; ++c) ASSERT_EQ(page.rgba8[4 * i + c], model.pages[k].rgb[3 * i + c]) << i;
    }
}

TEST(ObjWriter, LoadMeshReadsTheSameGeometry) {
    vktex::test::TempDir dir;
    const TexturedModel model = sampleModel();
    vktex::writeObj(dir.path() / "model.obj", model);
    vktex::MeshLoadReport report;
    const vktex::Mesh mesh = vktex::loadMesh(dir.path() / "model.obj", &report);
    ASSERT_EQ(mesh.positions.size(), model.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i)
        EXPECT_NEAR(glm::distance(mesh.positions[i], model.origin + glm::dvec3(model.positions[i])), 0.0, 1e-6) << i;
    std::vector<glm::uvec3> faces;
    for (const TexturedModel::Primitive& p : model.primitives)
        for (size_t t = 0; t < p.indices.size(); t += 3)
            faces.emplace_back(p.indices[t], p.indices[t + 1], p.indices[t + 2]);
    EXPECT_EQ(mesh.faces, faces);
    EXPECT_EQ(report.degenerate_dropped, 0u);
}

TEST(ObjWriter, JpegPagesUseJpgNames) {
    vktex::test::TempDir dir;
    vktex::writeObj(dir.path() / "m.OBJ", sampleModel(), {vktex::AtlasFormat::Jpeg, 90});
    EXPECT_EQ(listing(dir.path()), (std::vector<fs::path>{"m.OBJ", "m.mtl", "m_page0.jpg", "m_page1.jpg"}));
    EXPECT_NE(contents(dir.path() / "m.mtl").find("map_Kd m_page1.jpg\n"), std::string::npos);
    EXPECT_EQ(vktex::loadPhoto(dir.path() / "m_page0.jpg").width, 5);
}

TEST(ObjWriter, InvalidModelOrTargetWritesNothing) {
    vktex::test::TempDir dir;
    TexturedModel model = sampleModel();
    model.normals.pop_back();
    const fs::path file = dir.path() / "model.obj";
    try {
        vktex::writeObj(file, model);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
        EXPECT_NE(msg.find("positions, normals and uvs must have the same length, got 7, 6 and 7"), std::string::npos)
            << msg;
    }
    try {
        vktex::writeObj(dir.path() / "model.txt", sampleModel());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("ending in .obj"), std::string::npos) << e.what();
    }
    const fs::path missing = dir.path() / "absent" / "model.obj";
    try {
        vktex::writeObj(missing, sampleModel());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
    }
    EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(ObjWriter, FailureAfterCompanionsRemovesThem) {
    vktex::test::TempDir dir;
    // The OBJ's name is taken by a directory: images and MTL get written,
    // then the OBJ's rename fails and they must go again.
    const fs::path file = dir.path() / "model.obj";
    fs::create_directory(file);
    std::ofstream(file / "keep") << "x";
    try {
        vktex::writeObj(file, sampleModel());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
    EXPECT_EQ(listing(dir.path()), std::vector<fs::path>{"model.obj"});
    EXPECT_EQ(listing(file), std::vector<fs::path>{"keep"});
}
