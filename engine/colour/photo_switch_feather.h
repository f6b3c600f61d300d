// Feathering where the photo changes inside a chart: after texel sampling,
// before the hole fill. The per-texel consistency test
// (texturing/texel_consistency.h) and the sampler's fallbacks (a wall half
// hidden behind a column in its best photo) switch photos in the middle of a
// face; even with exposure gains, two photos of one surface differ a little
// locally (vignetting, view-dependent shading, a residual gain), and the
// switch would show as a step. Here each switch is levelled out:
//  1. Every pair of 4-neighbour texels of one chart, both sampled, from
//     different photos p and q, is a switch pair; its difference c_q - c_p
//     is measured per channel.
//  2. Per chart and photo pair, the offset is the per-channel median of those
//     differences (texture detail across the switch averages out; a median
//     ignores the pairs an edge of the texture runs through), if at least
//     min_pairs pairs measured it and it is at most max_offset levels per
//     channel (larger: the photos see different content there, not a
//     colour offset, and nothing is feathered) and at least min_offset in
//     some channel (smaller is no visible step).
//  3. Each side of a switch takes half the offset towards the other at the
//     switch, fading linearly to nothing `band` texels into its own photo's
//     region (through texels of the same chart and photo; where several
//     switches reach a texel, the mean of their corrections at its distance).
// Deterministic: fixed scan orders, medians from sorting, sweeps that read
// only the previous ring.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "texturing/texel_candidates.h"

namespace vktex {

struct PhotoFeatherOptions {
    int band = 8;              // texels each side of a switch (0: off)
    double max_offset = 40.0;  // 8-bit levels per channel
    double min_offset = 2.0;   // an offset below this in every channel is no visible step: left alone
    size_t min_pairs = 8;      // switch pairs a (chart, photo, photo) offset needs
};

struct PhotoFeatherReport {
    size_t switch_pairs = 0;     // 4-neighbour texel pairs of one chart from different photos
    size_t offsets_applied = 0;  // (chart, photo pair) offsets feathered in
    size_t offsets_skipped = 0;  // too few pairs, or outside [min_offset, max_offset]
    size_t texels_changed = 0;
};

// Which switches are feathered: those whose first texel lies in a block
// (kConsistencyBlockSide texels a side, blocks_x per row) marked in `blocks`
// (the per-texel test marks those where it rejected a photo, and their
// neighbours: where it switched photos). Empty: every switch.
struct FeatherArea {
    uint32_t blocks_x = 0;
    std::vector<uint8_t> blocks;
};

// One atlas page: `owner` (face + 1 per texel, 0 free), `texels` (packed RGBA8
// with the sampler's alpha codes, texturing/atlas_fill.h; colours changed in
// place, codes kept), the sampling candidates the codes' ranks index
// (`sampled`) and each face's chart. Throws vktex::Error when the sizes do
// not match or an option is out of range.
void featherPhotoSwitches(const std::vector<uint32_t>& owner, int width, std::vector<uint32_t>& texels,
                          const TexelCandidates& sampled, const std::vector<uint32_t>& chart_of_face,
                          const FeatherArea& area, const PhotoFeatherOptions& options, PhotoFeatherReport& report);

// The photo a sampled texel came from (its alpha code's rank among its face's
// sampling candidates), or ~0u for a free, unsampled or out-of-range texel.
uint32_t texelPhoto(uint32_t owner, uint32_t texel, const TexelCandidates& sampled);

}  // namespace vktex
