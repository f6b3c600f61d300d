// Builds the silhouette guard's map of one band (silhouette_map_shared.h) in
// two passes over bit words:
//   mask:   per mask word, the 32 pixels' keys of one row -> a bit per pixel,
//           set where the key is empty (one key read per pixel);
//   dilate: per map word (32 origins of a map row), the OR over the span
//           band rows ending at that row of the row's mask dilated by span
//           bits (bit j: any of pixels j - span + 1 .. j), a few shifts per
//           row (doubling: the span in log2(span) steps) on the 64 bits of
//           two neighbouring mask words.
// Grid-stride over the words.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "silhouette_map_shared.h"
#include "visibility_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kSilhouetteGroupSize) in;

layout(binding = kSilhouetteBindingKeys) uniform usamplerBuffer keys;
layout(std430, binding = kSilhouetteBindingMask) writeonly buffer Mask { uint mask[]; };
layout(binding = kSilhouetteBindingMaskTexels) uniform usamplerBuffer mask_texels;
layout(std430, binding = kSilhouetteBindingMap) writeonly buffer Map { uint map[]; };

layout(push_constant) uniform Push { SilhouetteMapPush pc; };

// Mask word k of band row `row` (0 outside the row).
uint maskWord(uint row, int k, uint words) {
    return k < 0 || k >= int(words) ? 0u : fetchUint(mask_texels, row * words + uint(k));
}

// OR of x << i for i in [0, n), n >= 1.
uint64_t smear(uint64_t x, uint n) {
    uint covered = 1u;
    while (2u * covered <= n) {
        x |= x << covered;
        covered *= 2u;
    }
    if (covered < n) x |= x << (n - covered);
    return x;
}

// Bit j: whether any of pixels 32w + j - span + 1 .. 32w + j of band row
// `row` is empty.
uint dilatedRow(uint row, int w, uint span, uint words) {
    const uint here = maskWord(row, w, words), before = maskWord(row, w - 1, words);
    // Shifts 0 .. 32 from the 64 bits (before, here); beyond, from the word before that.
    uint bits = uint(smear((uint64_t(here) << 32) | before, min(span, 33u)) >> 32);
    if (span > 33u) {
        const uint64_t earlier = (uint64_t(before) << 32) | maskWord(row, w - 2, words);
        bits |= uint((smear(earlier, span - 33u) << 1) >> 32);
    }
    return bits;
}

void main() {
    const uint stride = gl_NumWorkGroups.x * kSilhouetteGroupSize;
    const uint mask_words = silhouetteMaskWords(pc.frame_width);
    if (pc.mode == kSilhouetteModeMask) {
        const uint total = mask_words * pc.band_rows;
        for (uint id = gl_GlobalInvocationID.x; id < total; id += stride) {
            const uint row = id / mask_words;
            const uint x0 = (id % mask_words) * 32u;
            const uint n = min(32u, pc.frame_width - x0);
            uint word = 0u;
            for (uint j = 0u; j < n; ++j) word |= (fetchKey(keys, row * pc.frame_width + x0 + j) == kEmptyKey ? 1u : 0u) << j;
            mask[id] = word;
        }
    } else {
        const uint span = silhouetteMapSpan(pc.reach);
        const uint words = silhouetteMapWords(pc.frame_width, pc.reach);
        const uint total = words * silhouetteMapRows(pc.band_rows, pc.reach);
        for (uint id = gl_GlobalInvocationID.x; id < total; id += stride) {
            // Adjacent invocations take adjacent words of a row: contiguous loads.
            const int ey = int(id / words);
            const int w = int(id % words);
            uint bits = 0u;
            for (int y = max(0, ey - int(span) + 1); y <= min(ey, int(pc.band_rows) - 1); ++y)
                bits |= dilatedRow(uint(y), w, span, mask_words);
            map[id] = bits;
        }
    }
}
