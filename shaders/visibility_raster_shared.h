// Push constants, bindings, work-list records and constants of the GPU visibility
// rasterizer's passes (host side engine/visibility/gpu_raster.cpp):
//   visibility_vertex.comp  one invocation per vertex: camera space, snapping;
//   visibility_setup.comp   one per face: faces that need no clipping (nearly all);
//                           the others go to the clip list;
//   visibility_clip.comp    one per listed face: near/guard clipping, fan;
//   visibility_bin.comp     one per large triangle: its tile work items;
//   visibility_tiles.comp   one invocation per row of a 16x16 tile work item.
// Clipping and binning are separate passes rather than branches of the setup
// pass because SIMD CPU drivers (lavapipe) execute both sides of a divergent
// branch: rare, long code would be paid for by every face.
// Layout rules: see shared.h. Includes visibility_shared.h and raster_rules.h.
#ifndef VKTEX_SHADERS_VISIBILITY_RASTER_SHARED_H
#define VKTEX_SHADERS_VISIBILITY_RASTER_SHARED_H

#include "visibility_shared.h"
#include "raster_rules.h"

#ifdef __cplusplus
namespace vktex::shader {
#endif

// Vertex, setup, clip and bin passes: one invocation per element; 64 is a
// multiple of every common subgroup size (8..64), so no subgroup runs half empty.
VKTEX_CONST(uint, kVertexGroupSize, 64);
VKTEX_CONST(uint, kSetupGroupSize, 64);
// Tile pass: work items are 16x16-pixel tiles of a large triangle; one
// invocation per tile row (16), stepping along it, so edge functions are
// evaluated once per row. Tiles of 16 keep a tile's rows within 16 cache lines
// of keys and bound the wasted work of a tile a triangle only touches.
VKTEX_CONST(int, kTileSizeBits, 4);
VKTEX_CONST(int, kTileSize, 16);
// Items per tile-pass workgroup: 4 x 16 rows = 64 invocations, a multiple of
// every common subgroup size.
VKTEX_CONST(uint, kTileItemsPerGroup, 4u);
// Triangles whose clamped pixel-centre bounding box holds at most this many
// pixels are rasterized by the setup (or clip) thread itself, visiting only the
// covered span of each row; larger ones go through the bin and tile passes,
// which spread them over many invocations. Measured on lavapipe (sceaux, 175k
// faces at 2832x2128: 256 -> 1.45x, 1024 -> 1.04x the work of 4096); the result
// does not depend on it.
VKTEX_CONST(uint, kSmallTriangleMaxPixels, 4096u);
// ... and whose corners span at most this many fixed-point units per axis: edge
// values inside the box are then below 2 * (2^15 - 1)^2 < 2^31, so the thread
// steps them in int32 (exact, and far cheaper than int64 on SIMD CPUs).
VKTEX_CONST(int, kSmallTriangleMaxExtent, 32767);
// Tile coordinates are packed as (ty << 16) | tx: frames are at most 2^16 pixels
// wide, i.e. 2^12 tiles.
VKTEX_CONST(uint, kTileCoordBits, 16u);
VKTEX_CONST(uint, kTileCoordMask, 0xFFFFu);

// A triangle the setup or clip pass hands to the bin and tile passes: fixed-point
// corners with positive orientation (edgeFunction(v0, v1, v2) > 0), band-relative y.
struct GpuRasterTriangle {
    ivec4 v01;      // (v0.x, v0.y, v1.x, v1.y)
    ivec4 v2_face;  // (v2.x, v2.y, int(face), 0)
    vec4 inv_z;     // (1/z at v0, v1, v2, 1 / float(doubled area))
};

// One tile-pass work item: triangle index and packed tile coordinate.
struct GpuTileItem {
    uint triangle;
    uint tile;  // (ty << kTileCoordBits) | tx, tiles of the band
};

// Counters the passes increment (uint64 so a huge list cannot wrap). The
// triangle and item counters keep counting past capacity: then they hold the
// capacity the host must provide before rerunning the band. The clip list holds
// one entry per face, so it cannot overflow.
struct GpuRasterCounters {
    uint64_t triangles;        // large triangles appended (needed)
    uint64_t tile_items;       // tile items appended (needed)
    uint64_t small_triangles;  // triangles rasterized by the setup and clip threads
    uint64_t clip_faces;       // faces appended to the clip list
};

struct VertexPush {
    vec4 rotation0;   // world-to-camera rotation rows, translation (RasterView)
    vec4 rotation1;
    vec4 rotation2;
    vec4 translation;
    vec4 intrinsics;  // (fx, fy, cx, cy) of the ideal frame, frame-absolute cy
    vec2 guard;       // guard band in normalised units (clipDistance's g)
    float near_plane;
    int band_y_fixed;  // band.y0 * kSubpixelScale, subtracted after snapping
    uint vertex_count;
    uint pad0;
    uint pad1;
    uint pad2;
};

// Setup, clip and bin passes.
struct SetupPush {
    vec4 intrinsics;  // as VertexPush
    vec2 guard;
    float near_plane;
    int band_y_fixed;
    uint face_count;   // setup: faces; clip and bin read their counts from GpuRasterCounters
    uint width;        // frame width = key row length
    uint band_height;  // rows of the band
    uint cull_back_faces;  // 1: back-facing faces are not rasterized
    uint triangle_capacity;  // GpuRasterTriangle slots
    uint item_capacity;      // GpuTileItem slots
    uint pad0;
    uint pad1;
};

struct TilePush {
    uint item_count;  // valid items (<= capacity)
    uint width;
    uint band_height;
    uint pad0;
};

#ifdef __cplusplus
static_assert(sizeof(GpuRasterTriangle) == 48 && offsetof(GpuRasterTriangle, inv_z) == 32);
static_assert(sizeof(GpuTileItem) == 8);
static_assert(sizeof(GpuRasterCounters) == 32 && offsetof(GpuRasterCounters, small_triangles) == 16 &&
              offsetof(GpuRasterCounters, clip_faces) == 24);
static_assert(sizeof(VertexPush) == 112 && offsetof(VertexPush, intrinsics) == 64 &&
              offsetof(VertexPush, guard) == 80 && offsetof(VertexPush, near_plane) == 88 &&
              offsetof(VertexPush, band_y_fixed) == 92 && offsetof(VertexPush, vertex_count) == 96);
static_assert(sizeof(SetupPush) == 64 && offsetof(SetupPush, guard) == 16 && offsetof(SetupPush, near_plane) == 24 &&
              offsetof(SetupPush, band_y_fixed) == 28 && offsetof(SetupPush, face_count) == 32 &&
              offsetof(SetupPush, cull_back_faces) == 44 && offsetof(SetupPush, item_capacity) == 52);
static_assert(sizeof(TilePush) == 16);
#endif

// Bindings (set 0) of each pass.
VKTEX_CONST(uint, kVertexBindingPositions, 0);  // vec4 positions[] (read)
VKTEX_CONST(uint, kVertexBindingCamera, 1);     // GpuCameraVertex vertices[] (written)
VKTEX_CONST(uint, kVertexBindingCount, 2);

// Setup and clip passes (the same layout).
VKTEX_CONST(uint, kSetupBindingCamera, 0);     // GpuCameraVertex vertices[] (read as R32G32B32A32_UINT texels)
VKTEX_CONST(uint, kSetupBindingIndices, 1);    // uint indices[] (read as R32_UINT texels)
VKTEX_CONST(uint, kSetupBindingFaces, 2);      // GpuFaceRaster faces[] (written)
VKTEX_CONST(uint, kSetupBindingKeys, 3);       // uint64_t keys[] (atomicMin)
VKTEX_CONST(uint, kSetupBindingTriangles, 4);  // GpuRasterTriangle triangles[] (appended)
VKTEX_CONST(uint, kSetupBindingClipList, 5);   // uint clip_faces[] (setup appends, clip reads)
VKTEX_CONST(uint, kSetupBindingCounters, 6);   // GpuRasterCounters (atomicAdd)
VKTEX_CONST(uint, kSetupBindingCount, 7);

VKTEX_CONST(uint, kBinBindingTriangles, 0);  // GpuRasterTriangle triangles[] (read)
VKTEX_CONST(uint, kBinBindingItems, 1);      // GpuTileItem items[] (appended)
VKTEX_CONST(uint, kBinBindingCounters, 2);   // GpuRasterCounters (atomicAdd)
VKTEX_CONST(uint, kBinBindingCount, 3);

VKTEX_CONST(uint, kTileBindingTriangles, 0);  // GpuRasterTriangle triangles[] (read as R32G32B32A32_UINT texels)
VKTEX_CONST(uint, kTileBindingItems, 1);      // GpuTileItem items[] (read as R32G32_UINT texels)
VKTEX_CONST(uint, kTileBindingKeys, 2);       // uint64_t keys[] (atomicMin)
VKTEX_CONST(uint, kTileBindingCount, 3);

#ifndef __cplusplus
// GLSL helpers of several passes (pure functions).

// Key of triangle (v0, v1, v2) (positive orientation) at pixel (x, y), or
// kEmptyKey when the centre is not covered. `bias` = edgeBias of the edges
// opposite v0, v1, v2; inv_z as in GpuRasterTriangle.
uint64_t pixelKey(ivec2 v0, ivec2 v1, ivec2 v2, i64vec3 bias, vec4 inv_z, uint face, int x, int y) {
    const ivec2 p = pixelCentreFixed(x, y);
    const int64_t w0 = edgeFunction(v1, v2, p);
    const int64_t w1 = edgeFunction(v2, v0, p);
    const int64_t w2 = edgeFunction(v0, v1, p);
    if (w0 + bias.x < 0 || w1 + bias.y < 0 || w2 + bias.z < 0) return kEmptyKey;
    return packKey(interpolateInverseDepth(w0, w1, w2, inv_z.x, inv_z.y, inv_z.z, inv_z.w), face);
}

// Pixel-centre box of triangle (v0, v1, v2) clamped to the band: x range in .xy,
// y range in .zw; empty when x > y or z > w.
ivec4 clampedPixelBox(ivec2 v0, ivec2 v1, ivec2 v2, uint width, uint band_height) {
    const ivec2 xs = pixelCentreSpan(min(v0.x, min(v1.x, v2.x)), max(v0.x, max(v1.x, v2.x)));
    const ivec2 ys = pixelCentreSpan(min(v0.y, min(v1.y, v2.y)), max(v0.y, max(v1.y, v2.y)));
    return ivec4(max(xs.x, 0), min(xs.y, int(width) - 1), max(ys.x, 0), min(ys.y, int(band_height) - 1));
}

#endif

#ifdef __cplusplus
}  // namespace vktex::shader
#endif
#endif
