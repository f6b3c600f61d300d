// The textured model: validateTexturedModel names the first violation;
// readTexturedModel reads glTF files built here with tinygltf (node transforms,
// Y-up, flat-colour pages, external images, normalized UVs) and refuses broken
// ones with the file and element in the message.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "core/error.h"
#include "core/log.h"
#include "scene/mesh.h"
#include "scene/photo.h"
#include "scene/textured_model_read.h"
#include "support/cli_run.h"

namespace fs = std::filesystem;
using vktex::Error;
using vktex::TexturedModel;

namespace {

TexturedModel validModel() {
    TexturedModel m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 2, 0}};
    m.normals.assign(5, glm::vec3(0, 0, 1));
    m.uvs.assign(5, glm::vec2(0.5f));
    m.primitives = {{0, {0, 1, 2, 1, 3, 2}}, {1, {2, 3, 4}}};
    m.pages = {{2, 1, std::vector<uint8_t>(6, 7)}, {1, 1, {1, 2, 3}}};
    return m;
}

std::string validationError(const TexturedModel& m) {
    try {
        vktex::validateTexturedModel(m);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

// One buffer; accessors appended by the add* helpers; mesh 0 gets primitives.
struct Builder {
    tinygltf::Model model;

    Builder() {
        model.asset.version = "2.0";
        model.buffers.emplace_back();
        model.meshes.emplace_back();
    }
    template <class T>
    int add(const std::vector<T>& values, int componentType, int type, bool normalized = false) {
        std::vector<unsigned char>& bytes = model.buffers[0].data;
        while (bytes.size() % 4) bytes.push_back(0);
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = bytes.size();
        v.byteLength = values.size() * sizeof(T);
        const auto* b = reinterpret_cast<const unsigned char*>(values.data());  // little-endian host
        bytes.insert(bytes.end(), b, b + v.byteLength);
        model.bufferViews.push_back(v);
        tinygltf::Accessor a;
        a.bufferView = int(model.bufferViews.size() - 1);
        a.componentType = componentType;
        a.type = type;
        a.normalized = normalized;
        a.count = v.byteLength / size_t(tinygltf::GetComponentSizeInBytes(uint32_t(componentType)) *
                                        tinygltf::GetNumComponentsInType(uint32_t(type)));
        model.accessors.push_back(a);
        return int(model.accessors.size() - 1);
    }
    int positions(const std::vector<glm::vec3>& p) { return add(p, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3); }
    int indices(const std::vector<uint16_t>& i) {
        return add(i, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR);
    }
    tinygltf::Primitive& primitive(int pos, int idx, int material = -1) {
        tinygltf::Primitive p;
        p.attributes["POSITION"] = pos;
        p.indices = idx;
        p.material = material;
        p.mode = TINYGLTF_MODE_TRIANGLES;
        model.meshes[0].primitives.push_back(p);
        return model.meshes[0].primitives.back();
    }
    int material(std::vector<double> factor, int texture = -1) {
        tinygltf::Material m;
        m.pbrMetallicRoughness.baseColorFactor = std::move(factor);
        m.pbrMetallicRoughness.baseColorTexture.index = texture;
        model.materials.push_back(m);
        return int(model.materials.size() - 1);
    }
    int node(int mesh, std::vector<int> children = {}) {
        tinygltf::Node n;
        n.mesh = mesh;
        n.children = std::move(children);
        model.nodes.push_back(n);
        return int(model.nodes.size() - 1);
    }
    void scene(std::vector<int> roots) {
        model.scenes.assign(1, tinygltf::Scene());
        model.scenes[0].nodes = std::move(roots);
        model.defaultScene = 0;
    }
};

// Leaves external images as they are (their files are written by the test).
bool keepImageFile(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) {
    return false;
}

fs::path save(const tinygltf::Model& model, const fs::path& p) {
    tinygltf::TinyGLTF writer;
    writer.SetImageWriter(keepImageFile, nullptr);
    const bool binary = p.extension() == ".glb";
    EXPECT_TRUE(writer.WriteGltfSceneToFile(&model, p.string(), false, true, false, binary));
    return p;
}

std::string readError(const fs::path& p) {
    try {
        vktex::readTexturedModel(p);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

void expectWorld(const TexturedModel& m, size_t v, const glm::dvec3& want) {
    const glm::dvec3 got = m.origin + glm::dvec3(m.positions.at(v));
    EXPECT_NEAR(glm::distance(got, want), 0.0, 1e-5) << "vertex " << v;
}

}  // namespace

TEST(ValidateTexturedModel, AcceptsAConsistentModel) { EXPECT_NO_THROW(vktex::validateTexturedModel(validModel())); }

TEST(ValidateTexturedModel, NamesTheFirstViolation) {
    const std::vector<std::pair<std::function<void(TexturedModel&)>, std::string>> cases = {
        {[](TexturedModel& m) { m.uvs.pop_back(); },
         "positions, normals and uvs must have the same length, got 5, 5 and 4"},
        {[](TexturedModel& m) { m.primitives[0].indices.assign(13, 0); m.primitives[0].indices[12] = 7; },
         "primitive 0: 13 indices, expected a multiple of 3"},
        {[](TexturedModel& m) { m.primitives[0].indices.assign(15, 0); m.primitives[0].indices[12] = 7; },
         "primitive 0: index 7 at position 12 out of range (5 vertices)"},
        {[](TexturedModel& m) { m.primitives[1].page = 2; }, "primitive 1: page 2 out of range (2 pages)"},
        {[](TexturedModel& m) { m.pages[1] = {0, 1, {}}; }, "page 1: expected a positive size, got 0x1"},
        {[](TexturedModel& m) { m.pages[0].rgb.pop_back(); }, "page 0: expected 3 * 2 * 1 = 6 samples, got 5"},
        {[](TexturedModel& m) { m.positions[3].y = INFINITY; }, "position 3 (1, inf, 0) is not finite"},
        {[](TexturedModel& m) { m.normals[2].z = NAN; }, "normal 2 "},
        {[](TexturedModel& m) { m.uvs[4].x = NAN; }, "uv 4 "},
        {[](TexturedModel& m) { m.origin.x = NAN; }, "origin "},
    };
    for (const auto& [breakIt, fragment] : cases) {
        TexturedModel m = validModel();
        breakIt(m);
        const std::string msg = validationError(m);
        EXPECT_NE(msg.find(fragment), std::string::npos) << "got: " << msg << "\nwant: " << fragment;
    }
}

TEST(ReadTexturedModel, MissingOrNonGltfFilesAreErrorsNamingTheFile) {
    vktex::test::TempDir dir;
    const fs::path missing = dir.path() / "missing.glb";
    std::string msg = readError(missing);
    EXPECT_NE(msg.find(missing.string() + ": cannot read glTF: no such file"), std::string::npos) << msg;
    for (const std::string name : {"text.gltf", "text.glb"}) {
        const fs::path p = dir.path() / name;
        std::ofstream(p) << "this is not a glTF file\n";
        msg = readError(p);
        EXPECT_NE(msg.find(p.string() + ": cannot read glTF: "), std::string::npos) << msg;
    }
    const fs::path ply = dir.path() / "mesh.ply";
    std::ofstream(ply) << "ply\n";
    EXPECT_NE(readError(ply).find("expected a .gltf or .glb file"), std::string::npos);
}

TEST(ReadTexturedModel, PrimitivesWithoutUvsGetAFlatPageOfTheirBaseColour) {
    vktex::test::TempDir dir;
    Builder b;
    // glTF (x, y, z): a triangle in the y = 0 plane facing +y (world +z), no normals.
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 0, -1}});
    const int idx = b.indices({0, 1, 2});
    b.primitive(pos, idx, b.material({0.5, 1.0, 0.0, 1.0}));  // linear 0.5 -> sRGB 188
    b.primitive(pos, idx);                                     // no material: white
    b.primitive(pos, idx, 0);                                  // same colour: same page
    b.scene({b.node(0)});
    for (const std::string name : {"flat.gltf", "flat.glb"}) {
        SCOPED_TRACE(name);
        const TexturedModel m = vktex::readTexturedModel(save(b.model, dir.path() / name));
        ASSERT_EQ(m.pages.size(), 2u);
        EXPECT_EQ(m.pages[0].width, 1);
        EXPECT_EQ(m.pages[0].height, 1);
        EXPECT_EQ(m.pages[0].rgb, (std::vector<uint8_t>{188, 255, 0}));
        EXPECT_EQ(m.pages[1].rgb, (std::vector<uint8_t>{255, 255, 255}));
        ASSERT_EQ(m.primitives.size(), 2u);
        EXPECT_EQ(m.primitives[0].page, 0u);
        // The three primitives name the same accessors: one set of vertices.
        ASSERT_EQ(m.positions.size(), 3u);
        EXPECT_EQ(m.primitives[0].indices, (std::vector<uint32_t>{0, 1, 2, 0, 1, 2}));
        EXPECT_EQ(m.primitives[1].page, 1u);
        EXPECT_EQ(m.primitives[1].indices, (std::vector<uint32_t>{0, 1, 2}));
        for (size_t v = 0; v < m.positions.size(); ++v) {
            EXPECT_EQ(m.uvs[v], glm::vec2(0.0f));
            EXPECT_NEAR(glm::distance(m.normals[v], glm::vec3(0, 0, 1)), 0.0f, 1e-6f) << v;
        }
        expectWorld(m, 2, {0, 1, 0});  // glTF (0, 0, -1) -> world (x, -z, y)
    }
}

TEST(ReadTexturedModel, NodeTransformsMirroringAndYUp) {
    vktex::test::TempDir dir;
    Builder b;
    b.primitive(b.positions({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}), b.indices({0, 1, 2}));
    const int child = b.node(0);  // rotation 90 deg about Y, scale 2
    b.model.nodes[size_t(child)].rotation = {0, std::sqrt(0.5), 0, std::sqrt(0.5)};
    b.model.nodes[size_t(child)].scale = {2, 2, 2};
    const int parent = b.node(-1, {child});
    b.model.nodes[size_t(parent)].translation = {10, 20, 30};
    const int moved = b.node(0);
    b.model.nodes[size_t(moved)].matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 100, 0, 0, 1};  // column-major
    const int mirrored = b.node(0);
    b.model.nodes[size_t(mirrored)].scale = {-1, 1, 1};
    b.scene({parent, moved, mirrored});
    const TexturedModel m = vktex::readTexturedModel(save(b.model, dir.path() / "nodes.glb"));
    ASSERT_EQ(m.positions.size(), 9u);
    // glTF: R(90 deg about Y) maps (x, y, z) to (z, y, -x); then world = (x, -z, y).
    expectWorld(m, 0, {10, -28, 20});   // (2, 0, 0) -> (0, 0, -2) + t = (10, 20, 28)
    expectWorld(m, 1, {10, -30, 22});   // (0, 2, 0) + t = (10, 22, 30)
    expectWorld(m, 2, {12, -30, 20});   // (0, 0, 2) -> (2, 0, 0) + t = (12, 20, 30)
    expectWorld(m, 3, {101, 0, 0});
    expectWorld(m, 6, {-1, 0, 0});
    expectWorld(m, 8, {0, -1, 0});      // glTF (0, 0, 1)
    ASSERT_EQ(m.primitives.size(), 1u);
    // The mirrored instance keeps its facing by swapping two corners.
    EXPECT_EQ(m.primitives[0].indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 8, 7}));
    // Computed normals point the way the corner order says, in every instance.
    for (size_t t = 0; t < 3; ++t) {
        const std::vector<uint32_t>& i = m.primitives[0].indices;
        const glm::vec3 a = m.positions[i[3 * t]], bb = m.positions[i[3 * t + 1]], c = m.positions[i[3 * t + 2]];
        const glm::vec3 face = glm::normalize(glm::cross(bb - a, c - a));
        EXPECT_NEAR(glm::distance(m.normals[i[3 * t]], face), 0.0f, 1e-5f) << t;
    }
}

TEST(ReadTexturedModel, ExternalPngWithNormalizedUvs) {
    vktex::test::TempDir dir;
    const std::vector<uint8_t> pixels = {255, 0, 0, 0, 0, 255, 10, 20, 30, 40, 50, 60};  // 2x2
    vktex::writeImageFile(dir.path() / "tex.png", 2, 2, 3, 8, pixels.data());
    Builder b;
    tinygltf::Image image;
    image.uri = "tex.png";
    b.model.images.push_back(image);
    tinygltf::Texture texture;
    texture.source = 0;
    b.model.textures.push_back(texture);
    tinygltf::Primitive& p =
        b.primitive(b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), b.indices({0, 1, 2}), b.material({1, 1, 1, 1}, 0));
    p.attributes["TEXCOORD_0"] = b.add(std::vector<uint16_t>{0, 0, 65535, 0, 0, 32768},
                                       TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC2, true);
    b.scene({b.node(0)});
    const fs::path file = save(b.model, dir.path() / "textured.gltf");
    const TexturedModel m = vktex::readTexturedModel(file);
    ASSERT_EQ(m.pages.size(), 1u);
    EXPECT_EQ(m.pages[0].width, 2);
    EXPECT_EQ(m.pages[0].height, 2);
    EXPECT_EQ(m.pages[0].rgb, pixels);
    ASSERT_EQ(m.uvs.size(), 3u);
    EXPECT_EQ(m.uvs[0], glm::vec2(0, 0));
    EXPECT_EQ(m.uvs[1], glm::vec2(1, 0));
    EXPECT_NEAR(m.uvs[2].y, 32768.0 / 65535.0, 1e-7);

    fs::remove(dir.path() / "tex.png");
    std::vector<std::string> warnings;
    vktex::log::setSink([&](vktex::log::Level level, std::string_view message) {
        if (level == vktex::log::Level::Warn) warnings.emplace_back(message);
    });
    const std::string msg = readError(file);
    vktex::log::setSink({});
    EXPECT_NE(msg.find(file.string() + ": image 0: 'tex.png' could not be loaded"), std::string::npos) << msg;
    ASSERT_EQ(warnings.size(), 1u);  // tinygltf's own note, passed on as one line
    EXPECT_NE(warnings[0].find("tex.png"), std::string::npos) << warnings[0];
}

TEST(ReadTexturedModel, MalformedAccessorsAreErrorsNamingMeshPrimitiveAndAccessor) {
    vktex::test::TempDir dir;
    Builder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    const int idx = b.indices({0, 1, 9});
    b.primitive(pos, idx);
    b.scene({b.node(0)});
    const fs::path file = save(b.model, dir.path() / "bad.glb");
    std::string msg = readError(file);
    EXPECT_NE(msg.find(file.string() + ": mesh 0 primitive 0: indices accessor 1: index 9 at position 2 out of "
                                       "range (3 vertices)"),
              std::string::npos)
        << msg;

    b.model.accessors[size_t(idx)].count = 40;  // past the end of its view
    msg = readError(save(b.model, dir.path() / "short.glb"));
    EXPECT_NE(msg.find("mesh 0 primitive 0: indices accessor 1: offset 0 + 40 elements of stride 2 exceed bufferView 1 "
                       "(6 bytes)"),
              std::string::npos)
        << msg;

    Builder c;
    tinygltf::Primitive& p = c.primitive(c.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), c.indices({0, 1, 2}));
    p.attributes["NORMAL"] = c.add(std::vector<float>{0, 0, 1}, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
    c.scene({c.node(0)});
    msg = readError(save(c.model, dir.path() / "normals.glb"));
    EXPECT_NE(msg.find("NORMAL accessor 2: has 1 elements, POSITION has 3"), std::string::npos) << msg;
}

TEST(ReadTexturedModel, SharedSceneGroundTruthMatchesLoadMesh) {
    const fs::path scene = vktex::test::sharedScene("facade");
    if (scene.empty() || !fs::exists(scene / "gt.glb")) GTEST_SKIP() << "shared scene facade not available";
    const TexturedModel m = vktex::readTexturedModel(scene / "gt.glb");
    const vktex::Mesh mesh = vktex::loadMesh(scene / "gt.glb");
    ASSERT_EQ(m.positions.size(), mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); i += 97) expectWorld(m, i, mesh.positions[i]);
    ASSERT_EQ(m.primitives.size(), 1u);
    EXPECT_GE(m.primitives[0].indices.size(), 3 * mesh.faces.size());  // loadMesh drops degenerate faces
    ASSERT_EQ(m.pages.size(), 1u);
    EXPECT_GT(m.pages[0].width, 1);
    for (const glm::vec3& n : m.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
}
