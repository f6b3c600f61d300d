// Per-(face, photo) statistics (engine/visibility/face_stats.h): push constants,
// bindings, fixed-point scales, and the per-sample arithmetic, written once in
// the common subset of GLSL and C++ so photo_gradient.comp,
// face_stats_accumulate.comp, face_stats_subpixel.comp and the CPU reference
// (engine/visibility/face_stats_cpu.cpp) compute the same numbers. Buffer reads
// stay on each side; what is shared is everything after the fetch. Layout rules:
// see shared.h.
#ifndef VKTEX_SHADERS_FACE_STATS_SHARED_H
#define VKTEX_SHADERS_FACE_STATS_SHARED_H

#include "shared.h"
#include "camera_model.h"

#ifdef __cplusplus
namespace vktex::shader {
#endif

// ---- photo_gradient.comp: per photo pixel the Sobel gradient magnitude of luminance.

// Any grid of at least one workgroup covers the photo (photo_gradient.comp
// takes its strips grid-stride); callers that think in tiles may dispatch
// ceil(w / kGradientGroupSide) x ceil(h / kGradientGroupSide) groups.
VKTEX_CONST(uint, kGradientGroupSide, 8);
// photo_gradient.comp walks strips of kGradientStripWidth columns (one
// invocation each, a workgroup per strip) by kGradientStripRows rows (sliding
// a 3 x 3 window down its column). 64 columns: see kFaceStatsGroupSize; 64 rows: the two apron rows a strip reads
// again cost ~3%, while a 6 MP photo still has ~1.5k strips to spread.
VKTEX_CONST(uint, kGradientStripWidth, 64);
VKTEX_CONST(uint, kGradientStripRows, 64);
VKTEX_CONST(uint, kGradientBindingPhoto, 0);     // uint photo[]: packed RGBA8 (R in the low byte), row-major
VKTEX_CONST(uint, kGradientBindingGradient, 1);  // float gradient[]: one per photo pixel, written

struct PhotoGradientPush {
    uint width;  // photo pixels
    uint height;
    uint pad0;
    uint pad1;
};

// ---- face_stats_accumulate.comp / face_stats_subpixel.comp.

// Invocations per workgroup: 64, a multiple of every common subgroup size.
VKTEX_CONST(uint, kFaceStatsGroupSize, 64);
// Specialization constant (bool) of the accumulate and sub-pixel passes:
// whether they gather the gradient integral (GMI). Without it (a job whose
// view selection does not use GMI) no gradient image is made and the sums
// stay 0; on a CPU device (lavapipe runs a shader's whole code for every SIMD
// vector) the dead gradient reads and surface tests then cost nothing.
VKTEX_CONST(uint, kFaceStatsSpecWithGmi, 0);
// Pixels of one row an accumulate invocation walks before it is done; it
// flushes its partial sums with atomics only when the face changes (or at the
// end of the run), so a face covering millions of pixels costs one set of
// atomics per run, not per pixel. 64: ~1.6% of the per-pixel atomic traffic
// while a 6 MP photo still has ~94k invocations to spread over the device.
VKTEX_CONST(uint, kFaceStatsRunLength, 64);
// Vulkan guarantees at least this many workgroups per dispatch dimension;
// larger grids are covered by grid-stride loops in the shaders.
VKTEX_CONST(uint, kMaxGroupsPerDimension, 65535);

// Sums are 64-bit fixed point: each sample is truncated to a multiple of
// 1/kFixedScale and the integers are added, so the total does not depend on the
// order the atomics land in (float sums would). 2^32: a sample is at most 1
// (colour and cosine are 0..1, the gradient magnitude at most sqrt(1/2), see
// sobelMagnitude), so a sum stays below 2^64 for fewer than 2^32 samples — a face
// covering a whole 4-gigapixel photo, while a photo must fit one binding (under
// 2^30 pixels) — and the truncation error per sample is
// 2.3e-10, far below an 8-bit step (3.9e-3). Multiplying a float by a power of
// two is exact, so the truncation is the only rounding.
VKTEX_CONST(float, kFixedScale, 4294967296.0);  // 2^32

// Bindings (set 0). Both shaders use the same layout; each reads what it needs.
VKTEX_CONST(uint, kFaceStatsBindingKeys, 0);            // uint64_t keys[]: the band, band_rows x frame_width
VKTEX_CONST(uint, kFaceStatsBindingCameraVertices, 1);  // GpuCameraVertex[] of the view
VKTEX_CONST(uint, kFaceStatsBindingIndices, 2);         // uint indices[]: 3 per face
VKTEX_CONST(uint, kFaceStatsBindingFaceRaster, 3);      // GpuFaceRaster[] per face
VKTEX_CONST(uint, kFaceStatsBindingPhoto, 4);           // uint photo[] (see kGradientBindingPhoto)
VKTEX_CONST(uint, kFaceStatsBindingGradient, 5);        // float gradient[] per photo pixel
VKTEX_CONST(uint, kFaceStatsBindingSumGmi, 6);          // uint64_t per face: sum of gradient magnitude
VKTEX_CONST(uint, kFaceStatsBindingSumCos, 7);          // uint64_t per face: sum of |cos|
VKTEX_CONST(uint, kFaceStatsBindingSumR, 8);            // uint64_t per face: sum of red (0..1)
VKTEX_CONST(uint, kFaceStatsBindingSumG, 9);            // uint64_t per face: sum of green
VKTEX_CONST(uint, kFaceStatsBindingSumB, 10);           // uint64_t per face: sum of blue
VKTEX_CONST(uint, kFaceStatsBindingVisible, 11);        // uint per face: visible pixels inside the photo
VKTEX_CONST(uint, kFaceStatsBindingSubpixel, 12);       // uint per face: 1 when the centroid test passed
VKTEX_CONST(uint, kFaceStatsBindingNormals, 13);        // vec4 per face: camera-space unit normal (faceNormal), w = 0
VKTEX_CONST(uint, kFaceStatsBindingRuns, 14);      // uint runs[]: the band's runs holding a key (face_stats_runs.comp)
VKTEX_CONST(uint, kFaceStatsBindingRunCount, 15);  // uint: entries of runs[]
VKTEX_CONST(uint, kFaceStatsBindingCount, 16);

// face_stats_subpixel.comp runs in three modes: after each band, the centroid
// depth test (sets the subpixel flag); once per photo after the last band, the
// centroid sample of every flagged face that still has no visible pixel
// (written into its sums, which are zero for such a face).
VKTEX_CONST(uint, kSubpixelModeTest, 0);
VKTEX_CONST(uint, kSubpixelModeSample, 1);
// And once per photo before its first band: every face's unit normal into
// kFaceStatsBindingNormals, so the accumulate pass does not rebuild it (six
// loads and two normalizations) each time a run meets another face.
VKTEX_CONST(uint, kSubpixelModeNormals, 2);

struct FaceStatsPush {
    CameraModelGpu camera;
    vec4 ideal_projection;  // ideal frame (fx, fy, cx, cy): camera-space point -> ideal pixel
    uint photo_width;       // pixels of the real photo
    uint photo_height;
    uint frame_width;       // ideal-frame pixels per band row
    uint band_y0;           // first ideal-frame row of the band
    uint band_rows;
    uint face_count;
    float depth_tolerance;  // relative: kSubpixelDepthTolerance pixel footprints / focal length
    uint mode;              // kSubpixelMode*, subpixel pass only
};

#ifdef __cplusplus
static_assert(sizeof(PhotoGradientPush) == 16);
static_assert(sizeof(FaceStatsPush) == 112 && offsetof(FaceStatsPush, ideal_projection) == 64 &&
              offsetof(FaceStatsPush, photo_width) == 80 && offsetof(FaceStatsPush, band_rows) == 96 &&
              offsetof(FaceStatsPush, depth_tolerance) == 104 && offsetof(FaceStatsPush, mode) == 108);
inline float statsSqrt(float x) { return std::sqrt(x); }
#else
float statsSqrt(float x) { return sqrt(x); }
#endif

// ---- The per-sample arithmetic.

// 1/255 and the Rec. 709 luma weights, as decimal literals both compilers round
// the same way (decimal -> double -> float).
VKTEX_CONST(float, kInv255, 0.0039215686274509803);
VKTEX_CONST(float, kLumaR, 0.2126);
VKTEX_CONST(float, kLumaG, 0.7152);
VKTEX_CONST(float, kLumaB, 0.0722);
// The Sobel kernels sum |weights| to 8 per side; dividing by 8 turns the
// response into the luminance change per pixel (a 0 -> 1 step gives 0.5 on
// each of the two pixels beside it), so the magnitude stays within sqrt(1/2).
VKTEX_CONST(float, kSobelNormalization, 0.125);

VKTEX_FN float absf(float x) { return x < 0.0f ? -x : x; }
VKTEX_FN float clamp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }

// 8-bit channel values (0..255) of a packed RGBA8 texel; alpha is not used.
VKTEX_FN vec3 unpackRgb8(uint texel) {
    return vec3(float(texel & 255u), float((texel >> 8u) & 255u), float((texel >> 16u) & 255u));
}

// Rec. 709 luminance of a texel, 0..1.
VKTEX_FN float luminance8(uint texel) {
    vec3 c = unpackRgb8(texel);
    VKTEX_PRECISE float l = (kLumaR * c.x + kLumaG * c.y + kLumaB * c.z) * kInv255;
    return l;
}

// Sobel gradient magnitude from the 3 x 3 luminance neighbourhood, one row
// each (x: left, y: centre, z: right; `centre` holds the pixel itself),
// normalized by kSobelNormalization. Rows as vectors, not a 9-element array:
// lavapipe keeps vectors in registers but may spill a local array.
VKTEX_FN float sobelMagnitude(vec3 above, vec3 centre, vec3 below) {
    VKTEX_PRECISE float gx = (above.z + 2.0f * centre.z + below.z) - (above.x + 2.0f * centre.x + below.x);
    VKTEX_PRECISE float gy = (below.x + 2.0f * below.y + below.z) - (above.x + 2.0f * above.y + above.z);
    VKTEX_PRECISE float m2 = gx * gx + gy * gy;
    VKTEX_PRECISE float m = statsSqrt(m2) * kSobelNormalization;
    return m;
}

// Bilinear footprint of a photo position (pixels, corner origin): the four
// texels around (u - 0.5, v - 0.5), clamped to the edge, and the weights of
// the second column/row.
struct BilinearTaps {
    uint i00, i10, i01, i11;  // texel indices (row-major): top-left, top-right, bottom-left, bottom-right
    float tx, ty;
    float pad0, pad1;
};

VKTEX_FN BilinearTaps bilinearTaps(vec2 pos, uint width, uint height) {
    VKTEX_PRECISE float x = pos.x - 0.5f;
    VKTEX_PRECISE float y = pos.y - 0.5f;
    VKTEX_PRECISE float fx = floor(x);
    VKTEX_PRECISE float fy = floor(y);
    int x0 = int(fx);
    int y0 = int(fy);
    int last_x = int(width) - 1;
    int last_y = int(height) - 1;
    int xa = max(0, min(x0, last_x));
    int xb = max(0, min(x0 + 1, last_x));
    int ya = max(0, min(y0, last_y));
    int yb = max(0, min(y0 + 1, last_y));
    BilinearTaps t;
    t.i00 = uint(ya) * width + uint(xa);
    t.i10 = uint(ya) * width + uint(xb);
    t.i01 = uint(yb) * width + uint(xa);
    t.i11 = uint(yb) * width + uint(xb);
    t.tx = x - fx;
    t.ty = y - fy;
    t.pad0 = 0.0f;
    t.pad1 = 0.0f;
    return t;
}

VKTEX_FN float bilerp(float v00, float v10, float v01, float v11, float tx, float ty) {
    VKTEX_PRECISE float top = v00 + (v10 - v00) * tx;
    VKTEX_PRECISE float bottom = v01 + (v11 - v01) * tx;
    VKTEX_PRECISE float v = top + (bottom - top) * ty;
    return v;
}

// Inside the real photo: [0, width) x [0, height) in pixels.
VKTEX_FN bool insidePhoto(vec2 pos, uint width, uint height) {
    return pos.x >= 0.0f && pos.y >= 0.0f && pos.x < float(width) && pos.y < float(height);
}

// GMI counts the gradient only at pixels inside a surface: a pixel whose four
// neighbours in the visibility buffer (left, right, up, down) all hold the
// same face or a surface within `tolerance` (relative depth) of it. At a
// silhouette or an occlusion edge the photo's gradient is the contrast between
// two surfaces (or the background), not the face's own texture; counted, it
// makes a face seen edge-on on a silhouette look like the sharpest view of it.
// Neighbours outside the frame, or outside the band being accumulated (the
// statistics see one band at a time), count as the same surface.
VKTEX_FN bool sameSurface(uint64_t key, uint64_t neighbour, float tolerance) {
    if (neighbour == kEmptyKey) return false;
    if (keyFace(neighbour) == keyFace(key)) return true;
    VKTEX_PRECISE float ratio = keyInverseDepth(key) / keyInverseDepth(neighbour);  // z_neighbour / z
    return ratio <= 1.0f + tolerance && ratio >= 1.0f / (1.0f + tolerance);
}

// Masks: a photo texel whose alpha is 0 is ignored — by the statistics and by
// texel sampling alike. Per-photo masks (DIR/masks/<photo>.png, zero = ignore,
// COLMAP's convention) are applied by zeroing the alpha of the decoded photo,
// so a photo with its own transparent pixels behaves the same. The texel
// tested is the one containing `pos`, which must be inside the photo.
VKTEX_FN uint nearestTexel(vec2 pos, uint width) {
    return uint(pos.y) * width + uint(pos.x);
}
VKTEX_FN bool maskedTexel(uint packed_rgba8) {
    return (packed_rgba8 >> 24u) == 0u;
}

// Unit normal of a camera-space triangle, or zero when it is degenerate. The
// cross product is scaled by its largest component before normalizing, so tiny
// faces do not underflow.
VKTEX_FN vec3 faceNormal(vec3 a, vec3 b, vec3 c) {
    VKTEX_PRECISE vec3 n = cross(b - a, c - a);
    float m = absf(n.x);
    if (absf(n.y) > m) m = absf(n.y);
    if (absf(n.z) > m) m = absf(n.z);
    if (!(m > 0.0f)) return vec3(0.0f, 0.0f, 0.0f);
    VKTEX_PRECISE vec3 s = vec3(n.x / m, n.y / m, n.z / m);
    VKTEX_PRECISE float len = statsSqrt(dot(s, s));
    VKTEX_PRECISE vec3 u = vec3(s.x / len, s.y / len, s.z / len);
    return u;
}

// |cos| of the angle between a unit normal and a camera-space ray (any
// non-zero length), clamped to 0..1: the face may be seen from behind
// (back_facing tells that apart).
VKTEX_FN float viewCosine(vec3 unit_normal, vec3 ray) {
    VKTEX_PRECISE float len = statsSqrt(dot(ray, ray));
    if (!(len > 0.0f)) return 0.0f;
    VKTEX_PRECISE float c = absf(dot(unit_normal, ray)) / len;
    return clamp01(c);
}

// Bilinear RGB (0..1) from the four packed texels of a BilinearTaps.
VKTEX_FN vec3 bilerpRgb8(uint t00, uint t10, uint t01, uint t11, float tx, float ty) {
    vec3 a = unpackRgb8(t00);
    vec3 b = unpackRgb8(t10);
    vec3 c = unpackRgb8(t01);
    vec3 d = unpackRgb8(t11);
    VKTEX_PRECISE float r = bilerp(a.x, b.x, c.x, d.x, tx, ty) * kInv255;
    VKTEX_PRECISE float g = bilerp(a.y, b.y, c.y, d.y, tx, ty) * kInv255;
    VKTEX_PRECISE float bl = bilerp(a.z, b.z, c.z, d.z, tx, ty) * kInv255;
    return vec3(r, g, bl);
}

// ---- Sub-pixel faces.

VKTEX_FN vec3 triangleCentroid(vec3 a, vec3 b, vec3 c) {
    VKTEX_PRECISE vec3 s = a + b + c;
    VKTEX_PRECISE vec3 m = vec3(s.x / 3.0f, s.y / 3.0f, s.z / 3.0f);
    return m;
}

// Normalized ideal coordinates of a camera-space point with z > 0.
VKTEX_FN vec2 cameraToNormalized(vec3 p) {
    VKTEX_PRECISE float inv_z = 1.0f / p.z;
    VKTEX_PRECISE float x = p.x * inv_z;
    VKTEX_PRECISE float y = p.y * inv_z;
    return vec2(x, y);
}

// Ideal-frame pixel of normalized coordinates; `proj` = (fx, fy, cx, cy).
VKTEX_FN vec2 normalizedToIdealPixel(vec4 proj, vec2 n) {
    VKTEX_PRECISE float x = n.x * proj.x + proj.z;
    VKTEX_PRECISE float y = n.y * proj.y + proj.w;
    return vec2(x, y);
}

// The centroid depth test of a face that won no pixel: passes when the pixel
// under its centroid is empty (nothing there hides it) or holds a surface at
// most `tolerance` (relative) nearer than the centroid:
//   z_centroid <= z_buffer * (1 + tolerance),  evaluated as z_centroid / z_buffer.
VKTEX_FN bool subpixelDepthPasses(float centroid_z, uint64_t key, float tolerance) {
    if (key == kEmptyKey) return true;
    float inv_z = keyInverseDepth(key);
    if (!(inv_z > 0.0f)) return true;  // a surface at infinity hides nothing
    VKTEX_PRECISE float ratio = centroid_z * inv_z;
    VKTEX_PRECISE float limit = 1.0f + tolerance;
    return ratio <= limit;
}

// A sample (>= 0, see kFixedScale) in fixed point, truncated.
#ifdef __cplusplus
inline uint64_t toFixed(float v) { return uint64_t(v * kFixedScale); }
#else
// The same integer as uint64_t(v * kFixedScale), without the float -> uint64
// conversion, which CPU devices without AVX-512 run lane by lane: s < 2^33 is
// split at 2^16 into two parts that convert exactly as int32. hi * 2^16 and
// s - hi * 2^16 are exact (s is a multiple of its ulp, which divides 2^16
// whenever s >= 2^16; below that hi = 0), and lo < 2^16 truncates as s would.
uint64_t toFixed(float v) {
    precise float s = v * kFixedScale;
    precise float hi = floor(s * (1.0f / 65536.0f));
    precise float lo = s - hi * 65536.0f;
    return (uint64_t(int(hi)) << 16) + uint64_t(int(lo));
}
#endif

#ifdef __cplusplus
}  // namespace vktex::shader
#endif
#endif
