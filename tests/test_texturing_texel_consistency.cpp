// The per-texel consistency test's rules on hand-made evidence
// (shaders/texel_consistency_shared.h, engine/texturing/texel_consistency.h):
// the vote per block, the pair rule, the speck and grow steps of the CPU
// reference, the block layout, the noise estimate and the error texts. The
// device's steps are checked against this reference in
// test_pipeline_texel_consistency.cpp (cpu_check).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "support/error_text.h"
#include "texel_consistency_shared.h"
#include "texturing/consensus_vote.h"
#include "texturing/photo_noise.h"
#include "texturing/texel_consistency.h"

namespace vktex {
namespace {

using shader::BlockSamples;
using shader::BlockVote;

constexpr int kBase = 77;  // 0.3 log units

// A slot word: RGB8 and a tolerance in kTauStep units.
uint32_t slot(int r, int g, int b, uint32_t tau_steps = 0) {
    return uint32_t(r) | (uint32_t(g) << 8) | (uint32_t(b) << 16) | (tau_steps << 24) | shader::kSlotPresent;
}

BlockSamples samples(const std::vector<uint32_t>& words) {
    const std::vector<uint32_t>& table = consistencyLogTable();
    BlockSamples s{};
    for (size_t i = 0; i < words.size(); ++i) {
        if ((words[i] & shader::kSlotPresent) == 0u) continue;
        s.r[i] = int(table[words[i] & 255u]);
        s.g[i] = int(table[(words[i] >> 8) & 255u]);
        s.b[i] = int(table[(words[i] >> 16) & 255u]);
        s.tau[i] = int((words[i] >> 24) & shader::kTauMax) * shader::kTauStep;
        s.present |= 1u << i;
        ++s.count;
    }
    return s;
}

TEST(TexelConsistencyVote, AMajorityRejectsTheOthers) {
    // Five photos: three see the wall (120, 90, 70) within noise, two see a
    // dark pole.
    const BlockVote v = shader::voteBlock(
        samples({slot(15, 15, 20), slot(120, 90, 70), slot(124, 92, 69), slot(20, 18, 22), slot(118, 88, 72)}), kBase);
    EXPECT_EQ(v.status, shader::kBlockConsensus);
    EXPECT_EQ(v.rejected, 0b01001u);
}

TEST(TexelConsistencyVote, EachStatusAsDefined) {
    EXPECT_EQ(shader::voteBlock(samples({}), kBase).status, shader::kBlockEmpty);
    EXPECT_EQ(shader::voteBlock(samples({slot(100, 100, 100)}), kBase).status, shader::kBlockUnverified);
    const BlockVote agree = shader::voteBlock(samples({slot(100, 100, 100), slot(108, 95, 100), slot(96, 104, 99)}), kBase);
    EXPECT_EQ(agree.status, shader::kBlockAgree);
    EXPECT_EQ(agree.rejected, 0u);
    EXPECT_EQ(shader::voteBlock(samples({slot(100, 100, 100), slot(20, 200, 20)}), kBase).status, shader::kBlockPair);
    // Two against two: no majority, nothing rejected.
    const BlockVote split = shader::voteBlock(
        samples({slot(100, 100, 100), slot(102, 99, 100), slot(20, 200, 20), slot(21, 198, 22)}), kBase);
    EXPECT_EQ(split.status, shader::kBlockSplit);
    EXPECT_EQ(split.rejected, 0u);
}

TEST(TexelConsistencyVote, TheSamplesOwnToleranceAbsorbsTextureDetail) {
    // A photo next to a strong edge, a little misregistered, sees 40 % darker:
    // outside the base tolerance, inside once its gradient tolerance counts.
    const std::vector<uint32_t> sharp = {slot(150, 150, 150), slot(152, 149, 151), slot(90, 90, 90)};
    EXPECT_EQ(shader::voteBlock(samples(sharp), kBase).rejected, 0b100u);
    const std::vector<uint32_t> tolerant = {slot(150, 150, 150, 100), slot(152, 149, 151, 100), slot(90, 90, 90, 100)};
    EXPECT_EQ(shader::voteBlock(samples(tolerant), kBase).status, shader::kBlockAgree);
}

TEST(TexelConsistencyVote, ExposureIsARatioSoDarkAndBrightWallsAreJudgedAlike) {
    // 15 % apart: agreed on a dark and on a bright surface alike; 40 % apart: on neither.
    EXPECT_EQ(shader::voteBlock(samples({slot(40, 40, 40), slot(46, 46, 46), slot(41, 40, 39)}), kBase).status,
              shader::kBlockAgree);
    EXPECT_EQ(shader::voteBlock(samples({slot(180, 180, 180), slot(207, 207, 207), slot(181, 180, 179)}), kBase).status,
              shader::kBlockAgree);
    EXPECT_EQ(shader::voteBlock(samples({slot(40, 40, 40), slot(56, 56, 56), slot(41, 40, 39)}), kBase).status,
              shader::kBlockConsensus);
    EXPECT_EQ(shader::voteBlock(samples({slot(180, 180, 180), slot(252, 252, 252), slot(181, 180, 179)}), kBase).status,
              shader::kBlockConsensus);
}

TEST(TexelConsistencyVote, TheHostsFastVoteEqualsTheSharedRule) {
    // Random blocks: clusters of near colours, outliers, missing slots, tolerances.
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> colour(0, 255), jitter(-12, 12), tau(0, 40), coin(0, 3);
    for (int trial = 0; trial < 20000; ++trial) {
        const int r = colour(rng), g = colour(rng), b = colour(rng);
        std::vector<uint32_t> words(shader::kConsistencySlots, 0u);
        for (uint32_t& w : words) {
            const int kind = coin(rng);
            if (kind == 0) continue;  // no sample
            const auto c = [&](int v) { return std::clamp(v + jitter(rng), 0, 255); };
            w = kind == 3 ? slot(colour(rng), colour(rng), colour(rng), uint32_t(tau(rng)))
                          : slot(c(r), c(g), c(b), uint32_t(tau(rng)));
        }
        uint32_t count = 0;
        const BlockVote fast = voteBlockFast(words, kBase, count);
        const BlockSamples s = samples(words);
        const BlockVote shared = shader::voteBlock(s, kBase);
        ASSERT_EQ(count, s.count) << "trial " << trial;
        ASSERT_EQ(fast.status, shared.status) << "trial " << trial;
        ASSERT_EQ(fast.rejected, shared.rejected) << "trial " << trial;
        if (s.count == 0) continue;
        ASSERT_EQ(fast.mode_r, shared.mode_r) << "trial " << trial;
        ASSERT_EQ(fast.mode_g, shared.mode_g) << "trial " << trial;
        ASSERT_EQ(fast.mode_b, shared.mode_b) << "trial " << trial;
    }
}

TEST(TexelConsistencyVote, APairKeepsThePhotoNearerItsNeighbours) {
    const BlockSamples s = samples({slot(100, 90, 80), slot(20, 220, 20)});
    const BlockVote wall = shader::voteBlock(samples({slot(101, 91, 79), slot(99, 90, 81), slot(100, 89, 80)}), kBase);
    EXPECT_EQ(shader::pairRejection(s, wall.mode_r, wall.mode_g, wall.mode_b), 0b10u);
    const BlockVote tag = shader::voteBlock(samples({slot(21, 219, 20), slot(20, 221, 21)}), kBase);
    EXPECT_EQ(shader::pairRejection(s, tag.mode_r, tag.mode_g, tag.mode_b), 0b01u);
}

// A 6 x 1 row of blocks, one face, one chart, photos 0..3 as slots 0..3.
struct Row {
    std::vector<uint32_t> offsets{0, 4}, photos{0, 1, 2, 3}, charts{0};
    TexelCandidates checked{offsets, photos};
    ConsistencyBlocks blocks;
    std::vector<uint32_t> slots;
    explicit Row(size_t n) {
        blocks.blocks_x = uint32_t(n);
        blocks.blocks_y = 1;
        blocks.reps.assign(n, (1u << 4) | 5u);  // face 0
        slots.assign(n * shader::kConsistencySlots, 0u);
    }
    void set(size_t block, const std::vector<uint32_t>& words) {
        for (size_t i = 0; i < words.size(); ++i) slots[block * shader::kConsistencySlots + i] = words[i];
    }
    BlockVerdicts resolve() const { return resolveConsistencyCpu(slots, blocks, ConsistencyFaces{&checked, &charts}, kBase); }
};

const uint32_t kWall = slot(120, 100, 80), kPole = slot(15, 15, 20);

TEST(TexelConsistencyResolve, ALoneRejectionIsASpeckAndADetectedRunGrowsByOneBlock) {
    Row row(8);
    for (size_t b = 0; b < 8; ++b) row.set(b, {kWall, kWall, kWall, kWall});
    row.set(1, {kPole, kWall, kWall, kWall});  // a speck: dropped
    row.set(4, {kWall, kPole, kWall, kWall});  // photo 1 in blocks 4, 5: kept, grown into 3 and 6
    row.set(5, {kWall, kPole, kWall, kWall});
    const BlockVerdicts v = row.resolve();
    const uint32_t expected[8] = {0, 0, 0, 0b10, 0b10, 0b10, 0b10, 0};
    for (size_t b = 0; b < 8; ++b) {
        EXPECT_EQ(shader::verdictRejected(v[b].y), expected[b]) << "block " << b;
        EXPECT_EQ(v[b].x, row.blocks.reps[b]);
    }
    EXPECT_EQ(shader::verdictStatus(v[1].y), shader::kBlockConsensus);  // the vote stays on record
    EXPECT_EQ(shader::verdictSamples(v[4].y), 4u);
}

TEST(TexelConsistencyResolve, GrowthNeverTakesABlocksLastPhoto) {
    Row row(3);
    row.set(0, {kPole, kWall, kWall, kWall});
    row.set(1, {kPole, kWall, kWall, kWall});
    row.set(2, {kWall});  // seen by photo 0 alone: it keeps it
    const BlockVerdicts v = row.resolve();
    EXPECT_EQ(shader::verdictRejected(v[0].y), 1u);
    EXPECT_EQ(shader::verdictRejected(v[2].y), 0u);
    EXPECT_EQ(shader::verdictStatus(v[2].y), shader::kBlockUnverified);
}

TEST(TexelConsistencyResolve, NeighbourhoodsStopAtChartBorders) {
    Row row(4);
    row.offsets = {0, 4, 8};
    row.photos = {0, 1, 2, 3, 0, 1, 2, 3};
    row.charts = {0, 1};
    row.checked = {row.offsets, row.photos};
    for (size_t b = 0; b < 4; ++b) row.set(b, {kPole, kWall, kWall, kWall});
    row.blocks.reps[2] = row.blocks.reps[3] = (2u << 4) | 5u;  // face 1, another chart
    row.set(3, {kWall, kWall, kWall, kWall});
    // Block 2 alone rejects photo 0 in its chart: a speck; blocks 0, 1 keep theirs.
    const BlockVerdicts v = row.resolve();
    EXPECT_EQ(shader::verdictRejected(v[0].y), 1u);
    EXPECT_EQ(shader::verdictRejected(v[1].y), 1u);
    EXPECT_EQ(shader::verdictRejected(v[2].y), 0u);
    EXPECT_EQ(shader::verdictRejected(v[3].y), 0u);
}

TEST(TexelConsistencyResolve, BadInputIsAnErrorNamingWhatWasExpected) {
    Row row(2);
    row.slots.pop_back();
    EXPECT_EQ(test::errorOf([&] { row.resolve(); }), "texel consistency: expected 16 evidence slots, got 15");
    EXPECT_EQ(test::errorOf([] { consensusBase(0.0); }),
              "texel consistency: the base tolerance is 0; expected a log-RGB distance in (0, 4] (default 0.3)");
    EXPECT_NE(test::errorOf([] { consensusBase(std::nan("")); }).find("the base tolerance is nan"), std::string::npos);
    Row mismatched(2);
    mismatched.charts.push_back(0);
    EXPECT_EQ(test::errorOf([&] { mismatched.resolve(); }),
              "texel consistency: expected candidate offsets and a chart for every face");
}

TEST(TexelConsistencyBlocks, TheRepresentativeIsTheOwnedTexelNearestTheCentre) {
    // A 6 x 5 page: face 7 owns everything but column 5 and the centre four
    // texels of block (0, 0), which face 3 owns except (2, 2).
    const int w = 6, h = 5;
    std::vector<uint32_t> owner(w * h, 8);
    for (int y = 0; y < h; ++y) owner[y * w + 5] = 0;
    owner[1 * w + 1] = owner[1 * w + 2] = owner[2 * w + 1] = 4;
    owner[2 * w + 2] = 0;
    const ConsistencyBlocks b = consistencyBlocks(owner.data(), w, h);
    ASSERT_EQ(b.blocks_x, 2u);
    ASSERT_EQ(b.blocks_y, 2u);
    EXPECT_EQ(b.reps[0], (4u << 4) | (1u * 4 + 1));  // (1, 1): the first of the centre four
    EXPECT_EQ(b.reps[1], (8u << 4) | (1u * 4 + 0));  // block (1, 0) covers x 4..5: (4, 1) is nearest its centre
    EXPECT_EQ(b.reps[2], (8u << 4) | (0u * 4 + 1));  // block (0, 1) covers row 4 only: (1, 4)
    EXPECT_EQ(b.reps[3], (8u << 4) | (0u * 4 + 0));  // (4, 4)
    std::vector<uint32_t> free(16, 0);
    EXPECT_EQ(consistencyBlocks(free.data(), 4, 4).reps[0], 0u);
}

TEST(PhotoNoise, MeasuresGaussianNoiseAndIgnoresEdgesAndMaskedPixels) {
    const int w = 400, h = 300;
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 3.0);
    std::vector<uint32_t> photo(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // Big squares of two grey levels: edges everywhere a noise
            // estimate by the mean would count.
            const int base = ((x / 40 + y / 40) % 2) ? 60 : 180;
            const int v = std::clamp(int(std::lround(base + noise(rng))), 0, 255);
            photo[size_t(y) * w + x] = uint32_t(v) | uint32_t(v) << 8 | uint32_t(v) << 16 | 0xFF000000u;
        }
    const double sigma = estimatePhotoNoise(photo, w, h);
    EXPECT_NEAR(sigma, 3.0, 0.5);
    // A masked half with wild values changes nothing it is not allowed to.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w / 2; ++x) photo[size_t(y) * w + x] = (x * 97 + y * 31) % 256;
    EXPECT_NEAR(estimatePhotoNoise(photo, w, h), 3.0, 0.6);
    EXPECT_EQ(estimatePhotoNoise(photo, 2, 2), 0.0);
}

}  // namespace
}  // namespace vktex
