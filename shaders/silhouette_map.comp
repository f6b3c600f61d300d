// Builds the silhouette guard's map of one band (silhouette_map_shared.h) in
// two passes, each a sliding window that adds the sample entering and drops
// the one leaving, so a pixel costs two reads per pass whatever the reach:
//   rows:    per band row and origin x, whether the row's window
//            [x - r, x + 4 + r) holds an empty key; one invocation slides
//            along kSilhouetteRunWords words of a row;
//   columns: per origin, whether any row of [y - r, y + 4 + r) said so; one
//            invocation slides down kSilhouetteRunRows rows of one word
//            column, counting four origins at once in the bytes of a uint
//            (a count never exceeds 4 + 2r < 256, so bytes cannot carry).
// Grid-stride over the runs.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "silhouette_map_shared.h"
#include "visibility_shared.h"

layout(local_size_x = kSilhouetteGroupSize) in;

layout(std430, binding = kSilhouetteBindingKeys) readonly buffer Keys { uint64_t keys[]; };
layout(std430, binding = kSilhouetteBindingRows) buffer Rows { uint rows_map[]; };
layout(std430, binding = kSilhouetteBindingMap) writeonly buffer Map { uint map[]; };

layout(push_constant) uniform Push { SilhouetteMapPush pc; };

uint emptyAt(uint row, int x) {
    if (x < 0 || x >= int(pc.frame_width)) return 0u;
    return keys[row * pc.frame_width + uint(x)] == kEmptyKey ? 1u : 0u;
}

uint rowWord(int row, uint word, uint words) {
    if (row < 0 || row >= int(pc.band_rows)) return 0u;
    return rows_map[uint(row) * words + word];
}

// Bit 0 of each byte: whether that byte of `counts` is non-zero.
uint nonZeroBytes(uint counts) {
    uint t = counts;
    t |= t >> 4u;
    t |= t >> 2u;
    t |= t >> 1u;
    return t & 0x01010101u;
}

void main() {
    const int r = int(pc.reach);
    const int lead = int(silhouetteMapLead(pc.reach));
    const int span = int(kSilhouetteStrictSide) + 2 * r;
    const uint words = silhouetteMapWords(pc.frame_width, pc.reach);
    const uint stride = gl_NumWorkGroups.x * kSilhouetteGroupSize;
    if (pc.mode == kSilhouetteModeRows) {
        const uint runs_per_row = (words + kSilhouetteRunWords - 1u) / kSilhouetteRunWords;
        const uint total = runs_per_row * pc.band_rows;
        for (uint id = gl_GlobalInvocationID.x; id < total; id += stride) {
            const uint row = id / runs_per_row;
            const uint w0 = (id % runs_per_row) * kSilhouetteRunWords;
            const uint w1 = min(w0 + kSilhouetteRunWords, words);
            // Origin x of the first origin of the run, and its window's count.
            int x = int(w0 * 4u) - lead;
            uint count = 0u;
            for (int i = x - r; i < x - r + span; ++i) count += emptyAt(row, i);
            for (uint w = w0; w < w1; ++w) {
                uint word = 0u;
                for (uint k = 0u; k < 4u; ++k, ++x) {
                    if (w != w0 || k != 0u) count += emptyAt(row, x - r + span - 1) - emptyAt(row, x - r - 1);
                    word |= (count != 0u ? 1u : 0u) << (8u * k);
                }
                rows_map[row * words + w] = word;
            }
        }
    } else {
        const uint map_rows = silhouetteMapRows(pc.band_rows, pc.reach);
        const uint runs_per_column = (map_rows + kSilhouetteRunRows - 1u) / kSilhouetteRunRows;
        const uint total = runs_per_column * words;
        for (uint id = gl_GlobalInvocationID.x; id < total; id += stride) {
            // Adjacent invocations take adjacent word columns: contiguous loads.
            const uint word = id % words;
            const uint m0 = (id / words) * kSilhouetteRunRows;
            const uint m1 = min(m0 + kSilhouetteRunRows, map_rows);
            int y = int(m0) - lead;
            uint counts = 0u;
            for (int i = y - r; i < y - r + span; ++i) counts += rowWord(i, word, words);
            for (uint m = m0; m < m1; ++m, ++y) {
                if (m != m0) counts += rowWord(y - r + span - 1, word, words) - rowWord(y - r - 1, word, words);
                map[m * words + word] = nonZeroBytes(counts);
            }
        }
    }
}
