// The silhouette guard's map of one visibility band (silhouette_map.comp,
// engine/texturing/silhouette_map.h), read by texel_sample.comp: per window
// origin (sx, sy), whether any pixel of the band in the guard's window
// [sx - r, sx + 4 + r) x [sy - r, sy + 4 + r) is empty (holds no surface).
// Built once per band from a bit mask of the band's empty pixels, by box
// dilation in bit arithmetic, instead of the 64 and more key reads per texel
// and candidate photo the guard took before. Pixels outside the band or the
// frame are not known to be empty and never count.
//
// Layout: one bit per origin, 32 origins per uint (origin ex at bit ex % 32
// of word ex / 32), row-major, silhouetteMapWords uints per row. Origin
// (sx, sy) is bit ex = sx + lead of map row ey = sy - band_y0 + lead, lead =
// 3 + r, so its window is the span x span box (span = 4 + 2r) of band
// pixels whose last column is ex and last row ey: ex runs from 0 to
// frame_width + 2r + 2, ey from 0 to band_rows + 2r + 2 — every origin
// whose window meets the band; any other origin's answer is "no". The mask
// of empty pixels (the first pass's output) has one bit per pixel of each
// band row, silhouetteMaskWords uints per row. Layout rules: see shared.h.
#ifndef VKTEX_SHADERS_SILHOUETTE_MAP_SHARED_H
#define VKTEX_SHADERS_SILHOUETTE_MAP_SHARED_H

#include "shared.h"
#include "raster_rules.h"  // VKTEX_FN

#ifdef __cplusplus
namespace vktex::shader {
#endif

VKTEX_CONST(uint, kSilhouetteGroupSize, 64);
// The strict window of texel_sample.comp is 4 x 4 ideal pixels.
VKTEX_CONST(uint, kSilhouetteStrictSide, 4);
// The guard's reach is at most this (a window of span <= 64 + 4 bits reads
// at most three mask words per row).
VKTEX_CONST(uint, kSilhouetteMaxReach, 16);

// Read-only arrays are uniform texel buffers (texel_fetch_glsl.h).
VKTEX_CONST(uint, kSilhouetteBindingKeys, 0);  // uint64_t keys[]: the band, band_rows x frame_width (texels)
VKTEX_CONST(uint, kSilhouetteBindingMask, 1);  // uint mask[]: empty-pixel bits, band_rows x maskWords (written)
VKTEX_CONST(uint, kSilhouetteBindingMap, 2);   // uint map[]: the map, mapRows x mapWords (written)
VKTEX_CONST(uint, kSilhouetteBindingMaskTexels, 3);  // the mask again, read by the dilate mode (texels)
VKTEX_CONST(uint, kSilhouetteBindingCount, 4);

VKTEX_CONST(uint, kSilhouetteModeMask, 0);    // per mask word: 32 pixels' keys -> empty bits
VKTEX_CONST(uint, kSilhouetteModeDilate, 1);  // per map word: OR of the span x span boxes

struct SilhouetteMapPush {
    uint frame_width;
    uint band_rows;
    uint reach;  // r, the guard's pixels beyond the strict window
    uint mode;   // kSilhouetteMode*
};

#ifdef __cplusplus
static_assert(sizeof(SilhouetteMapPush) == 16);
#endif

// Origins before pixel 0, per axis.
VKTEX_FN uint silhouetteMapLead(uint reach) { return 3u + reach; }
// Side of the guard's window.
VKTEX_FN uint silhouetteMapSpan(uint reach) { return kSilhouetteStrictSide + 2u * reach; }
// Uints per mask row (one bit per pixel).
VKTEX_FN uint silhouetteMaskWords(uint frame_width) { return (frame_width + 31u) / 32u; }
// Uints per map row (one bit per origin).
VKTEX_FN uint silhouetteMapWords(uint frame_width, uint reach) {
    return (frame_width + silhouetteMapLead(reach) + reach + 31u) / 32u;
}
// Map rows of a band.
VKTEX_FN uint silhouetteMapRows(uint band_rows, uint reach) { return band_rows + silhouetteMapLead(reach) + reach; }

#ifdef __cplusplus
}  // namespace vktex::shader
#endif

#endif
