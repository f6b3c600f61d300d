// GLB output: a small two-page model far from the world origin is written,
// then read back twice, with tinygltf directly (what other tools see: layout,
// frame, material flags) and with readTexturedModel (the round trip). Broken
// models and unwritable targets must leave no file behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "core/error.h"
#include "output/gltf_writer.h"
#include "scene/photo.h"
#include "scene/textured_model_read.h"
#include "support/cli_run.h"

namespace fs = std::filesystem;
using vktex::Error;
using vktex::TexturedModel;

namespace {

const glm::dvec3 kOrigin(500000.0, 5400000.0, 300.0);  // UTM-like

vktex::RgbImage pattern(int w, int h, int seed) {
    vktex::RgbImage img{w, h, {}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            img.rgb.push_back(static_cast<uint8_t>((x * 255) / std::max(1, w - 1)));
            img.rgb.push_back(static_cast<uint8_t>((y * 255) / std::max(1, h - 1)));
            img.rgb.push_back(static_cast<uint8_t>((seed * 40 + x + y) % 256));
        }
    return img;
}

// A quad (two triangles) on page 0 and a triangle on page 1.
TexturedModel sampleModel() {
    TexturedModel m;
    m.origin = kOrigin;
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

// Keeps the encoded bytes of every image as they are (mimeType is set by tinygltf).
bool keepBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
               int size, void*) {
    image->image.assign(bytes, bytes + size);
    return true;
}

tinygltf::Model loadRaw(const fs::path& path) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keepBytes, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    EXPECT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path.string())) << err;
    return model;
}

template <class T>
std::vector<T> accessorData(const tinygltf::Model& m, int index) {
    const tinygltf::Accessor& a = m.accessors.at(size_t(index));
    const tinygltf::BufferView& v = m.bufferViews.at(size_t(a.bufferView));
    EXPECT_EQ(v.byteStride, 0u);
    std::vector<T> out(a.count);
    const unsigned char* p = m.buffers.at(size_t(v.buffer)).data.data() + v.byteOffset + a.byteOffset;
    EXPECT_LE(a.byteOffset + a.count * sizeof(T), v.byteLength);
    std::memcpy(out.data(), p, a.count * sizeof(T));
    return out;
}

// Decodes encoded image bytes through a file and the engine's photo loader.
vktex::Photo decode(const std::vector<unsigned char>& bytes, const fs::path& file) {
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                static_cast<std::streamsize>(bytes.size()));
    return vktex::loadPhoto(file);
}

int maxDifference(const vktex::Photo& photo, const vktex::RgbImage& page) {
    EXPECT_EQ(photo.width, page.width);
    EXPECT_EQ(photo.height, page.height);
    int worst = 0;
    for (size_t i = 0; i < size_t(page.width * page.height); ++i)
        for (size_t c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(int(photo.rgba8.at(4 * i + c)) - int(page.rgb[3 * i + c])));
    return worst;
}

std::vector<fs::path> listing(const fs::path& dir) {
    std::vector<fs::path> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
}

std::string contents(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST(GlbWriter, TinygltfSeesYUpLayoutWithUnlitDoubleSidedMaterials) {
    vktex::test::TempDir dir;
    const TexturedModel model = sampleModel();
    const fs::path file = dir.path() / "model.glb";
    vktex::writeGlb(file, model);
    EXPECT_EQ(listing(dir.path()), std::vector<fs::path>{"model.glb"});  // no temporary left
    const tinygltf::Model g = loadRaw(file);

    EXPECT_EQ(g.asset.generator, "vktex test");
    EXPECT_NE(std::find(g.extensionsUsed.begin(), g.extensionsUsed.end(), "KHR_materials_unlit"),
              g.extensionsUsed.end());
    ASSERT_EQ(g.nodes.size(), 1u);
    // The origin, Y-up, exactly (doubles in the JSON).
    EXPECT_EQ(g.nodes[0].translation, (std::vector<double>{500000.0, 300.0, -5400000.0}));
    ASSERT_EQ(g.meshes.size(), 1u);
    ASSERT_EQ(g.meshes[0].primitives.size(), 2u);
    ASSERT_EQ(g.materials.size(), 2u);
    ASSERT_EQ(g.samplers.size(), 1u);
    EXPECT_EQ(g.samplers[0].magFilter, TINYGLTF_TEXTURE_FILTER_LINEAR);
    EXPECT_EQ(g.samplers[0].minFilter, TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR);
    EXPECT_EQ(g.samplers[0].wrapS, TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
    EXPECT_EQ(g.samplers[0].wrapT, TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
    for (size_t k = 0; k < 2; ++k) {
        const tinygltf::Primitive& prim = g.meshes[0].primitives[k];
        EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
        ASSERT_EQ(prim.material, int(k));
        const tinygltf::Material& mat = g.materials[k];
        EXPECT_TRUE(mat.doubleSided);
        EXPECT_EQ(mat.extensions.count("KHR_materials_unlit"), 1u);
        const int tex = mat.pbrMetallicRoughness.baseColorTexture.index;
        ASSERT_GE(tex, 0);
        EXPECT_EQ(g.textures.at(size_t(tex)).sampler, 0);
        const tinygltf::Image& img = g.images.at(size_t(g.textures[size_t(tex)].source));
        EXPECT_EQ(img.mimeType, "image/png");
        EXPECT_GE(img.bufferView, 0);
        EXPECT_EQ(maxDifference(decode(img.image, dir.path() / "page.png"), model.pages[k]), 0);  // PNG: exact
        EXPECT_EQ(accessorData<uint32_t>(g, prim.indices), model.primitives[k].indices);
    }

    const tinygltf::Primitive& prim = g.meshes[0].primitives[0];
    const std::vector<glm::vec3> pos = accessorData<glm::vec3>(g, prim.attributes.at("POSITION"));
    const std::vector<glm::vec3> nrm = accessorData<glm::vec3>(g, prim.attributes.at("NORMAL"));
    const std::vector<glm::vec2> uv = accessorData<glm::vec2>(g, prim.attributes.at("TEXCOORD_0"));
    ASSERT_EQ(pos.size(), model.positions.size());
    // World (x, y, z) -> glTF (x, z, -y), on a known point and on all of them.
    EXPECT_EQ(pos[0], glm::vec3(1.5f, 0.125f, 2.25f));
    for (size_t i = 0; i < pos.size(); ++i) {
        const glm::vec3& p = model.positions[i];
        const glm::vec3& n = model.normals[i];
        EXPECT_EQ(pos[i], glm::vec3(p.x, p.z, -p.y)) << i;
        EXPECT_EQ(nrm[i], glm::vec3(n.x, n.z, -n.y)) << i;
        EXPECT_EQ(uv[i], model.uvs[i]) << i;
    }
    const tinygltf::Accessor& pa = g.accessors.at(size_t(prim.attributes.at("POSITION")));
    EXPECT_EQ(pa.minValues, (std::vector<double>{-4.0, 0.125, -1.5}));
    EXPECT_EQ(pa.maxValues, (std::vector<double>{3.0, 3.0, 2.25}));
}

TEST(GlbWriter, ReadTexturedModelRoundTrips) {
    vktex::test::TempDir dir;
    const TexturedModel model = sampleModel();
    const fs::path file = dir.path() / "model.glb";
    vktex::writeGlb(file, model);
    const TexturedModel back = vktex::readTexturedModel(file);

    EXPECT_EQ(back.generator, "vktex test");
    ASSERT_EQ(back.positions.size(), model.positions.size());
    ASSERT_EQ(back.normals.size(), model.normals.size());
    for (size_t i = 0; i < model.positions.size(); ++i) {
        const glm::dvec3 want = model.origin + glm::dvec3(model.positions[i]);
        const glm::dvec3 got = back.origin + glm::dvec3(back.positions[i]);
        // The relative floats are re-based on another origin: float rounding only.
        EXPECT_NEAR(got.x, want.x, 1e-5) << i;
        EXPECT_NEAR(got.y, want.y, 1e-5) << i;
        EXPECT_NEAR(got.z, want.z, 1e-5) << i;
        EXPECT_NEAR(glm::distance(back.normals[i], model.normals[i]), 0.0f, 1e-6f) << i;
        EXPECT_EQ(back.uvs[i], model.uvs[i]) << i;
    }
    ASSERT_EQ(back.primitives.size(), 2u);
    for (size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(back.primitives[k].page, model.primitives[k].page);
        EXPECT_EQ(back.primitives[k].indices, model.primitives[k].indices);
    }
    ASSERT_EQ(back.pages.size(), 2u);
    for (size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(back.pages[k].width, model.pages[k].width);
        EXPECT_EQ(back.pages[k].height, model.pages[k].height);
        EXPECT_EQ(back.pages[k].rgb, model.pages[k].rgb);
    }
}

TEST(GlbWriter, SameModelSameBytes) {
    vktex::test::TempDir dir;
    TexturedModel model = sampleModel();
    for (int k = 0; k < 6; ++k) model.pages.push_back(pattern(64, 32, k));  // pages encode in parallel
    vktex::writeGlb(dir.path() / "a.glb", model);
    vktex::writeGlb(dir.path() / "b.glb", model);
    const std::string a = contents(dir.path() / "a.glb");
    EXPECT_GT(a.size(), 1000u);
    EXPECT_EQ(a, contents(dir.path() / "b.glb"));
}

TEST(GlbWriter, JpegPagesAreCloseAndTagged) {
    vktex::test::TempDir dir;
    TexturedModel model = sampleModel();
    model.pages = {pattern(32, 16, 0), pattern(16, 16, 2)};  // smooth: JPEG keeps it close
    const fs::path file = dir.path() / "model.glb";
    vktex::writeGlb(file, model, {vktex::AtlasFormat::Jpeg, 95});
    const tinygltf::Model g = loadRaw(file);
    ASSERT_EQ(g.images.size(), 2u);
    EXPECT_EQ(g.images[0].mimeType, "image/jpeg");
    const TexturedModel back = vktex::readTexturedModel(file);
    ASSERT_EQ(back.pages.size(), 2u);
    for (size_t k = 0; k < 2; ++k) {
        EXPECT_LE(maxDifference(decode(g.images[k].image, dir.path() / "page.jpg"), model.pages[k]), 12) << k;
        ASSERT_EQ(back.pages[k].rgb.size(), model.pages[k].rgb.size());
        int worst = 0;
        for (size_t i = 0; i < back.pages[k].rgb.size(); ++i)
            worst = std::max(worst, std::abs(int(back.pages[k].rgb[i]) - int(model.pages[k].rgb[i])));
        EXPECT_LE(worst, 12) << k;
        EXPECT_GT(worst, 0) << k;  // it really is lossy JPEG, not PNG
    }
}

TEST(GlbWriter, TruncatedOrCorruptedFilesAreReadErrors) {
    vktex::test::TempDir dir;
    const fs::path good = dir.path() / "model.glb";
    vktex::writeGlb(good, sampleModel());
    const std::string bytes = contents(good);
    const fs::path bad = dir.path() / "bad.glb";
    for (size_t keep : {size_t{0}, size_t{11}, size_t{20}, size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
        std::ofstream(bad, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(keep));
        try {
            vktex::readTexturedModel(bad);
            ADD_FAILURE() << "no error for " << keep << " of " << bytes.size() << " bytes";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
        }
    }
    // The last page's PNG ends the binary chunk: garbage over its tail.
    std::string corrupt = bytes;
    std::fill(corrupt.end() - 24, corrupt.end() - 4, '\x5a');
    std::ofstream(bad, std::ios::binary | std::ios::trunc).write(corrupt.data(), std::streamsize(corrupt.size()));
    try {
        vktex::readTexturedModel(bad);
        ADD_FAILURE() << "no error for a corrupted image";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(bad.string() + ": image 1: "), std::string::npos) << e.what();
    }
}

TEST(GlbWriter, InvalidModelIsRefusedAndNothingWritten) {
    vktex::test::TempDir dir;
    TexturedModel model = sampleModel();
    model.primitives[1].indices[2] = 9;
    const fs::path file = dir.path() / "bad.glb";
    try {
        vktex::writeGlb(file, model);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
        EXPECT_NE(msg.find("primitive 1: index 9 at position 2 out of range (7 vertices)"), std::string::npos) << msg;
    }
    EXPECT_TRUE(listing(dir.path()).empty());

    model = sampleModel();
    model.primitives[0].page = 2;
    EXPECT_THROW(vktex::writeGlb(file, model), Error);
    model = sampleModel();
    model.primitives = {{0, {}}};
    try {
        vktex::writeGlb(file, model);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("without triangles"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(GlbWriter, MissingDirectoryIsAnErrorNamingThePath) {
    vktex::test::TempDir dir;
    const fs::path file = dir.path() / "no" / "such" / "model.glb";
    try {
        vktex::writeGlb(file, sampleModel());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
    EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(GlbWriter, FailedWriteKeepsTheOlderFile) {
    vktex::test::TempDir dir;
    const fs::path file = dir.path() / "model.glb";
    std::ofstream(file) << "older model";
    TexturedModel bad = sampleModel();
    bad.positions[3].x = std::nanf("");
    EXPECT_THROW(vktex::writeGlb(file, bad), Error);
    EXPECT_THROW(vktex::writeGlb(file, sampleModel(), {vktex::AtlasFormat::Jpeg, 0}), Error);  // quality 1..100
    EXPECT_EQ(contents(file), "older model");
    EXPECT_EQ(listing(dir.path()), std::vector<fs::path>{"model.glb"});

    // A failure after the temporary was written: the target is a directory,
    // so the final rename fails; the temporary must be gone.
    const fs::path blocked = dir.path() / "blocked.glb";
    fs::create_directory(blocked);
    std::ofstream(blocked / "keep") << "x";
    try {
        vktex::writeGlb(blocked, sampleModel());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(blocked.string()), std::string::npos) << e.what();
    }
    EXPECT_EQ(listing(dir.path()), (std::vector<fs::path>{"blocked.glb", "model.glb"}));
    EXPECT_EQ(listing(blocked), std::vector<fs::path>{"keep"});
}
