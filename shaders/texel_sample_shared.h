// Texel sampling (engine/texturing/texel_sampler.h): bindings, the per-photo
// parameters, the per-face texel -> 3D map, and the alpha codes, shared by
// texel_sample.comp and the host. Layout rules: see shared.h.
//
// Per texel of an atlas page, for one photo (one dispatch per page and band):
//  1. owner face (the CPU's atlas raster decides ownership once); skip unless
//     the photo is one of the face's candidates (rank < kNotCandidate) and the
//     rank could still improve the texel;
//  2. its 3D point: the face's affine map of page texel position -> 3D (exact
//     for any triangle size: linear in 3D, not in the image), to camera space;
//  3. visibility against the photo's visibility buffer (ideal frame) at the
//     point's projection: a buffer pixel passes when it holds the face itself
//     or a surface no nearer than the point by more than the tolerance.
//     Strict: the 4 x 4 pixels around the projection (the bilinear footprint
//     and its neighbours) all pass or are empty, and the four photo taps are
//     unmasked; with the silhouette guard (kTexelFlagSilhouetteGuard) also no
//     pixel of the (4 + 2 r) x (4 + 2 r) window around them is empty
//     (background: the object's silhouette in this photo, where lens blur
//     and JPEG mix sky into the surface's pixels), r = silhouette_px; one
//     read of the band's silhouette map (silhouette_map_shared.h).
//     Lenient: the pixel containing it passes (or is empty) and the photo
//     texel there is unmasked;
//  4. the photo sampled bilinearly at the point's position in the real photo
//     (full camera model, distortion included), times the photo's exposure
//     gain, rounded to 8 bits.
// Step 1 runs as its own pass (texel_compact.comp), over the tiles listed for
// the photo, and appends the texels that pass it to a work list; steps 2-4
// (texel_sample.comp) run over that list only. On lavapipe a shader's whole
// code runs for every SIMD vector, whatever early returns say, so the texels
// step 1 turns away (half of them on sceaux) would cost as much as the ones
// sampled. The list's order depends on timing; each texel's result does not.
// The texel keeps the best sample over all photos by alpha code: strict
// beats lenient, then lower rank wins. Each texel is written by one
// invocation per dispatch and dispatches run one after another, so the result
// does not depend on thread or photo order.
#ifndef VKTEX_SHADERS_TEXEL_SAMPLE_SHARED_H
#define VKTEX_SHADERS_TEXEL_SAMPLE_SHARED_H

#include "shared.h"
#include "camera_model.h"

#ifdef __cplusplus
namespace vktex::shader {
#endif

// A workgroup samples one tile of kTexelTileSide x kTexelTileSide texels (64
// invocations: a multiple of every common subgroup size).
VKTEX_CONST(uint, kTexelTileSide, 8);

VKTEX_CONST(uint, kTexelBindingOwner, 0);   // uint owner[]: per page texel, face + 1 (0 = free)
VKTEX_CONST(uint, kTexelBindingTexels, 1);  // uint texels[]: per page texel, RGB8 + alpha code (R low byte)
VKTEX_CONST(uint, kTexelBindingFaces, 2);   // TexelFaceGpu[] per mesh face
VKTEX_CONST(uint, kTexelBindingRanks, 3);   // uint ranks[] per mesh face: this photo's candidate rank
VKTEX_CONST(uint, kTexelBindingTiles, 4);   // uint tiles[]: tile indices (ty * tiles_x + tx) of this page
VKTEX_CONST(uint, kTexelBindingKeys, 5);    // uint64_t keys[]: the band, band_rows x frame_width
VKTEX_CONST(uint, kTexelBindingPhoto, 6);   // uint photo[]: packed RGBA8, alpha 0 = masked
VKTEX_CONST(uint, kTexelBindingParams, 7);  // TexelPhotoParams (one), a uniform block (std140: see the struct)
VKTEX_CONST(uint, kTexelBindingAffine, 8);  // TexelAffineGpu[] per mesh face (kTexelFlagAffine; else a stub)
VKTEX_CONST(uint, kTexelBindingAccum, 9);   // uvec4 accum[] per page texel (kTexelFlagBlend; else a stub)
VKTEX_CONST(uint, kTexelBindingSilhouette, 10);  // uint map[]: the band's silhouette map (silhouette_map_shared.h;
                                                 // kTexelFlagSilhouetteGuard, else a stub)
VKTEX_CONST(uint, kTexelBindingWork, 11);       // uint work[]: page texel indices the sample pass visits
VKTEX_CONST(uint, kTexelBindingWorkCount, 12);  // uint: entries of work[], appended by texel_compact.comp
// Per-texel photo consistency (texel_consistency_shared.h; kTexelFlagConsistency, else stubs):
VKTEX_CONST(uint, kTexelBindingVerdicts, 13);   // uvec2 verdict[] per block: (representative, verdict word)
VKTEX_CONST(uint, kTexelBindingSlots, 14);      // uint slots[]: kConsistencySlots per block (the evidence pass writes)
VKTEX_CONST(uint, kTexelBindingReps, 15);       // uint reps[] per block: (face + 1) << 4 | texel in block, 0 = none
VKTEX_CONST(uint, kTexelBindingCheckRanks, 16); // uint per mesh face: this photo's slot among its checked candidates
VKTEX_CONST(uint, kTexelBindingCount, 17);

// TexelPhotoParams::flags.
// Per-face visibility methods (vertex, threshold) decide a face as a whole and
// the sampler trusts them: no depth test against the visibility buffer, every
// sample inside the photo and unmasked is strict.
VKTEX_CONST(uint, kTexelFlagNoDepthTest, 1u);
// Affine transfer, as the original per-vertex tools did: the photo position
// is interpolated linearly in the atlas between the three corners'
// projections (TexelAffineGpu) instead of projecting each texel's 3D point
// through the camera model. Wrong for large triangles (the projection is not
// affine, and distortion bends edges); kept to measure exactly that.
VKTEX_CONST(uint, kTexelFlagAffine, 2u);
// The silhouette guard (see step 3 above).
VKTEX_CONST(uint, kTexelFlagSilhouetteGuard, 4u);
// Blend mode: besides the best sample (kept as the fallback), every strict
// sample of every candidate photo adds weight * colour to accum[texel]
// (xyz: weighted 8-bit colour sums, w: weight sum), integers, so the sums do
// not depend on the order of photos or threads. weight = round(256 * cos^2 *
// res^2 * border): cos of the viewing angle to the face normal, res = photo
// pixels per texel side (frontal, capped at 1), border = distance to the
// photo's edge / kBlendBorderPx (capped at 1). The host resolves
// accum.xyz / accum.w per texel.
VKTEX_CONST(uint, kTexelFlagBlend, 8u);
// Bicubic (Catmull-Rom) photo sampling over the 4 x 4 photo texels around the
// point instead of bilinear over 2 x 2 (falls back to bilinear where any of
// the 16 is masked); the result is clamped to 0..255. The atlas is resampled
// again when the model is rendered: a sharper first resampling keeps detail
// a texel scale of 1 would otherwise blur twice.
VKTEX_CONST(uint, kTexelFlagBicubic, 16u);
// Per-texel photo consistency (texel_consistency_shared.h): a sample from a
// photo the texel's block rejects as foreign-occluded gets a rejected code
// (below every accepted one), so it is kept only where no other photo sees
// the texel at all.
VKTEX_CONST(uint, kTexelFlagConsistency, 32u);
VKTEX_CONST(float, kBlendBorderPx, 32.0f);
VKTEX_CONST(float, kBlendWeightScale, 256.0f);

// Ranks: 0 = the face's chart photo, 1.. the fallbacks in order.
VKTEX_CONST(uint, kNotCandidate, 255u);
VKTEX_CONST(uint, kMaxCandidateRank, 62u);
// Alpha codes of a texel (engine/texturing/atlas_fill.h reads them too):
VKTEX_CONST(uint, kTexelFree, 0u);        // no owner (never written)
VKTEX_CONST(uint, kTexelUnsampled, 1u);   // owned, no photo saw it so far
VKTEX_CONST(uint, kTexelStrictBase, 255u);   // strict sample of rank r: 255 - r
VKTEX_CONST(uint, kTexelLenientBase, 192u);  // lenient sample of rank r: 192 - r (> strict codes of rank 62: 193)
VKTEX_CONST(uint, kTexelRejectedBase, 129u);  // sample of rank r from a rejected photo: 129 - r (< lenient codes: 130)

// Relative depth tolerance: kTexelDepthTolerance pixel footprints of the
// ideal frame (a footprint at depth z is z / f), as for sub-pixel faces.
VKTEX_CONST(float, kTexelDepthTolerance, 2.0f);

// World point (relative to the raster origin) of page texel position (x, y):
// p0 + pu * x + pv * y. w components are 0.
struct TexelFaceGpu {
    vec4 p0;
    vec4 pu;
    vec4 pv;
};

// Photo pixel of page texel position (x, y) in affine mode:
// (a.x, a.y) + (a.z, a.w) * x + (b.x, b.y) * y; b.z = 1 when valid (all three
// corners in front of the camera), else 0 (the face is not sampled).
struct TexelAffineGpu {
    vec4 a;
    vec4 b;
};

// Read as a std140 uniform block: vec4 and 4-byte scalar members only, so
// std140 places them where the host's std430-like layout does.
struct TexelPhotoParams {
    CameraModelGpu camera;   // the real photo and the ideal frame (face_stats_cpu.h cameraModelGpu)
    vec4 rotation0;          // world -> camera rotation rows (w = 0)
    vec4 rotation1;
    vec4 rotation2;
    vec4 translation;        // camera-space position of the raster origin
    vec4 ideal_projection;   // ideal frame (fx, fy, cx, cy)
    uint photo_width;
    uint photo_height;
    uint frame_width;
    uint frame_height;
    float depth_tolerance;   // kTexelDepthTolerance / f
    float near_plane;        // camera-space z below which a point is not seen
    uint flags;              // kTexelFlag*
    int silhouette_px;       // the guard's reach beyond the 4 x 4 window, ideal pixels
    vec4 gain;               // per-channel exposure gain applied to the sampled colour (w unused)
    vec4 consistency;        // x: the photo's noise sigma (8-bit levels), y: misregistration allowance (pixels);
                             // z, w unused (texel_consistency_sample.comp)
};

struct TexelSamplePush {
    uint page_width;
    uint page_height;
    uint tiles_x;      // tiles per page row
    uint tile_count;   // entries of tiles[]
    uint band_y0;      // first ideal-frame row of the band in keys[]
    uint band_rows;
    uint tile_offset;  // compact pass: first entry of tiles[] it lists
    uint work_count;   // sample pass: entries of work[]
};

#ifdef __cplusplus
static_assert(sizeof(TexelFaceGpu) == 48);
static_assert(sizeof(TexelAffineGpu) == 32);
static_assert(sizeof(TexelPhotoParams) == 208 && offsetof(TexelPhotoParams, consistency) == 192 && offsetof(TexelPhotoParams, gain) == 176 && offsetof(TexelPhotoParams, rotation0) == 64 &&
              offsetof(TexelPhotoParams, ideal_projection) == 128 && offsetof(TexelPhotoParams, photo_width) == 144 &&
              offsetof(TexelPhotoParams, depth_tolerance) == 160);
static_assert(sizeof(TexelSamplePush) == 32);
#endif

// Alpha code of a sample of rank `rank`.
VKTEX_FN uint texelCode(bool strict, uint rank) {
    return strict ? kTexelStrictBase - rank : kTexelLenientBase - rank;
}
// The candidate rank an alpha code of a sampled texel (code >= 2) stands for.
VKTEX_FN uint texelCodeRank(uint code) {
    if (code > kTexelLenientBase) return kTexelStrictBase - code;
    if (code > kTexelRejectedBase) return kTexelLenientBase - code;
    return kTexelRejectedBase - code;
}
// ... and of a sample from a photo the consistency test rejected there.
VKTEX_FN uint texelCodeChecked(bool strict, bool rejected, uint rank) {
    return rejected ? kTexelRejectedBase - rank : texelCode(strict, rank);
}

#ifdef __cplusplus
}  // namespace vktex::shader
#endif

#endif
