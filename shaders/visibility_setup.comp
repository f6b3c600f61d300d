// Setup pass of the GPU visibility rasterizer, one invocation per face: the CPU
// reference's per-face logic (cpu_raster.cpp) for faces whose three corners need
// no clipping — back-face flag, FaceRaster, then rasterizeOrAppend. A face that
// needs clipping is only appended to the clip list (visibility_clip.comp).
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#extension GL_KHR_shader_subgroup_ballot : require

#include "visibility_raster_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kSetupGroupSize) in;

layout(binding = kSetupBindingCamera) uniform usamplerBuffer vertices;  // texel_fetch_glsl.h
layout(binding = kSetupBindingIndices) uniform usamplerBuffer indices;
layout(std430, binding = kSetupBindingFaces) writeonly buffer Faces { GpuFaceRaster faces[]; };
layout(std430, binding = kSetupBindingKeys) buffer Keys { uint64_t keys[]; };
layout(std430, binding = kSetupBindingTriangles) writeonly buffer Triangles { GpuRasterTriangle triangles[]; };
layout(std430, binding = kSetupBindingClipList) writeonly buffer ClipList { uint clip_faces[]; };
layout(std430, binding = kSetupBindingCounters) buffer Counters { GpuRasterCounters counters; };

layout(push_constant) uniform Push { SetupPush pc; };

#include "visibility_raster_glsl.h"

void main() {
    // 2D grid when the face count needs more groups than one dimension holds.
    const uint f = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * kSetupGroupSize +
                   gl_LocalInvocationID.x;
    if (f >= pc.face_count) return;
    const GpuCameraVertex a = fetchCameraVertex(vertices, fetchUint(indices, 3u * f));
    const GpuCameraVertex b = fetchCameraVertex(vertices, fetchUint(indices, 3u * f + 1u));
    const GpuCameraVertex c = fetchCameraVertex(vertices, fetchUint(indices, 3u * f + 2u));
    if ((a.flags & b.flags & c.flags & kVertexInFront) == 0u) {
        clip_faces[uint(atomicAdd(counters.clip_faces, 1ul))] = f;  // one slot per face: cannot overflow
        return;
    }
    // No clipping: the polygon is the three corners (what clipPolygon would return).
    const bool back_facing = isBackFacing(a.camera.xyz, b.camera.xyz, c.camera.xyz);
    const uint flags = kFaceInFront | (back_facing ? kFaceBackFacing : 0u);
    faces[f] = GpuFaceRaster(doubledAreaToPixels(edgeFunction(a.fixed_xy, b.fixed_xy, c.fixed_xy)), flags, 0u, 0u);
    if (pc.cull_back_faces != 0u && back_facing) return;
    const bool small = rasterizeOrAppend(a.fixed_xy, b.fixed_xy, c.fixed_xy, vec3(a.camera.w, b.camera.w, c.camera.w),
                                         f, pc.width, pc.band_height, pc.triangle_capacity) != 0u;
    // One counter update per subgroup, not per face: every invocation adding
    // to one address cost ~8 % of the raster time on lavapipe (46ba69d).
    const uint small_count = subgroupBallotBitCount(subgroupBallot(small));
    if (subgroupElect() && small_count != 0u) atomicAdd(counters.small_triangles, uint64_t(small_count));
}
