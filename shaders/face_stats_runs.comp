// Lists the runs of one band (kFaceStatsRunLength pixels of a row, numbered
// row * runs_per_row + run) that hold at least one key, for
// face_stats_accumulate.comp to walk. On lavapipe a shader's whole code runs
// for every SIMD vector, so an accumulate invocation whose run is empty (sky,
// background) cost as much as one with work. Each subgroup reserves its
// entries with one atomic; the list's order depends on timing, the sums
// (integers) do not. Grid-stride over all runs of the band.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_KHR_shader_subgroup_ballot : require

#include "face_stats_shared.h"
#include "visibility_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kFaceStatsGroupSize) in;

layout(binding = kFaceStatsBindingKeys) uniform usamplerBuffer keys;  // texel_fetch_glsl.h
layout(std430, binding = kFaceStatsBindingRuns) writeonly buffer Runs { uint runs[]; };
layout(std430, binding = kFaceStatsBindingRunCount) buffer RunCount { uint run_count; };

layout(push_constant) uniform Push { FaceStatsPush pc; };

void main() {
    const uint runs_per_row = (pc.frame_width + kFaceStatsRunLength - 1u) / kFaceStatsRunLength;
    const uint total = runs_per_row * pc.band_rows;
    const uint stride = gl_NumWorkGroups.x * kFaceStatsGroupSize;
    for (uint id = gl_GlobalInvocationID.x; id < total; id += stride) {
        const uint row = id / runs_per_row;
        const uint x0 = (id % runs_per_row) * kFaceStatsRunLength;
        const uint x1 = min(x0 + kFaceStatsRunLength, pc.frame_width);
        bool any_key = false;
        for (uint x = x0; x < x1; ++x) any_key = any_key || fetchKey(keys, row * pc.frame_width + x) != kEmptyKey;
        const uvec4 ballot = subgroupBallot(any_key);
        const uint count = subgroupBallotBitCount(ballot);
        uint base = 0u;
        if (subgroupElect() && count > 0u) base = atomicAdd(run_count, count);
        base = subgroupBroadcastFirst(base);
        if (any_key) runs[base + subgroupBallotExclusiveBitCount(ballot)] = id;
    }
}
