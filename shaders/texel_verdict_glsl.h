// GLSL-only: whether the per-texel consistency test (texel_consistency_shared.h)
// rejected the current photo at a page texel, read by texel_compact.comp and
// texel_sample.comp. The including shader declares `verdicts` (uvec2 per
// block, usamplerBuffer), `check_ranks` (this photo's slot per face), `params` and
// `pc`, and includes texel_sample_shared.h, texel_consistency_shared.h and
// texel_fetch_glsl.h first.
#ifndef VKTEX_SHADERS_TEXEL_VERDICT_GLSL_H
#define VKTEX_SHADERS_TEXEL_VERDICT_GLSL_H

// The block's verdict names the rejected photos as slots of its
// representative face's checked candidates: the current photo is rejected
// there when its slot for that face is one of them (a photo that is not among that face's first
// kConsistencySlots candidates was not checked, and is not rejected).
bool photoRejectedAt(uint tx, uint ty) {
    if ((params.flags & kTexelFlagConsistency) == 0u) return false;
    const uint blocks_x = (pc.page_width + kConsistencyBlockSide - 1u) / kConsistencyBlockSide;
    const uint block = (ty / kConsistencyBlockSide) * blocks_x + tx / kConsistencyBlockSide;
    const uvec2 v = texelFetch(verdicts, int(block)).xy;
    if (v.x == 0u) return false;
    const uint slot = fetchUint(check_ranks, (v.x >> 4u) - 1u);
    return slot < kConsistencySlots && ((verdictRejected(v.y) >> slot) & 1u) != 0u;
}

#endif
