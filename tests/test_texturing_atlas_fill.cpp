// finishAtlasPage and diffuseFaceColours (texturing/atlas_fill.h): holes
// filled by diffusion (uniform, gradient, rounding), the face-colour
// remainder, exact dilation rings, background, alpha codes, bad input; face
// colour diffusion ring by ring, components without a known face.
#include <array>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "texturing/atlas_fill.h"

namespace vktex {
namespace {

using Rgb = std::array<uint8_t, 3>;

uint32_t texel(Rgb c, uint8_t alpha) {
    return c[0] | static_cast<uint32_t>(c[1]) << 8 | static_cast<uint32_t>(c[2]) << 16 |
           static_cast<uint32_t>(alpha) << 24;
}

// A page whose texels are all owned by face 0 unless set otherwise.
struct Page {
    AtlasPageMap map;
    std::vector<uint32_t> texels;
    Page(int w, int h, uint32_t fill) {
        map.width = w;
        map.height = h;
        map.owner.assign(static_cast<size_t>(w) * h, 1);
        map.gutter.assign(map.owner.size(), false);
        texels.assign(map.owner.size(), fill);
    }
    void set(int x, int y, uint32_t t, uint32_t owner = 1) {
        texels[static_cast<size_t>(y) * map.width + x] = t;
        map.owner[static_cast<size_t>(y) * map.width + x] = owner;
    }
    void makeFree(int x, int y) { set(x, y, 0, AtlasPageMap::kFree); }
};

Rgb at(const RgbImage& im, int x, int y) {
    const size_t i = 3 * (static_cast<size_t>(y) * im.width + x);
    return {im.rgb[i], im.rgb[i + 1], im.rgb[i + 2]};
}

constexpr uint32_t kHole = kAlphaUnsampled << 24;  // owned, unsampled (colour bits ignored)

std::string errorOf(const Page& p, const std::vector<glm::vec3>& colours, const AtlasFillOptions& o) {
    AtlasFillReport r;
    try {
        finishAtlasPage(p.texels, p.map, colours, o, r);
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

TEST(AtlasFill, HoleInUniformAreaTakesItsColour) {
    const Rgb c{100, 150, 200};
    Page p(7, 7, texel(c, kAlphaSampled));
    for (int y = 2; y <= 4; ++y)
        for (int x = 2; x <= 4; ++x) p.set(x, y, kHole | 0x123456);
    AtlasFillReport r;
    const RgbImage im = finishAtlasPage(p.texels, p.map, {glm::vec3(0.0f)}, {}, r);
    ASSERT_EQ(im.width, 7);
    ASSERT_EQ(im.height, 7);
    ASSERT_EQ(im.rgb.size(), 3u * 49);
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 7; ++x) EXPECT_EQ(at(im, x, y), c) << x << "," << y;
    EXPECT_EQ(r.sampled_texels, 40u);
    EXPECT_EQ(r.hole_texels, 9u);
    EXPECT_EQ(r.face_colour_texels, 0u);
    EXPECT_EQ(r.dilated_texels, 0u);
}

TEST(AtlasFill, GradientHoleGetsIntermediateValues) {
    // One row: 0, hole x5, 240. Sweep 1 fills x1 (0) and x5 (240), sweep 2
    // x2 and x4, sweep 3 x3 from both sides: 120.
    Page p(7, 1, kHole);
    p.set(0, 0, texel({0, 10, 20}, kAlphaSampled));
    p.set(6, 0, texel({240, 30, 21}, 255));  // any alpha >= kAlphaSampled is a sample
    AtlasFillReport r;
    const RgbImage im = finishAtlasPage(p.texels, p.map, {glm::vec3(1.0f)}, {}, r);
    const Rgb expected[7] = {{0, 10, 20}, {0, 10, 20}, {0, 10, 20}, {120, 20, 21},
                             {240, 30, 21}, {240, 30, 21}, {240, 30, 21}};
    for (int x = 0; x < 7; ++x) EXPECT_EQ(at(im, x, 0), expected[x]) << x;
    EXPECT_EQ(r.hole_texels, 5u);
    EXPECT_EQ(r.sampled_texels, 2u);
}

TEST(AtlasFill, HoleTakesTheRoundedMeanOfItsNeighbours) {
    // Centre hole: left 0, right 201, up 100, down 100 -> (401 + 2) / 4 = 100;
    // green 1, 2, 2, 2 -> (7 + 2) / 4 = 2. The corners (diagonals) do not count.
    Page p(3, 3, texel({255, 255, 255}, kAlphaSampled));
    p.set(0, 1, texel({0, 1, 0}, kAlphaSampled));
    p.set(2, 1, texel({201, 2, 0}, kAlphaSampled));
    p.set(1, 0, texel({100, 2, 0}, kAlphaSampled));
    p.set(1, 2, texel({100, 2, 3}, kAlphaSampled));
    p.set(1, 1, kHole);
    AtlasFillReport r;
    const RgbImage im = finishAtlasPage(p.texels, p.map, {glm::vec3(0.0f)}, {}, r);
    EXPECT_EQ(at(im, 1, 1), (Rgb{100, 2, 1}));
}

TEST(AtlasFill, UnreachableHolesTakeTheirFaceColour) {
    // x 0..1: a sampled texel and a hole (diffused); x 2: free; x 3..5: holes
    // of faces 1 and 2 with no sample around (face colours).
    Page p(6, 1, kHole);
    p.set(0, 0, texel({9, 8, 7}, kAlphaSampled));
    p.makeFree(2, 0);
    p.set(3, 0, kHole, 2);
    p.set(4, 0, kHole, 3);
    p.set(5, 0, kHole, 3);
    const std::vector<glm::vec3> colours = {{0, 0, 0}, {1, 0, 0.5f}, {0.2f, 2.0f, -1.0f}};
    AtlasFillOptions o;
    o.dilate_rings = 0;
    o.background = {1, 2, 3};
    AtlasFillReport r;
    const RgbImage im = finishAtlasPage(p.texels, p.map, colours, o, r);
    EXPECT_EQ(at(im, 0, 0), (Rgb{9, 8, 7}));
    EXPECT_EQ(at(im, 1, 0), (Rgb{9, 8, 7}));
    EXPECT_EQ(at(im, 2, 0), (Rgb{1, 2, 3}));
    EXPECT_EQ(at(im, 3, 0), (Rgb{255, 0, 128}));  // 0.5 * 255 rounds to 128
    EXPECT_EQ(at(im, 4, 0), (Rgb{51, 255, 0}));   // clamped to 0..1
    EXPECT_EQ(at(im, 5, 0), (Rgb{51, 255, 0}));
    EXPECT_EQ(r.sampled_texels, 1u);
    EXPECT_EQ(r.hole_texels, 4u);
    EXPECT_EQ(r.face_colour_texels, 3u);
    EXPECT_EQ(r.dilated_texels, 0u);
}

TEST(AtlasFill, DilationRingsAreExactAndTheRestIsBackground) {
    // One sampled texel in the middle of a free 9x9 page: ring 1 is its four
    // 4-neighbours, ring 2 the 8 texels at 4-distance 2.
    const Rgb c{10, 20, 30}, bg{7, 8, 9};
    for (int rings : {0, 1, 2, 3}) {
        Page p(9, 9, 0);
        for (uint32_t& o : p.map.owner) o = AtlasPageMap::kFree;
        p.set(4, 4, texel(c, kAlphaSampled));
        AtlasFillOptions o;
        o.dilate_rings = rings;
        o.background = {bg[0], bg[1], bg[2]};
        AtlasFillReport r;
        const RgbImage im = finishAtlasPage(p.texels, p.map, {glm::vec3(0.0f)}, o, r);
        const size_t expected_dilated[4] = {0, 4, 12, 24};
        EXPECT_EQ(r.dilated_texels, expected_dilated[rings]) << rings;
        EXPECT_EQ(r.sampled_texels, 1u);
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 9; ++x) {
                const int d = std::abs(x - 4) + std::abs(y - 4);
                EXPECT_EQ(at(im, x, y), d <= rings ? c : bg) << rings << ": " << x << "," << y;
            }
    }
}

TEST(AtlasFill, DilationTakesTheMeanOfFilledNeighbours) {
    // Free texels between two charts: x 1 sees both, x 3 only the hole-filled x 4.
    Page p(5, 1, 0);
    p.set(0, 0, texel({0, 0, 0}, kAlphaSampled));
    p.makeFree(1, 0);
    p.set(2, 0, texel({100, 50, 251}, kAlphaSampled));
    p.makeFree(3, 0);
    p.set(4, 0, kHole, 1);
    AtlasFillOptions o;
    o.dilate_rings = 1;
    AtlasFillReport r;
    const RgbImage im = finishAtlasPage(p.texels, p.map, {glm::vec3(0.0f, 1.0f, 0.0f)}, o, r);
    EXPECT_EQ(at(im, 1, 0), (Rgb{50, 25, 126}));  // (251 + 1) / 2 = 126
    EXPECT_EQ(at(im, 3, 0), (Rgb{50, 153, 126}));  // x2 and x4 (face colour 0, 255, 0)
    EXPECT_EQ(at(im, 4, 0), (Rgb{0, 255, 0}));
    EXPECT_EQ(r.dilated_texels, 2u);
    EXPECT_EQ(r.face_colour_texels, 1u);
}

TEST(AtlasFill, BadInputIsNamed) {
    Page p(4, 2, texel({1, 1, 1}, kAlphaSampled));
    Page bad = p;
    bad.texels.pop_back();
    EXPECT_NE(errorOf(bad, {glm::vec3(0.0f)}, {}).find("expected 8 texels (4 x 2), got 7"), std::string::npos);
    bad = p;
    bad.map.owner.pop_back();
    EXPECT_NE(errorOf(bad, {glm::vec3(0.0f)}, {}).find("expected an owner map of 4 x 2 texels, got 7"),
              std::string::npos);
    AtlasFillOptions o;
    o.dilate_rings = -1;
    EXPECT_NE(errorOf(p, {glm::vec3(0.0f)}, o).find("dilate_rings: expected >= 0, got -1"), std::string::npos);
    // An unsampled texel that no sample reaches and whose owner is no face.
    bad = Page(4, 2, kHole);
    bad.map.owner[6] = 5;
    EXPECT_NE(errorOf(bad, {glm::vec3(0.0f)}, {}).find("texel (2, 1) is unsampled but its owner 5 is not a face"),
              std::string::npos)
        << errorOf(bad, {glm::vec3(0.0f)}, {});
}

TEST(DiffuseFaceColours, RingByRingAndComponentsWithoutKnownFaces) {
    // 0 (red) - 2 - 1 (blue); 2 - 3 - 4 - 5 - 0; 6 - 7 alone; 8 known, isolated.
    // Ring 1: 2 (from 0 and 1), 5 (from 0). Ring 2: 3 (from 2 only; 4 is in
    // the same ring), 4 (from 5 only). 6 and 7: fallback.
    const std::vector<std::vector<uint32_t>> nb = {{2, 5}, {2}, {0, 1, 3}, {2, 4}, {3, 5}, {0, 4}, {7}, {6}, {}};
    FaceAdjacency adj;
    adj.offsets.push_back(0);
    for (const auto& n : nb) {
        adj.neighbours.insert(adj.neighbours.end(), n.begin(), n.end());
        adj.offsets.push_back(static_cast<uint32_t>(adj.neighbours.size()));
    }
    std::vector<glm::vec3> colours(9, glm::vec3(9.0f));
    std::vector<uint8_t> known(9, 0);
    colours[0] = {1, 0, 0};
    colours[1] = {0, 0, 1};
    colours[8] = {0, 1, 0};
    known[0] = known[1] = known[8] = 1;
    const glm::vec3 fallback(0.25f);
    const std::vector<glm::vec3> out = diffuseFaceColours(adj, colours, known, fallback);
    ASSERT_EQ(out.size(), 9u);
    EXPECT_EQ(out[0], glm::vec3(1, 0, 0));
    EXPECT_EQ(out[1], glm::vec3(0, 0, 1));
    EXPECT_EQ(out[2], glm::vec3(0.5f, 0, 0.5f));
    EXPECT_EQ(out[3], glm::vec3(0.5f, 0, 0.5f));
    EXPECT_EQ(out[4], glm::vec3(1, 0, 0));
    EXPECT_EQ(out[5], glm::vec3(1, 0, 0));
    EXPECT_EQ(out[6], fallback);
    EXPECT_EQ(out[7], fallback);
    EXPECT_EQ(out[8], glm::vec3(0, 1, 0));
}

TEST(DiffuseFaceColours, BadInputIsNamed) {
    FaceAdjacency adj;
    adj.offsets = {0, 1, 2};
    adj.neighbours = {1, 0};
    const std::vector<glm::vec3> colours(2, glm::vec3(0.0f));
    auto errorOfDiffuse = [&](const FaceAdjacency& a, const std::vector<uint8_t>& known) {
        try {
            diffuseFaceColours(a, colours, known, glm::vec3(0.0f));
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(errorOfDiffuse(adj, {1, 0}), "no error");
    EXPECT_NE(errorOfDiffuse(adj, {1}).find("expected a known flag per face (2), got 1"), std::string::npos);
    FaceAdjacency bad = adj;
    bad.neighbours[1] = 9;
    EXPECT_NE(errorOfDiffuse(bad, {1, 0}).find("face 1: neighbour 9 out of range (2 faces)"), std::string::npos);
    bad = adj;
    bad.offsets.pop_back();
    EXPECT_NE(errorOfDiffuse(bad, {1, 0}).find("expected an adjacency of 2 faces"), std::string::npos);
}

}  // namespace
}  // namespace vktex
