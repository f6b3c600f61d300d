// Steps 2-4 of the per-texel consistency test (texel_consistency_shared.h),
// one invocation per block of an atlas page, one dispatch per step: each
// reads the previous step's block states and writes its own, so no block
// sees a neighbour's new state and the result does not depend on the order
// blocks run in. Integers only: the CPU reference
// (engine/texturing/texel_consistency.cpp) computes the same bits.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "texel_consistency_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kConsistencyGroupSize) in;

layout(binding = kConsensusBindingSlots) uniform usamplerBuffer slots;
layout(binding = kConsensusBindingReps) uniform usamplerBuffer reps;
layout(binding = kConsensusBindingLog) uniform usamplerBuffer log_table;
layout(binding = kConsensusBindingCharts) uniform usamplerBuffer charts;
layout(binding = kConsensusBindingOffsets) uniform usamplerBuffer offsets;
layout(binding = kConsensusBindingPhotos) uniform usamplerBuffer photos;
layout(binding = kConsensusBindingStateIn) uniform usamplerBuffer state_in;
layout(std430, binding = kConsensusBindingStateOut) writeonly buffer StateOut { uvec4 state_out[]; };

layout(push_constant) uniform Push { TexelConsensusPush pc; };

BlockSamples decodeSlots(uint block) {
    BlockSamples s;
    s.present = 0u;
    s.count = 0u;
    for (uint i = 0u; i < kConsistencySlots; ++i) {
        const uint w = fetchUint(slots, block * kConsistencySlots + i);
        s.r[i] = 0;
        s.g[i] = 0;
        s.b[i] = 0;
        s.tau[i] = 0;
        if ((w & kSlotPresent) == 0u) continue;
        s.r[i] = int(fetchUint(log_table, w & 255u));
        s.g[i] = int(fetchUint(log_table, (w >> 8u) & 255u));
        s.b[i] = int(fetchUint(log_table, (w >> 16u) & 255u));
        s.tau[i] = int((w >> 24u) & kTauMax) * kTauStep;
        s.present |= 1u << i;
        ++s.count;
    }
    return s;
}


uint faceOf(uint rep) { return (rep >> 4u) - 1u; }

// Slot of photo p among the checked candidates of `face` (kConsistencySlots: none).
uint slotOfPhoto(uint face, uint p) {
    const uint first = fetchUint(offsets, face);
    const uint n = min(fetchUint(offsets, face + 1u) - first, kConsistencySlots);
    for (uint i = 0u; i < n; ++i)
        if (fetchUint(photos, first + i) == p) return i;
    return kConsistencySlots;
}

// Whether the block at (x, y), of chart `chart`, rejects photo p.
bool neighbourRejects(int x, int y, uint chart, uint p) {
    if (x < 0 || y < 0 || x >= int(pc.blocks_x) || y >= int(pc.blocks_y)) return false;
    const uvec4 n = texelFetch(state_in, y * int(pc.blocks_x) + x);
    if (n.x == 0u || verdictRejected(n.y) == 0u || fetchUint(charts, faceOf(n.x)) != chart) return false;
    const uint slot = slotOfPhoto(faceOf(n.x), p);
    return slot < kConsistencySlots && ((verdictRejected(n.y) >> slot) & 1u) != 0u;
}

bool anyNeighbourRejects(int bx, int by, uint chart, uint p) {
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            if ((dx != 0 || dy != 0) && neighbourRejects(bx + dx, by + dy, chart, p)) return true;
    return false;
}

void main() {
    const uint block = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * kConsistencyGroupSize;
    if (block >= pc.blocks_x * pc.blocks_y) return;
    const int bx = int(block % pc.blocks_x), by = int(block / pc.blocks_x);
    if (pc.step == kConsensusStepVote) {
        const uint rep = fetchUint(reps, block);
        if (rep == 0u) {
            state_out[block] = uvec4(0u);
            return;
        }
        const BlockSamples s = decodeSlots(block);
        const BlockVote v = voteBlock(s, pc.base);
        state_out[block] = uvec4(rep, makeVerdict(v.rejected, v.status, s.count, s.present), pack16(v.mode_r, v.mode_g),
                                 uint(v.mode_b));
        return;
    }
    uvec4 state = texelFetch(state_in, int(block));
    if (state.x == 0u) {
        state_out[block] = state;
        return;
    }
    const uint face = faceOf(state.x);
    const uint chart = fetchUint(charts, face);
    uint rejected = verdictRejected(state.y);
    if (pc.step == kConsensusStepPair) {
        if (verdictStatus(state.y) == kBlockPair) {
            int sr = 0, sg = 0, sb = 0, n = 0;
            for (int dy = -kPairReachBlocks; dy <= kPairReachBlocks; ++dy)
                for (int dx = -kPairReachBlocks; dx <= kPairReachBlocks; ++dx) {
                    const int x = bx + dx, y = by + dy;
                    if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= int(pc.blocks_x) || y >= int(pc.blocks_y))
                        continue;
                    const uvec4 o = texelFetch(state_in, y * int(pc.blocks_x) + x);
                    if (o.x == 0u || !verifiedBlock(o.y) || fetchUint(charts, faceOf(o.x)) != chart) continue;
                    sr += packedLow16(o.z);
                    sg += packedHigh16(o.z);
                    sb += packedLow16(o.w);
                    ++n;
                }
            if (n > 0) {
                const BlockSamples s = decodeSlots(block);
                rejected = pairRejection(s, sr / n, sg / n, sb / n);
            }
        }
    } else if (pc.step == kConsensusStepSpeck) {
        for (uint slot = 0u; slot < kConsistencySlots; ++slot) {
            if (((rejected >> slot) & 1u) == 0u) continue;
            const uint p = fetchUint(photos, fetchUint(offsets, face) + slot);
            if (!anyNeighbourRejects(bx, by, chart, p)) rejected &= ~(1u << slot);
        }
    } else {  // kConsensusStepGrow
        // Each photo a same-chart neighbour rejects, found among this face's
        // checked candidates (most blocks have no such neighbour: 8 reads).
        uint grown = rejected;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int x = bx + dx, y = by + dy;
                if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= int(pc.blocks_x) || y >= int(pc.blocks_y)) continue;
                const uvec4 o = texelFetch(state_in, y * int(pc.blocks_x) + x);
                const uint theirs = verdictRejected(o.y);
                if (o.x == 0u || theirs == 0u || fetchUint(charts, faceOf(o.x)) != chart) continue;
                const uint first = fetchUint(offsets, faceOf(o.x));
                for (uint slot = 0u; slot < kConsistencySlots; ++slot) {
                    if (((theirs >> slot) & 1u) == 0u) continue;
                    const uint mine = slotOfPhoto(face, fetchUint(photos, first + slot));
                    if (mine < kConsistencySlots) grown |= 1u << mine;
                }
            }
        if (grown != rejected && (verdictPresent(state.y) & ~grown) != 0u) rejected = grown;
    }
    state.y = withRejected(state.y, rejected);
    state_out[block] = state;
}
