// Clip pass of the GPU visibility rasterizer, one invocation per face the setup
// pass listed (some corner behind the near plane or outside the guard band): the
// CPU reference's per-face logic for clipped faces — clipPolygon in camera
// space, snapping, FaceRaster from the fan's exact doubled area, then
// rasterizeOrAppend per fan triangle.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "visibility_raster_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kSetupGroupSize) in;

layout(binding = kSetupBindingCamera) uniform usamplerBuffer vertices;  // texel_fetch_glsl.h
layout(binding = kSetupBindingIndices) uniform usamplerBuffer indices;
layout(std430, binding = kSetupBindingFaces) writeonly buffer Faces { GpuFaceRaster faces[]; };
layout(std430, binding = kSetupBindingKeys) buffer Keys { uint64_t keys[]; };
layout(std430, binding = kSetupBindingTriangles) writeonly buffer Triangles { GpuRasterTriangle triangles[]; };
layout(std430, binding = kSetupBindingClipList) readonly buffer ClipList { uint clip_faces[]; };
layout(std430, binding = kSetupBindingCounters) buffer Counters { GpuRasterCounters counters; };

layout(push_constant) uniform Push { SetupPush pc; };

#include "visibility_raster_glsl.h"

void main() {
    const uint i = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * kSetupGroupSize +
                   gl_LocalInvocationID.x;
    if (uint64_t(i) >= counters.clip_faces) return;
    const uint f = clip_faces[i];
    vec3 poly[kMaxClipVertices];
    poly[0] = fetchCameraPosition(vertices, fetchUint(indices, 3u * f));
    poly[1] = fetchCameraPosition(vertices, fetchUint(indices, 3u * f + 1u));
    poly[2] = fetchCameraPosition(vertices, fetchUint(indices, 3u * f + 2u));
    const bool back_facing = isBackFacing(poly[0], poly[1], poly[2]);
    const int n = clipPolygon(poly, 3, pc.near_plane, pc.guard);

    ivec2 fixed_xy[kMaxClipVertices];
    float inv_z[kMaxClipVertices];
    for (int k = 0; k < n; ++k) {
        // Frame-absolute snap, then the band's whole-pixel shift in integers.
        fixed_xy[k] = snapToFixed(poly[k], pc.intrinsics) - ivec2(0, pc.band_y_fixed);
        inv_z[k] = inverseDepth(poly[k]);
    }
    int64_t doubled_area = 0;
    for (int k = 1; k + 1 < n; ++k) doubled_area += edgeFunction(fixed_xy[0], fixed_xy[k], fixed_xy[k + 1]);
    const uint flags = (n >= 3 ? kFaceInFront : 0u) | (back_facing ? kFaceBackFacing : 0u);
    faces[f] = GpuFaceRaster(doubledAreaToPixels(doubled_area), flags, 0u, 0u);
    if (n < 3 || (pc.cull_back_faces != 0u && back_facing)) return;

    uint small_triangles = 0u;
    for (int k = 1; k + 1 < n; ++k)
        small_triangles += rasterizeOrAppend(fixed_xy[0], fixed_xy[k], fixed_xy[k + 1],
                                             vec3(inv_z[0], inv_z[k], inv_z[k + 1]), f, pc.width, pc.band_height,
                                             pc.triangle_capacity);
    if (small_triangles != 0u) atomicAdd(counters.small_triangles, uint64_t(small_triangles));
}
