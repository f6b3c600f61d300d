// The silhouette guard's map of one visibility band (silhouette_map.comp,
// engine/texturing/silhouette_map.h), read by texel_sample.comp: per window
// origin (sx, sy), whether any pixel of the band in the guard's window
// [sx - r, sx + 4 + r) x [sy - r, sy + 4 + r) is empty (holds no surface).
// Built once per band in two sliding-window passes instead of the 64 and more
// key reads per texel and candidate photo the guard took before. Pixels
// outside the band or the frame are not known to be empty and never count.
//
// Layout: one byte (0 or 1) per origin, four origins per uint, row-major.
// Origins run from -lead to frame_width + r - 1 in x and from -lead to
// band_rows + r - 1 in y (band rows), lead = 3 + r: every origin whose window
// meets the band; any other origin's answer is "no". Layout rules: see shared.h.
#ifndef VKTEX_SHADERS_SILHOUETTE_MAP_SHARED_H
#define VKTEX_SHADERS_SILHOUETTE_MAP_SHARED_H

#include "shared.h"
#include "raster_rules.h"  // VKTEX_FN

#ifdef __cplusplus
namespace vktex::shader {
#endif

VKTEX_CONST(uint, kSilhouetteGroupSize, 64);
// Origins one invocation slides over: 8 words (32 origins) of a row in the
// row pass, 32 rows of one word column in the column pass.
VKTEX_CONST(uint, kSilhouetteRunWords, 8);
VKTEX_CONST(uint, kSilhouetteRunRows, 32);
// The strict window of texel_sample.comp is 4 x 4 ideal pixels.
VKTEX_CONST(uint, kSilhouetteStrictSide, 4);

VKTEX_CONST(uint, kSilhouetteBindingKeys, 0);  // uint64_t keys[]: the band, band_rows x frame_width
VKTEX_CONST(uint, kSilhouetteBindingRows, 1);  // uint rows[]: row pass output, band_rows x words
VKTEX_CONST(uint, kSilhouetteBindingMap, 2);   // uint map[]: the map, mapRows x words
VKTEX_CONST(uint, kSilhouetteBindingCount, 3);

VKTEX_CONST(uint, kSilhouetteModeRows, 0);     // per band row: any empty pixel in [sx - r, sx + 4 + r)
VKTEX_CONST(uint, kSilhouetteModeColumns, 1);  // per origin: any of those rows in [sy - r, sy + 4 + r)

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
// Uints per map row.
VKTEX_FN uint silhouetteMapWords(uint frame_width, uint reach) {
    return (frame_width + silhouetteMapLead(reach) + reach + 3u) / 4u;
}
// Map rows of a band.
VKTEX_FN uint silhouetteMapRows(uint band_rows, uint reach) { return band_rows + silhouetteMapLead(reach) + reach; }

#ifdef __cplusplus
}  // namespace vktex::shader
#endif

#endif
