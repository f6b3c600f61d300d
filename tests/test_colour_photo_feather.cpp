// Feathering where the photo changes inside a chart
// (engine/colour/photo_switch_feather.h), on hand-made pages.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "colour/photo_switch_feather.h"
#include "support/error_text.h"
#include "texel_sample_shared.h"

namespace vktex {
namespace {

constexpr int kW = 32, kH = 16;

// One face (owner 1) over the page, candidates photo 5 then photo 7: the left
// half sampled from photo 5 (rank 0) in grey `left`, the right half from
// photo 7 (rank 1) in grey `right`.
struct Page {
    std::vector<uint32_t> owner = std::vector<uint32_t>(kW * kH, 1u);
    std::vector<uint32_t> texels;
    TexelCandidates sampled{{0, 2}, {5, 7}};
    std::vector<uint32_t> charts{0};
    Page(int left, int right) {
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const uint32_t v = uint32_t(x < kW / 2 ? left : right);
                const uint32_t code = shader::texelCode(true, x < kW / 2 ? 0u : 1u);
                texels.push_back(v | v << 8 | v << 16 | code << 24);
            }
    }
    int grey(int x, int y) const { return int(texels[size_t(y) * kW + x] & 255u); }
    PhotoFeatherReport feather(const FeatherArea& area = {}, PhotoFeatherOptions o = {}) {
        PhotoFeatherReport r;
        featherPhotoSwitches(owner, kW, texels, sampled, charts, area, o, r);
        return r;
    }
};

TEST(PhotoFeather, EachSideMeetsTheOtherHalfwayAndFadesOverTheBand) {
    Page page(100, 120);
    const PhotoFeatherReport r = page.feather();
    EXPECT_EQ(r.switch_pairs, size_t(kH));
    EXPECT_EQ(r.offsets_applied, 1u);
    for (int y = 0; y < kH; ++y) {
        // Offset 20: +10 on photo 5's side at the switch, -10 on photo 7's,
        // times 1 - k / 9 at k texels from it.
        EXPECT_EQ(page.grey(15, y), 110);
        EXPECT_EQ(page.grey(16, y), 110);
        EXPECT_EQ(page.grey(14, y), 109);  // 100 + 10 * 8 / 9
        EXPECT_EQ(page.grey(17, y), 111);
        EXPECT_EQ(page.grey(7, y), 101);   // k = 8: 100 + 10 / 9
        EXPECT_EQ(page.grey(6, y), 100);   // beyond the band
        EXPECT_EQ(page.grey(25, y), 120);
        EXPECT_EQ(page.texels[size_t(y) * kW + 20] >> 24, shader::texelCode(true, 1));  // codes kept
    }
    EXPECT_EQ(r.texels_changed, size_t(kH) * 18);
}

TEST(PhotoFeather, ContentThatDiffersIsNotAnOffsetAndOnlyTheAreaIsTouched) {
    Page content(60, 200);  // 140 levels apart: another surface, not a colour offset
    const PhotoFeatherReport r = content.feather();
    EXPECT_EQ(r.offsets_skipped, 1u);
    EXPECT_EQ(r.texels_changed, 0u);
    Page outside(100, 120);
    FeatherArea area{kW / 4, std::vector<uint8_t>(size_t(kW / 4) * (kH / 4), 0)};
    EXPECT_EQ(outside.feather(area).texels_changed, 0u);
    area.blocks[3] = 1;  // block (3, 0): texels x 12..15, y 0..3 hold switch pairs
    const PhotoFeatherReport some = outside.feather(area);
    EXPECT_EQ(some.switch_pairs, 4u);
    EXPECT_EQ(some.offsets_skipped, 1u);  // 4 pairs: fewer than min_pairs
    PhotoFeatherOptions few;
    few.min_pairs = 4;
    Page again(100, 120);
    EXPECT_GT(again.feather(area, few).texels_changed, 0u);
    EXPECT_EQ(again.grey(15, 3), 110);   // a switch of the area
    EXPECT_EQ(again.grey(15, 8), 104);   // 5 rings down from it: 100 + 10 * 4 / 9
    EXPECT_EQ(again.grey(15, 12), 100);  // 9 rings: beyond the band
}

TEST(PhotoFeather, BadOptionsAndSizesAreErrors) {
    Page page(100, 120);
    PhotoFeatherOptions o;
    o.band = 65;
    EXPECT_EQ(test::errorOf([&] { page.feather({}, o); }), "photo feathering: the band is 65 texels; expected 0 .. 64");
    page.owner.pop_back();
    EXPECT_EQ(test::errorOf([&] { page.feather(); }),
              "photo feathering: the owner map and the texels do not match the page width");
}

}  // namespace
}  // namespace vktex
