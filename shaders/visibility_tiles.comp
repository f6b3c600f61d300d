// Tile pass of the GPU visibility rasterizer: each work item is a large triangle
// and one 16x16 tile it may cover; one invocation per tile row steps the three
// edge functions along its 16 pixels (exact int64 additions; one evaluation per
// row instead of per pixel) and keeps the nearer key with 64-bit atomicMin.
// kTileItemsPerGroup items share a workgroup.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "visibility_raster_shared.h"

layout(local_size_x = kTileSize, local_size_y = kTileItemsPerGroup) in;

layout(binding = kTileBindingTriangles) uniform usamplerBuffer triangles;  // three RGBA32UI texels each
layout(binding = kTileBindingItems) uniform usamplerBuffer items;          // one RG32UI texel each
layout(std430, binding = kTileBindingKeys) buffer Keys { uint64_t keys[]; };

layout(push_constant) uniform Push { TilePush pc; };

void main() {
    // 2D grid when the groups exceed one dimension's workgroup count.
    const uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    const uint item_index = group * kTileItemsPerGroup + gl_LocalInvocationID.y;
    if (item_index >= pc.item_count) return;
    const uvec2 item_texel = texelFetch(items, int(item_index)).xy;
    const GpuTileItem item = GpuTileItem(item_texel.x, item_texel.y);
    const int y = int((item.tile >> kTileCoordBits) << kTileSizeBits) + int(gl_LocalInvocationID.x);
    if (y >= int(pc.band_height)) return;
    const int x0 = int((item.tile & kTileCoordMask) << kTileSizeBits);
    const int columns = min(kTileSize, int(pc.width) - x0);

    const GpuRasterTriangle t = GpuRasterTriangle(ivec4(texelFetch(triangles, int(3u * item.triangle))),
                                                  ivec4(texelFetch(triangles, int(3u * item.triangle + 1u))),
                                                  uintBitsToFloat(texelFetch(triangles, int(3u * item.triangle + 2u))));
    const ivec2 v0 = t.v01.xy, v1 = t.v01.zw, v2 = t.v2_face.xy;
    const uint face = uint(t.v2_face.z);
    const i64vec3 bias = i64vec3(edgeBias(v1, v2), edgeBias(v2, v0), edgeBias(v0, v1));
    const ivec2 p = pixelCentreFixed(x0, y);
    // Edge k is the one opposite corner k (as in pixelKey); one pixel right adds
    // -(b.y - a.y) * kSubpixelScale to edge a->b.
    i64vec3 w = i64vec3(edgeFunction(v1, v2, p), edgeFunction(v2, v0, p), edgeFunction(v0, v1, p));
    const i64vec3 step_x = -i64vec3(v2.y - v1.y, v0.y - v2.y, v1.y - v0.y) * int64_t(kSubpixelScale);
    uint index = uint(y) * pc.width + uint(x0);
    for (int i = 0; i < columns; ++i) {
        const i64vec3 biased = w + bias;
        if ((biased.x | biased.y | biased.z) >= 0) {
            const float inv_z = interpolateInverseDepth(w.x, w.y, w.z, t.inv_z.x, t.inv_z.y, t.inv_z.z, t.inv_z.w);
            atomicMin(keys[index], packKey(inv_z, face));
        }
        w += step_x;
        ++index;
    }
}
