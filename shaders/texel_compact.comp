// Step 1 of texel sampling (texel_sample_shared.h): over one chunk of the tiles
// listed for a photo, appends to work[] every texel whose owner face has the
// photo as a candidate and whose alpha code the photo could still improve
// (texel_verdict_glsl.h: a photo the consistency test rejected there can give
// only a rejected code).
// One workgroup per tile; each subgroup reserves its entries with one atomic.
// Everything is computed for every invocation (no early return), so the
// subgroup operations see the whole subgroup.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "texel_sample_shared.h"
#include "texel_consistency_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kTexelTileSide, local_size_y = kTexelTileSide) in;

// Read-only arrays as texel buffers (texel_fetch_glsl.h).
layout(binding = kTexelBindingOwner) uniform usamplerBuffer owner;
layout(binding = kTexelBindingTexels) uniform usamplerBuffer texels;
layout(binding = kTexelBindingRanks) uniform usamplerBuffer ranks;
layout(binding = kTexelBindingTiles) uniform usamplerBuffer tiles;
layout(std140, binding = kTexelBindingParams) uniform Params { TexelPhotoParams params; };
layout(std430, binding = kTexelBindingWork) writeonly buffer Work { uint work[]; };
layout(std430, binding = kTexelBindingWorkCount) buffer WorkCount { uint work_count; };
layout(binding = kTexelBindingVerdicts) uniform usamplerBuffer verdicts;
layout(binding = kTexelBindingCheckRanks) uniform usamplerBuffer check_ranks;

layout(push_constant) uniform Push { TexelSamplePush pc; };

#include "texel_verdict_glsl.h"

void main() {
    const uint slot = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    bool live = slot < pc.tile_count;
    const uint tile = live ? fetchUint(tiles, pc.tile_offset + slot) : 0u;
    const uint tx = (tile % pc.tiles_x) * kTexelTileSide + gl_LocalInvocationID.x;
    const uint ty = (tile / pc.tiles_x) * kTexelTileSide + gl_LocalInvocationID.y;
    live = live && tx < pc.page_width && ty < pc.page_height;
    const uint index = live ? ty * pc.page_width + tx : 0u;
    const uint own = live ? fetchUint(owner, index) : 0u;
    live = live && own != 0u;
    const uint rank = live ? fetchUint(ranks, own - 1u) : kNotCandidate;
    live = live && rank != kNotCandidate;
    const uint current_code = live ? fetchUint(texels, index) >> 24u : 0u;
    const bool blend = (params.flags & kTexelFlagBlend) != 0u;
    // Else it cannot improve (a photo rejected here can at best give a rejected code).
    const bool rejected = live && !blend && photoRejectedAt(tx, ty);
    live = live && (blend || texelCodeChecked(true, rejected, rank) > current_code);

    const uvec4 ballot = subgroupBallot(live);
    const uint count = subgroupBallotBitCount(ballot);
    uint base = 0u;
    if (subgroupElect() && count > 0u) base = atomicAdd(work_count, count);
    base = subgroupBroadcastFirst(base);
    if (live) work[base + subgroupBallotExclusiveBitCount(ballot)] = index;
}
