// The rasterization rules of the visibility buffer, written once in the common
// subset of GLSL and C++ so the GPU shaders and the CPU reference rasterizer
// (engine/visibility/cpu_raster.cpp) run literally the same arithmetic and agree
// bit for bit on lavapipe. Include shared.h first.
//
// Rules (what a photogrammetrist can rely on):
//  - Image plane: the photo's ideal (undistorted) pinhole plane, IdealFrame on the
//    host. Pixel (i, j) is sampled at its centre (i + 0.5, j + 0.5), COLMAP's
//    corner-origin convention.
//  - Vertices are transformed to camera space in float (rotation rows, then
//    translation, fixed order), projected with one reciprocal 1/z, and snapped to
//    a fixed-point grid of 1/kSubpixelScale pixel. Everything after snapping is
//    exact integer arithmetic (int64 edge functions), so shared edges are covered
//    exactly once: a pixel centre on an edge belongs to the triangle for which the
//    edge is a top or left edge (D3D/Vulkan top-left rule, y pointing down).
//  - Triangles are clipped in camera space against the near plane z = near and a
//    guard band far outside the frame (so fixed-point coordinates cannot overflow),
//    never wrapped around. Clipped points are computed from the inside endpoint of
//    each edge, so two faces sharing a clipped edge get the same new vertex.
//  - Depth is 1/z interpolated linearly in screen space (exact for perspective),
//    stored as key = (~floatBits(1/z)) << 32 | face: a smaller key is nearer, and
//    equal depths resolve to the lower face index. 64-bit atomicMin picks the
//    winner, so the result is independent of execution order.
//  - Floating-point steps are marked VKTEX_PRECISE (GLSL `precise`: no fused
//    multiply-add or reassociation); the C++ side is compiled without contraction.
#ifndef VKTEX_SHADERS_RASTER_RULES_H
#define VKTEX_SHADERS_RASTER_RULES_H

#ifdef __cplusplus
#include <bit>
#include <cmath>
#include <glm/glm.hpp>
namespace vktex::shader {
using vec3 = glm::vec3;
using ivec4 = glm::ivec4;
using int64_t = std::int64_t;
#define VKTEX_PRECISE
#define VKTEX_FN inline
#define VKTEX_INOUT_ARRAY(type, name, n) type (&name)[n]
inline uint floatBitsToUint(float f) { return std::bit_cast<uint>(f); }
inline float uintBitsToFloat(uint u) { return std::bit_cast<float>(u); }
inline float floor(float f) { return std::floor(f); }
inline int min(int a, int b) { return a < b ? a : b; }
inline int max(int a, int b) { return a > b ? a : b; }
inline float dot(vec3 a, vec3 b) { return glm::dot(a, b); }
inline vec3 cross(vec3 a, vec3 b) { return glm::cross(a, b); }
#else
#define VKTEX_PRECISE precise
#define VKTEX_FN
#define VKTEX_INOUT_ARRAY(type, name, n) inout type name[n]
#endif

// 1/256 pixel: the precision of D3D11-class hardware; with the guard band below,
// edge-function products stay under 2^62.
VKTEX_CONST(int, kSubpixelBits, 8);
VKTEX_CONST(int, kSubpixelScale, 256);
// Triangles are clipped to +-kGuardBandPixels around the principal point. Larger
// than any frame (frames are at most 2^16 px wide), small enough that fixed-point
// coordinates fit 30 bits.
VKTEX_CONST(float, kGuardBandPixels, 2097152.0);  // 2^21
// A clipped face yields at most 3 + 5 vertices (five planes) -> 6 triangles.
VKTEX_CONST(int, kMaxClipVertices, 8);
// Key of a pixel no face covers.
VKTEX_CONST(uint64_t, kEmptyKey, 0xFFFFFFFFFFFFFFFFul);
VKTEX_CONST(uint, kNoFace, 0xFFFFFFFFu);

// Camera-space position of a world (origin-relative) point: rows of R, then t.
VKTEX_FN vec3 toCameraSpace(vec3 p, vec4 r0, vec4 r1, vec4 r2, vec4 t) {
    VKTEX_PRECISE float x = r0.x * p.x + r0.y * p.y + r0.z * p.z + t.x;
    VKTEX_PRECISE float y = r1.x * p.x + r1.y * p.y + r1.z * p.z + t.y;
    VKTEX_PRECISE float z = r2.x * p.x + r2.y * p.y + r2.z * p.z + t.z;
    return vec3(x, y, z);
}

// Fixed-point ideal-plane position of a camera-space point with z > 0, and its 1/z.
// `intr` = (fx, fy, cx, cy) of the ideal frame, FRAME-ABSOLUTE (never shifted per
// band: a float shift rounds differently in each band). A band at row y0 subtracts
// y0 * kSubpixelScale from the snapped y afterwards, in integers, which is exact,
// so every band sees the frame's fixed-point positions.
VKTEX_FN ivec2 snapToFixed(vec3 c, vec4 intr) {
    VKTEX_PRECISE float inv_z = 1.0f / c.z;
    VKTEX_PRECISE float px = (c.x * inv_z) * intr.x + intr.z;
    VKTEX_PRECISE float py = (c.y * inv_z) * intr.y + intr.w;
    VKTEX_PRECISE float sx = floor(px * float(kSubpixelScale) + 0.5f);
    VKTEX_PRECISE float sy = floor(py * float(kSubpixelScale) + 0.5f);
    return ivec2(int(sx), int(sy));
}

VKTEX_FN float inverseDepth(vec3 c) {
    VKTEX_PRECISE float inv_z = 1.0f / c.z;
    return inv_z;
}

// Twice the signed area of (a, b, p) in fixed-point units: > 0 when p is to the
// right of a->b in a y-down image (clockwise on screen = positive).
VKTEX_FN int64_t edgeFunction(ivec2 a, ivec2 b, ivec2 p) {
    return int64_t(b.x - a.x) * int64_t(p.y - a.y) - int64_t(b.y - a.y) * int64_t(p.x - a.x);
}

// For a triangle with positive edgeFunction orientation in a y-down image: an edge
// is "top" when horizontal with the interior below it, "left" when it goes up
// (interior to its right on screen means it runs towards smaller y).
VKTEX_FN bool isTopLeftEdge(ivec2 a, ivec2 b) {
    bool top = (a.y == b.y) && (b.x > a.x);
    bool left = b.y < a.y;
    return top || left;
}

// Edge bias: pixel centres exactly on a non-top-left edge are excluded.
VKTEX_FN int64_t edgeBias(ivec2 a, ivec2 b) { return isTopLeftEdge(a, b) ? int64_t(0) : int64_t(-1); }

// Fixed-point position of pixel (i, j)'s centre.
VKTEX_FN ivec2 pixelCentreFixed(int i, int j) {
    return ivec2(i * kSubpixelScale + kSubpixelScale / 2, j * kSubpixelScale + kSubpixelScale / 2);
}

// Interpolated 1/z at a pixel from the three (non-negative) edge values, which sum
// to the doubled triangle area; inv_area = 1 / float(area).
VKTEX_FN float interpolateInverseDepth(int64_t w0, int64_t w1, int64_t w2, float iz0, float iz1, float iz2, float inv_area) {
    VKTEX_PRECISE float s = float(w0) * iz0 + float(w1) * iz1 + float(w2) * iz2;
    VKTEX_PRECISE float r = s * inv_area;
    return r;
}

// Pixel key: nearer (larger 1/z) gives a smaller key; ties go to the lower face.
VKTEX_FN uint64_t packKey(float inv_z, uint face) {
    uint depth_bits = 0xFFFFFFFFu - floatBitsToUint(inv_z > 0.0f ? inv_z : 0.0f);
    return (uint64_t(depth_bits) << 32) | uint64_t(face);
}
VKTEX_FN uint keyFace(uint64_t key) { return uint(key & 0xFFFFFFFFul); }
VKTEX_FN float keyInverseDepth(uint64_t key) { return uintBitsToFloat(0xFFFFFFFFu - uint(key >> 32)); }

// Signed distance of camera-space point c to clip plane k (>= 0 inside):
// 0: z >= near, 1..4: |x| <= g.x z and |y| <= g.y z (guard band, g in normalised units).
VKTEX_FN float clipDistance(vec3 c, int k, float near, vec2 g) {
    VKTEX_PRECISE float d;
    if (k == 0) d = c.z - near;
    else if (k == 1) d = g.x * c.z - c.x;
    else if (k == 2) d = g.x * c.z + c.x;
    else if (k == 3) d = g.y * c.z - c.y;
    else d = g.y * c.z + c.y;
    return d;
}

// Point where edge inside->outside crosses plane k, always computed from the
// inside endpoint so that faces sharing the edge produce the same point.
VKTEX_FN vec3 clipEdge(vec3 inside, vec3 outside, int k, float near, vec2 g) {
    VKTEX_PRECISE float di = clipDistance(inside, k, near, g);
    VKTEX_PRECISE float dout = clipDistance(outside, k, near, g);
    VKTEX_PRECISE float t = di / (di - dout);
    VKTEX_PRECISE vec3 p = inside + (outside - inside) * t;
    if (k == 0) p.z = near;  // exactly on the near plane, whatever the rounding
    return p;
}

// Sutherland-Hodgman clip of the polygon poly[0..n) against the five planes, in
// place. Returns the new vertex count (0 when nothing is left).
VKTEX_FN int clipPolygon(VKTEX_INOUT_ARRAY(vec3, poly, 8), int n, float near, vec2 g) {
    vec3 tmp[8];
    for (int k = 0; k < 5 && n > 0; ++k) {
        int m = 0;
        for (int i = 0; i < n; ++i) {
            vec3 a = poly[i];
            vec3 b = poly[(i + 1) % n];
            bool ain = clipDistance(a, k, near, g) >= 0.0f;
            bool bin = clipDistance(b, k, near, g) >= 0.0f;
            if (ain && m < kMaxClipVertices) { tmp[m] = a; ++m; }
            if (ain != bin && m < kMaxClipVertices) {
                tmp[m] = ain ? clipEdge(a, b, k, near, g) : clipEdge(b, a, k, near, g);
                ++m;
            }
        }
        for (int i = 0; i < m; ++i) poly[i] = tmp[i];
        n = m;
    }
    return n;
}

// ---- Per-face and per-triangle steps shared by cpu_raster.cpp and the setup pass.

// True when c needs no clipping: inside all five planes of clipDistance (what the
// vertex pass flags as kVertexInFront). clipPolygon leaves a triangle of three
// such corners unchanged, so taking them directly is only a shortcut.
VKTEX_FN bool insideClipVolume(vec3 c, float near, vec2 g) {
    bool inside = true;
    for (int k = 0; k < 5; ++k) inside = inside && clipDistance(c, k, near, g) >= 0.0f;
    return inside;
}

// Whether the camera (at the camera-space origin) sees the back of the face with
// camera-space corners c0, c1, c2. Faces wind counter-clockwise seen from outside
// (normal n = cross(c1 - c0, c2 - c0) points out); the face is seen from behind
// when n points along the ray from the camera to the face: dot(n, c0) > 0 (any
// point of the plane gives the same sign). Written out in scalars, in glm::cross
// and glm::dot's order, so that no builtin's lowering (fdot3 order, fused
// multiply-add) can change the rounding on the device.
VKTEX_FN bool isBackFacing(vec3 c0, vec3 c1, vec3 c2) {
    VKTEX_PRECISE float ax = c1.x - c0.x;
    VKTEX_PRECISE float ay = c1.y - c0.y;
    VKTEX_PRECISE float az = c1.z - c0.z;
    VKTEX_PRECISE float bx = c2.x - c0.x;
    VKTEX_PRECISE float by = c2.y - c0.y;
    VKTEX_PRECISE float bz = c2.z - c0.z;
    VKTEX_PRECISE float nx = ay * bz - by * az;
    VKTEX_PRECISE float ny = az * bx - bz * ax;
    VKTEX_PRECISE float nz = ax * by - bx * ay;
    VKTEX_PRECISE float d = nx * c0.x + ny * c0.y + nz * c0.z;
    return d > 0.0f;
}

// Pixel indices [first, last] whose centres (i * kSubpixelScale + kSubpixelScale / 2)
// lie in the fixed-point interval [lo, hi] (one axis of a triangle's bounding box):
// first = ceil((lo - S/2) / S), last = floor((hi - S/2) / S). Arithmetic right
// shift is floor division by S (GLSL sign-extends; C++20 defines >> on negative
// ints as arithmetic); ceil(a / S) = floor((a + S - 1) / S). Empty when first > last.
// No overflow: |lo|, |hi| < 2^30 within the guard band.
VKTEX_FN ivec2 pixelCentreSpan(int lo, int hi) {
    return ivec2((lo - kSubpixelScale / 2 + (kSubpixelScale - 1)) >> kSubpixelBits,
                 (hi - kSubpixelScale / 2) >> kSubpixelBits);
}

// Pixels of a face's projection from the doubled fixed-point area summed (signed,
// exactly, in int64) over its fan triangles: |sum| / (2 * kSubpixelScale^2), a
// power-of-two division, so the float result is the correctly rounded value.
VKTEX_FN float doubledAreaToPixels(int64_t doubled_area) {
    int64_t a = doubled_area < int64_t(0) ? -doubled_area : doubled_area;
    VKTEX_PRECISE float pixels = float(a) / float(2 * kSubpixelScale * kSubpixelScale);
    return pixels;
}

#ifdef __cplusplus
}  // namespace vktex::shader
#endif
#endif
