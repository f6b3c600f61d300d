// Accumulates one band of the visibility buffer into per-face fixed-point sums
// (face_stats_shared.h). Each invocation walks a run of kFaceStatsRunLength
// pixels of one row; per pixel won by a face and falling inside the real photo
// it adds the bilinear colour and gradient magnitude (only inside a surface,
// see sameSurface; without kWithGmi neither, and the GMI sum stays 0) at the
// distorted position and |cos| between the face normal (precomputed per photo
// by face_stats_subpixel.comp) and the pixel's ray, in registers, and flushes
// them with 64-bit atomicAdd only when the face changes or the run ends.
// Grid-stride over the runs face_stats_runs.comp listed (those holding a key),
// in any order: the sums are integers.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "face_stats_shared.h"
#include "visibility_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kFaceStatsGroupSize) in;

layout(binding = kFaceStatsBindingKeys) uniform usamplerBuffer keys;  // texel_fetch_glsl.h
layout(binding = kFaceStatsBindingPhoto) uniform usamplerBuffer photo;
layout(binding = kFaceStatsBindingGradient) uniform samplerBuffer gradient;
layout(std430, binding = kFaceStatsBindingSumGmi) buffer SumGmi { uint64_t sum_gmi[]; };
layout(std430, binding = kFaceStatsBindingSumCos) buffer SumCos { uint64_t sum_cos[]; };
layout(std430, binding = kFaceStatsBindingSumR) buffer SumR { uint64_t sum_r[]; };
layout(std430, binding = kFaceStatsBindingSumG) buffer SumG { uint64_t sum_g[]; };
layout(std430, binding = kFaceStatsBindingSumB) buffer SumB { uint64_t sum_b[]; };
layout(std430, binding = kFaceStatsBindingVisible) buffer Visible { uint visible[]; };
layout(std430, binding = kFaceStatsBindingNormals) readonly buffer Normals { vec4 normals[]; };
layout(std430, binding = kFaceStatsBindingRuns) readonly buffer Runs { uint runs[]; };
layout(std430, binding = kFaceStatsBindingRunCount) readonly buffer RunCount { uint run_count; };

layout(push_constant) uniform Push { FaceStatsPush pc; };
layout(constant_id = kFaceStatsSpecWithGmi) const bool kWithGmi = true;

// The current face's partial sums.
uint64_t acc_gmi, acc_cos, acc_r, acc_g, acc_b;
uint acc_count;

void flush(uint face) {
    if (acc_count == 0u) return;
    if (kWithGmi) atomicAdd(sum_gmi[face], acc_gmi);
    atomicAdd(sum_cos[face], acc_cos);
    atomicAdd(sum_r[face], acc_r);
    atomicAdd(sum_g[face], acc_g);
    atomicAdd(sum_b[face], acc_b);
    atomicAdd(visible[face], acc_count);
    acc_gmi = acc_cos = acc_r = acc_g = acc_b = 0ul;
    acc_count = 0u;
}

void main() {
    const uint runs_per_row = (pc.frame_width + kFaceStatsRunLength - 1u) / kFaceStatsRunLength;
    const uint total = run_count;
    const uint stride = gl_NumWorkGroups.x * kFaceStatsGroupSize;
    for (uint listed = gl_GlobalInvocationID.x; listed < total; listed += stride) {
        const uint id = runs[listed];
        const uint row = id / runs_per_row;
        const uint x0 = (id % runs_per_row) * kFaceStatsRunLength;
        const uint x1 = min(x0 + kFaceStatsRunLength, pc.frame_width);
        const float py = float(pc.band_y0 + row) + 0.5f;
        acc_gmi = acc_cos = acc_r = acc_g = acc_b = 0ul;
        acc_count = 0u;
        uint current = kNoFace;
        vec3 normal = vec3(0.0f);
        // The row's keys slide through registers: each is loaded once as the
        // right neighbour and then serves as the pixel and the left neighbour.
        const uint row_start = row * pc.frame_width;
        uint64_t left = x0 > 0u ? fetchKey(keys, row_start + x0 - 1u) : kEmptyKey;
        uint64_t right = fetchKey(keys, row_start + x0);
        for (uint x = x0; x < x1; ++x) {
            const uint64_t key = right;
            const uint64_t key_left = left;
            const uint i = row_start + x;
            right = x + 1u < pc.frame_width ? fetchKey(keys, i + 1u) : kEmptyKey;
            left = key;
            const uint face = keyFace(key);
            if (key == kEmptyKey || face >= pc.face_count) continue;
            if (face != current) {
                if (current != kNoFace) flush(current);
                current = face;
                normal = normals[face].xyz;
            }
            const vec2 ideal = idealPixelToNormalized(pc.camera, vec2(float(x) + 0.5f, py));
            const vec2 pos = normalizedToPhotoPixel(pc.camera, ideal);
            if (!insidePhoto(pos, pc.photo_width, pc.photo_height)) continue;
            const BilinearTaps t = bilinearTaps(pos, pc.photo_width, pc.photo_height);
            const uint t00 = fetchUint(photo, t.i00), t10 = fetchUint(photo, t.i10), t01 = fetchUint(photo, t.i01),
                       t11 = fetchUint(photo, t.i11);
            // The texel containing pos is one of the four taps (nearestTexel:
            // the second column/row exactly when the weight is >= 1/2).
            if (maskedTexel(t.ty >= 0.5f ? (t.tx >= 0.5f ? t11 : t01) : (t.tx >= 0.5f ? t10 : t00))) continue;
            const vec3 colour = bilerpRgb8(t00, t10, t01, t11, t.tx, t.ty);
            if (kWithGmi) {
                const float g = bilerp(fetchFloat(gradient, t.i00), fetchFloat(gradient, t.i10), fetchFloat(gradient, t.i01),
                                       fetchFloat(gradient, t.i11), t.tx, t.ty);
                const bool inside =
                    (x == 0u || sameSurface(key, key_left, pc.depth_tolerance)) &&
                    (x + 1u == pc.frame_width || sameSurface(key, right, pc.depth_tolerance)) &&
                    (row == 0u || sameSurface(key, fetchKey(keys, i - pc.frame_width), pc.depth_tolerance)) &&
                    (row + 1u == pc.band_rows || sameSurface(key, fetchKey(keys, i + pc.frame_width), pc.depth_tolerance));
                if (inside) acc_gmi += toFixed(g);
            }
            acc_cos += toFixed(viewCosine(normal, vec3(ideal, 1.0f)));
            acc_r += toFixed(colour.x);
            acc_g += toFixed(colour.y);
            acc_b += toFixed(colour.z);
            acc_count += 1u;
        }
        if (current != kNoFace) flush(current);
    }
}
