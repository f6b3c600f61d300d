// `vktex texture` end to end on the embedded sample (real photos, real mesh),
// and its argument errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "scene/textured_model_read.h"
#include "support/cli_run.h"

namespace vktex {
namespace {

namespace fs = std::filesystem;

const fs::path kSample = fs::path(VKTEX_TEST_DATA_DIR) / "sceaux_small";

std::string readText(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(CliTexture, TexturesTheEmbeddedSampleWithValidation) {
    test::TempDir tmp;
    const fs::path out = tmp.path() / "sample.glb", report = tmp.path() / "report.json";
    const test::CliResult r = test::runCli({"texture", "--scene", kSample.string(), "--mesh",
                                            (kSample / "scene_mesh.ply").string(), "--out", out.string(), "--report",
                                            report.string(), "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, out.string() + "\n");
    EXPECT_NE(r.err.find("faces: "), std::string::npos) << r.err;
    const TexturedModel model = readTexturedModel(out);
    size_t triangles = 0;
    for (const auto& p : model.primitives) triangles += p.indices.size() / 3;
    EXPECT_EQ(triangles, 14709u);
    for (const glm::vec2& uv : model.uvs) {
        ASSERT_GE(uv.x, 0.0f);
        ASSERT_LE(uv.x, 1.0f);
        ASSERT_GE(uv.y, 0.0f);
        ASSERT_LE(uv.y, 1.0f);
    }
    const std::string json = readText(report);
    for (const char* key : {"\"textured\"", "\"untextured\"", "\"charts\"", "\"pages\"", "\"stages\"",
                            "\"peak_memory_mb\"", "\"texel sampling\""})
        EXPECT_NE(json.find(key), std::string::npos) << key;
}

TEST(CliTexture, ExcludedPhotoIsNotSampled) {
    test::TempDir tmp;
    const fs::path report = tmp.path() / "report.json";
    const test::CliResult r = test::runCli({"texture", "--scene", kSample.string(), "--mesh",
                                            (kSample / "scene_mesh.ply").string(), "--out",
                                            (tmp.path() / "x.glb").string(), "--report", report.string(),
                                            "--exclude-photo", "00005.jpg", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string json = readText(report);
    const size_t at = json.find("\"name\": \"00005.jpg\"");
    ASSERT_NE(at, std::string::npos) << json;
    EXPECT_NE(json.find("\"faces_chosen\": 0", at), std::string::npos);
    EXPECT_LT(json.find("\"sampled\": false", at), json.find("\"name\"", at + 10));
}

TEST(CliTexture, VertexMethodTransfersAffinelyByDefault) {
    test::TempDir tmp;
    const fs::path report = tmp.path() / "r.json";
    const test::CliResult r = test::runCli({"texture", "--scene", kSample.string(), "--mesh",
                                            (kSample / "scene_mesh.ply").string(), "--out",
                                            (tmp.path() / "x.glb").string(), "--report", report.string(),
                                            "--visibility", "vertex", "--validate", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string json = readText(report);
    EXPECT_NE(json.find("\"visibility_method\": \"vertex\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"texel_transfer\": \"affine\""), std::string::npos) << json;
    EXPECT_TRUE(fs::exists(tmp.path() / "x.glb"));
}

TEST(CliTexture, ArgumentErrorsAreSpecific) {
    test::TempDir tmp;
    const std::string mesh = (kSample / "scene_mesh.ply").string();
    const std::string out = (tmp.path() / "x.glb").string();
    test::CliResult r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out,
                                      "--visibility", "splat"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("--visibility expects one of vertex, threshold, zbuffer, raycast; got 'splat'"),
              std::string::npos)
        << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out, "--transfer", "bent"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--transfer expects 'affine' or 'rectified', got 'bent'"), std::string::npos) << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out, "--depth-tolerance", "-1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--depth-tolerance expects pixels >= 0, got -1"), std::string::npos) << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out, "--data-term", "sharp"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("sharp"), std::string::npos) << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", (tmp.path() / "none.ply").string(), "--out",
                      out});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("none.ply"), std::string::npos) << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out, "--exclude-photo",
                      "nope.jpg"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("nope.jpg"), std::string::npos) << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out, "--consistency-tolerance",
                      "0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--consistency-tolerance expects a log-RGB distance in (0, 4], got 0"), std::string::npos)
        << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out, "--misregistration", "20"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--misregistration expects 0 .. 16 pixels, got 20"), std::string::npos) << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out, "--feather", "-1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--feather expects 0 .. 64 texels, got -1"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

// Issue 18, defect 2: a mesh that no photo sees (here far from every camera,
// as a mesh in another coordinate frame would be) is an error, and no model is
// written; an older one stays.
TEST(CliTexture, AMeshNoPhotoSeesIsAnErrorAndWritesNothing) {
    test::TempDir tmp;
    const fs::path mesh = tmp.path() / "far.ply", out = tmp.path() / "far.glb";
    std::ofstream(mesh) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                           "100000 100000 100000\n100001 100000 100000\n100000 100001 100000\n3 0 1 2\n";
    std::ofstream(out) << "older";
    const test::CliResult r =
        test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh.string(), "--out", out.string(), "--validate"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("no photo textured any part of the mesh (1 faces, 11 photos found)"), std::string::npos)
        << r.err;
    EXPECT_EQ(readText(out), "older");
}

// Issue 18, defect 8: a folder at --out's name, and a --report whose folder is
// missing, were found only after all the work (the model already written in
// the second case). Both are errors before any work now, and nothing is written.
TEST(CliTexture, OutputPlacesAreCheckedBeforeAnyWork) {
    test::TempDir tmp;
    const std::string mesh = (kSample / "scene_mesh.ply").string();
    fs::create_directories(tmp.path() / "d.glb");
    test::CliResult r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out",
                                      (tmp.path() / "d.glb").string()});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("output " + (tmp.path() / "d.glb").string() + " is a folder; expected a file name"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("visibility"), std::string::npos) << r.err;  // no stage ran
    const fs::path out = tmp.path() / "x.glb", report = tmp.path() / "none" / "r.json";
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", out.string(), "--report",
                      report.string()});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("--report " + report.string() + ": folder " + (tmp.path() / "none").string() +
                         " does not exist"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(out));
}

// Issue 18, defect 5: an output that is an input or another output is a
// usage error before any work, and nothing is overwritten.
TEST(CliTexture, AnOutputThatIsAnInputOrAnotherOutputIsRefused) {
    test::TempDir tmp;
    const fs::path mesh = tmp.path() / "mesh.ply", out = tmp.path() / "x.glb";
    fs::copy_file(kSample / "scene_mesh.ply", mesh);
    const std::string before = readText(mesh);
    test::CliResult r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh.string(), "--out",
                                      (tmp.path() / "." / "mesh.ply").string()});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("is the same file as --mesh"), std::string::npos) << r.err;
    EXPECT_EQ(readText(mesh), before);
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh.string(), "--out", out.string(), "--report",
                      out.string()});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--report " + out.string() + " is the same file as --out"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

// The per-texel consistency test on the embedded sample: the same model
// whatever the number of lavapipe threads (the evidence slots are each
// written once, the consensus is integers), and its report.
TEST(CliTexture, TheConsistencyTestGivesTheSameModelOnOneThreadOrThree) {
    test::TempDir tmp;
    const std::string mesh = (kSample / "scene_mesh.ply").string();
    const fs::path one = tmp.path() / "one.glb", three = tmp.path() / "three.glb", report = tmp.path() / "r.json";
    test::CliResult r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", one.string(),
                                      "--report", report.string(), "--quiet", "--validate"},
                                     {"LP_NUM_THREADS=1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::runCli({"texture", "--scene", kSample.string(), "--mesh", mesh, "--out", three.string(), "--quiet",
                      "--validate"},
                     {"LP_NUM_THREADS=3"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string a = readText(one), b = readText(three);
    EXPECT_GT(a.size(), 100000u);
    EXPECT_TRUE(a == b);
    const std::string json = readText(report);
    for (const char* key : {"\"texel_consistency\"", "\"changed_per_photo\"", "\"unverified_texels\"",
                            "\"disagreement_share\"", "\"texel consistency\"", "\"feather\"", "\"switch_pairs\""})
        EXPECT_NE(json.find(key), std::string::npos) << key;
}

}  // namespace
}  // namespace vktex
