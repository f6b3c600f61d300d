// Per-texel photo consistency (engine/texturing/texel_consistency.h): the
// block layout, the consensus rules and their constants, shared by
// texel_consistency_sample.comp, texel_consensus.comp, texel_compact.comp,
// texel_sample.comp and the CPU reference. Layout rules: see shared.h.
//
// A foreign object (a pole, a tree, a person: not in the mesh) in front of a
// large face hides part of it in some photos. The per-face test
// (selection/photo_consistency.h) compares whole faces' mean colours, which a
// pole over 5 % of a wall triangle hardly moves; this test compares the photos
// per block of kConsistencyBlockSide x kConsistencyBlockSide atlas texels.
//
// Per atlas page, per block:
//  1. Evidence (texel_consistency_sample.comp, one photo at a time, in the
//     texel sampling stage before the texels are sampled): the block's
//     representative texel (the owned texel nearest the block's centre, fixed
//     at set-up) is projected into every photo of rank < kConsistencySlots
//     of its face; a photo that strictly sees it (the sampler's own strict
//     test: the 4 x 4 visibility window, the silhouette guard, no masked
//     taps) writes slot `rank` of the block: its colour there (the mean of
//     four bilinear samples half a pixel around the point: a 3 x 3 pixel
//     tent, so noise and aliasing weigh less), exposure gain applied, and
//     its tolerance (below). Each slot is written by one photo only, so the
//     result does not depend on photo or thread order.
//  2. Consensus (texel_consensus.comp, step kConsensusStepVote), per block,
//     in integers only (so the GPU and the CPU reference agree exactly):
//     colours as L = round(256 ln((c + 5) / 5)) per channel (the log table of
//     the host, 0 .. 1011: never negative, so integer division rounds the
//     same way everywhere; exposure and white balance are ratios, so one tolerance
//     fits dark and bright surfaces alike, as in the per-face test). Two
//     samples agree when their squared distance is at most
//     kConsensusBase^2 + tau_i^2 + tau_j^2, tau a sample's own tolerance:
//     the photo's measured noise and, times the misregistration allowance,
//     the local gradient (texture detail next to a misregistered photo
//     changes its colour without anything foreign in front). The sample that
//     agrees with the most others (ties: the smaller sum of squared distances
//     to them, then the better rank) is the mode:
//       - every sample agrees: kBlockAgree (nothing to reject);
//       - one sample only: kBlockUnverified (kept, reported);
//       - two that disagree: kBlockPair, decided by step 2;
//       - a strict majority agrees with the mode (2 support > n):
//         kBlockConsensus, the others are rejected;
//       - no majority: kBlockSplit, left alone (the best rank wins).
//  3. Pairs (kConsensusStepPair): a kBlockPair block keeps the sample nearer
//     the mean consensus colour of the verified blocks (kBlockAgree with two
//     or more samples, kBlockConsensus) of its chart within
//     kPairReachBlocks; without one, both are kept.
//  4. Coherence (kConsensusStepSpeck, then kConsensusStepGrow, each a
//     separate dispatch reading the previous state): a rejection of photo p
//     that no 8-neighbour block of the same chart shares is dropped (a
//     speck: noise, not an object); then each remaining rejection grows by
//     one block into the 8-neighbours of the same chart (the occluder's
//     fringe, where it covers too little of a block to move its colour
//     enough), provided the block keeps another photo that samples it.
// Photos are told apart across blocks by their index (slot s of a block is
// candidate s of its representative face), and the texel passes look the
// current photo's slot up per face (kTexelBindingCheckRanks).
// The texel passes then read the block's verdict (the rejected photos, as
// slots of its representative face): a texel's sample from a rejected photo
// ranks below every accepted sample (kTexelRejectedBase codes), so the texel
// takes the best-ranked consistent photo and a rejected one only where no
// other photo sees it at all.
#ifndef VKTEX_SHADERS_TEXEL_CONSISTENCY_SHARED_H
#define VKTEX_SHADERS_TEXEL_CONSISTENCY_SHARED_H

#include "shared.h"
#include "raster_rules.h"  // VKTEX_FN

#ifdef __cplusplus
namespace vktex::shader {
#endif

// Texels per block side: a texel sampling tile (8 x 8) holds four blocks.
// 4 x 4 texels (about 4 x 4 pixels of the chart photo at texel scale 1) is
// the smallest foreign object the test can see on its own, and one evidence
// sample per 16 texels keeps its cost below the texel sampling's.
VKTEX_CONST(uint, kConsistencyBlockSide, 4);
// Photos compared per block: the kConsistencySlots best-ranked candidates of
// the representative face (the ones a texel takes its colour from); photos
// ranked lower are not checked. One bit each in a verdict's reject mask.
VKTEX_CONST(uint, kConsistencySlots, 8);
// Invocations per workgroup of the consistency passes.
VKTEX_CONST(uint, kConsistencyGroupSize, 64);

// Log colour units per natural log unit (L = round(256 ln((c + 5) / 5))).
VKTEX_CONST(int, kLogScale, 256);
// The log table's dark offset (8-bit levels): L = kLogScale ln((c + 5) / 5).
// As the per-face test's kDarkOffset: below it one step is more than 20 % of
// the value, so ratios of near-black colours are noise.
VKTEX_CONST(float, kLogDarkOffset, 5.0f);
// A sample's noise, in units of the photo's per-pixel noise sigma: the tent
// filter's weights (1, 2, 1) / 4 per axis leave 0.375 of it, and three of
// those make a difference that noise alone reaches about once in 300.
VKTEX_CONST(float, kConsistencyNoiseFactor, 1.125f);
// A sample's tolerance tau is stored in steps of kTauStep log units, 7 bits.
VKTEX_CONST(int, kTauStep, 2);
VKTEX_CONST(uint, kTauMax, 127u);

// Slot word: bits 0..23 RGB8 (R low), bits 24..30 tau / kTauStep, bit 31 set
// (0 = no sample).
VKTEX_CONST(uint, kSlotPresent, 0x80000000u);

// Block status (verdict bits 8..11).
VKTEX_CONST(uint, kBlockEmpty, 0u);       // no owned texel, or no photo strictly sees the representative
VKTEX_CONST(uint, kBlockUnverified, 1u);  // one photo only
VKTEX_CONST(uint, kBlockAgree, 2u);       // two or more, all agree
VKTEX_CONST(uint, kBlockConsensus, 3u);   // a majority agrees, the others are rejected
VKTEX_CONST(uint, kBlockPair, 4u);        // two that disagree (step 3 decides)
VKTEX_CONST(uint, kBlockSplit, 5u);       // three or more without a majority: left alone

// Steps of texel_consensus.comp (TexelConsensusPush::step).
VKTEX_CONST(uint, kConsensusStepVote, 0u);
VKTEX_CONST(uint, kConsensusStepPair, 1u);
VKTEX_CONST(uint, kConsensusStepSpeck, 2u);
VKTEX_CONST(uint, kConsensusStepGrow, 3u);
// Step 3's reach: blocks of the same chart within this Chebyshev distance.
VKTEX_CONST(int, kPairReachBlocks, 2);

// Bindings of texel_consensus.comp.
VKTEX_CONST(uint, kConsensusBindingSlots, 0);       // uint slots[]: kConsistencySlots per block (texels)
VKTEX_CONST(uint, kConsensusBindingReps, 1);        // uint reps[]: per block, representative face + 1 (texels)
VKTEX_CONST(uint, kConsensusBindingLog, 2);         // int log_table[256] (texels)
VKTEX_CONST(uint, kConsensusBindingCharts, 3);      // uint chart[] per face (texels)
VKTEX_CONST(uint, kConsensusBindingOffsets, 4);     // uint candidate offsets per face + 1 (texels)
VKTEX_CONST(uint, kConsensusBindingPhotos, 5);      // uint candidate photos (texels)
VKTEX_CONST(uint, kConsensusBindingStateIn, 6);     // uvec4 state[] per block (texels)
VKTEX_CONST(uint, kConsensusBindingStateOut, 7);    // uvec4 state[] per block (written)
VKTEX_CONST(uint, kConsensusBindingCount, 8);

// Block state (uvec4): x = representative (0: none), y = verdict (reject mask
// | status << 8 | samples << 12 | present slots << 16), z = mode colour L (r in the low
// 16 bits, g in the high, two's complement), w = mode L b (low 16 bits).
// The texel passes read x and y.
VKTEX_FN uint verdictRejected(uint verdict) { return verdict & 0xFFu; }
VKTEX_FN uint verdictStatus(uint verdict) { return (verdict >> 8u) & 0xFu; }
VKTEX_FN uint verdictSamples(uint verdict) { return (verdict >> 12u) & 0xFu; }
VKTEX_FN uint verdictPresent(uint verdict) { return (verdict >> 16u) & 0xFFu; }
VKTEX_FN uint makeVerdict(uint rejected, uint status, uint samples, uint present) {
    return (rejected & 0xFFu) | (status << 8u) | (samples << 12u) | ((present & 0xFFu) << 16u);
}
// The verdict with another reject mask (steps 3 and 4 change only that).
VKTEX_FN uint withRejected(uint verdict, uint rejected) { return (verdict & ~0xFFu) | (rejected & 0xFFu); }

struct TexelConsensusPush {
    uint blocks_x;    // blocks per page row
    uint blocks_y;
    uint step;        // kConsensusStep*
    int base;         // kConsensusBase-like base tolerance, log units (TexelConsistencyOptions)
};

#ifdef __cplusplus
static_assert(sizeof(TexelConsensusPush) == 16);
#endif

// ---- Integer arithmetic shared by texel_consensus.comp and the CPU reference.

VKTEX_FN int packedLow16(uint v) { return int(v << 16u) >> 16; }
VKTEX_FN int packedHigh16(uint v) { return int(v) >> 16; }
VKTEX_FN uint pack16(int lo, int hi) { return (uint(lo) & 0xFFFFu) | (uint(hi) << 16u); }

VKTEX_FN int squaredDistance(int ar, int ag, int ab, int br, int bg, int bb) {
    int dr = ar - br, dg = ag - bg, db = ab - bb;
    return dr * dr + dg * dg + db * db;
}

// The decoded samples of one block: per slot its log colour and tolerance
// (log units), present when bit s of `present` is set.
struct BlockSamples {
    int r[kConsistencySlots];
    int g[kConsistencySlots];
    int b[kConsistencySlots];
    int tau[kConsistencySlots];
    uint present;
    uint count;
};

struct BlockVote {
    uint rejected;  // slots rejected
    uint status;    // kBlock*
    int mode_r, mode_g, mode_b;  // consensus colour (mean of the mode's support), log units
};

VKTEX_FN bool samplesAgree(BlockSamples s, uint i, uint j, int base) {
    return squaredDistance(s.r[i], s.g[i], s.b[i], s.r[j], s.g[j], s.b[j]) <=
           base * base + s.tau[i] * s.tau[i] + s.tau[j] * s.tau[j];
}

// Step 2 for one block (see the top of this file).
VKTEX_FN BlockVote voteBlock(BlockSamples s, int base) {
    BlockVote v;
    v.rejected = 0u;
    v.status = kBlockEmpty;
    v.mode_r = 0;
    v.mode_g = 0;
    v.mode_b = 0;
    if (s.count == 0u) return v;
    uint best = 0u;
    uint best_support = 0u;
    int best_spread = 0;
    for (uint i = 0u; i < kConsistencySlots; ++i) {
        if (((s.present >> i) & 1u) == 0u) continue;
        uint support = 0u;
        int spread = 0;
        for (uint j = 0u; j < kConsistencySlots; ++j) {
            if (((s.present >> j) & 1u) == 0u || !samplesAgree(s, i, j, base)) continue;
            ++support;
            spread += squaredDistance(s.r[i], s.g[i], s.b[i], s.r[j], s.g[j], s.b[j]);
        }
        if (support > best_support || (support == best_support && spread < best_spread)) {
            best = i;
            best_support = support;
            best_spread = spread;
        }
    }
    int sr = 0, sg = 0, sb = 0;
    uint outside = 0u;
    for (uint j = 0u; j < kConsistencySlots; ++j) {
        if (((s.present >> j) & 1u) == 0u) continue;
        if (samplesAgree(s, best, j, base)) {
            sr += s.r[j];
            sg += s.g[j];
            sb += s.b[j];
        } else {
            outside |= 1u << j;
        }
    }
    const int n = int(best_support);
    v.mode_r = sr / n;
    v.mode_g = sg / n;
    v.mode_b = sb / n;
    if (s.count == 1u) {
        v.status = kBlockUnverified;
    } else if (outside == 0u) {
        v.status = kBlockAgree;
    } else if (s.count == 2u) {
        v.status = kBlockPair;
    } else if (2u * best_support > s.count) {
        v.status = kBlockConsensus;
        v.rejected = outside;
    } else {
        v.status = kBlockSplit;
    }
    return v;
}

// Whether a block's consensus colour can guide a kBlockPair neighbour (step 3).
VKTEX_FN bool verifiedBlock(uint verdict) {
    const uint status = verdictStatus(verdict);
    return status == kBlockConsensus || (status == kBlockAgree && verdictSamples(verdict) >= 2u);
}

// Step 3 for a kBlockPair block: of its two samples, the one farther from the
// neighbours' consensus colour (nr, ng, nb) is rejected; at equal distance
// neither.
VKTEX_FN uint pairRejection(BlockSamples s, int nr, int ng, int nb) {
    uint first = kConsistencySlots, second = kConsistencySlots;
    for (uint i = 0u; i < kConsistencySlots; ++i) {
        if (((s.present >> i) & 1u) == 0u) continue;
        if (first == kConsistencySlots) first = i;
        else if (second == kConsistencySlots) second = i;
    }
    if (second == kConsistencySlots) return 0u;
    const int d1 = squaredDistance(s.r[first], s.g[first], s.b[first], nr, ng, nb);
    const int d2 = squaredDistance(s.r[second], s.g[second], s.b[second], nr, ng, nb);
    if (d1 < d2) return 1u << second;
    if (d2 < d1) return 1u << first;
    return 0u;
}

#ifdef __cplusplus
}  // namespace vktex::shader
#endif

#endif
