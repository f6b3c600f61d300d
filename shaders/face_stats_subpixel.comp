// Faces smaller than a pixel (face_stats.h), one invocation per face,
// grid-stride. Mode kSubpixelModeTest, after each band: a face in front that
// has no visible pixel yet and whose centroid projects into this band and
// inside the real photo gets its subpixel flag when subpixelDepthPasses() at
// the centroid's pixel. Mode kSubpixelModeSample, once after the last band:
// every flagged face that still has no visible pixel gets the colour, gradient
// and |cos| at its centroid written into its sums (zero until then), so the
// result does not depend on how the frame was split into bands. Mode
// kSubpixelModeNormals, once before the first band: every face's unit normal.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "face_stats_shared.h"
#include "visibility_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kFaceStatsGroupSize) in;

layout(binding = kFaceStatsBindingKeys) uniform usamplerBuffer keys;  // texel_fetch_glsl.h
layout(std430, binding = kFaceStatsBindingCameraVertices) readonly buffer Vertices { GpuCameraVertex vertices[]; };
layout(std430, binding = kFaceStatsBindingIndices) readonly buffer Indices { uint indices[]; };
layout(std430, binding = kFaceStatsBindingFaceRaster) readonly buffer Faces { GpuFaceRaster faces[]; };
layout(binding = kFaceStatsBindingPhoto) uniform usamplerBuffer photo;
layout(binding = kFaceStatsBindingGradient) uniform samplerBuffer gradient;
layout(std430, binding = kFaceStatsBindingSumGmi) writeonly buffer SumGmi { uint64_t sum_gmi[]; };
layout(std430, binding = kFaceStatsBindingSumCos) writeonly buffer SumCos { uint64_t sum_cos[]; };
layout(std430, binding = kFaceStatsBindingSumR) writeonly buffer SumR { uint64_t sum_r[]; };
layout(std430, binding = kFaceStatsBindingSumG) writeonly buffer SumG { uint64_t sum_g[]; };
layout(std430, binding = kFaceStatsBindingSumB) writeonly buffer SumB { uint64_t sum_b[]; };
layout(std430, binding = kFaceStatsBindingVisible) readonly buffer Visible { uint visible[]; };
layout(std430, binding = kFaceStatsBindingSubpixel) buffer Subpixel { uint subpixel[]; };
layout(std430, binding = kFaceStatsBindingNormals) writeonly buffer Normals { vec4 normals[]; };

layout(push_constant) uniform Push { FaceStatsPush pc; };
layout(constant_id = kFaceStatsSpecWithGmi) const bool kWithGmi = true;

void testFace(uint f, vec3 centre, vec2 ideal) {
    const vec2 pixel = floor(normalizedToIdealPixel(pc.ideal_projection, ideal));
    // Written so that NaN fails every comparison and is skipped.
    if (!(pixel.x >= 0.0f && pixel.x < float(pc.frame_width))) return;
    if (!(pixel.y >= float(pc.band_y0) && pixel.y < float(pc.band_y0 + pc.band_rows))) return;
    const uint index = (uint(pixel.y) - pc.band_y0) * pc.frame_width + uint(pixel.x);
    if (subpixelDepthPasses(centre.z, fetchKey(keys, index), pc.depth_tolerance)) subpixel[f] = 1u;
}

void sampleFace(uint f, vec3 a, vec3 b, vec3 c, vec3 centre, vec2 pos) {
    const BilinearTaps t = bilinearTaps(pos, pc.photo_width, pc.photo_height);
    const vec3 colour = bilerpRgb8(fetchUint(photo, t.i00), fetchUint(photo, t.i10), fetchUint(photo, t.i01),
                                   fetchUint(photo, t.i11), t.tx, t.ty);
    if (kWithGmi) {
        const float g = bilerp(fetchFloat(gradient, t.i00), fetchFloat(gradient, t.i10), fetchFloat(gradient, t.i01),
                               fetchFloat(gradient, t.i11), t.tx, t.ty);
        sum_gmi[f] = toFixed(g);
    }
    sum_cos[f] = toFixed(viewCosine(faceNormal(a, b, c), centre));
    sum_r[f] = toFixed(colour.x);
    sum_g[f] = toFixed(colour.y);
    sum_b[f] = toFixed(colour.z);
}

void main() {
    const uint stride = gl_NumWorkGroups.x * kFaceStatsGroupSize;
    for (uint f = gl_GlobalInvocationID.x; f < pc.face_count; f += stride) {
        if (pc.mode == kSubpixelModeNormals) {
            normals[f] = vec4(faceNormal(vertices[indices[3u * f]].camera.xyz, vertices[indices[3u * f + 1u]].camera.xyz,
                                         vertices[indices[3u * f + 2u]].camera.xyz),
                              0.0f);
            continue;
        }
        if (visible[f] != 0u) continue;
        if (pc.mode == kSubpixelModeTest) {
            if (subpixel[f] != 0u || (faces[f].flags & kFaceInFront) == 0u) continue;
        } else if (subpixel[f] == 0u) {
            continue;
        }
        const vec3 a = vertices[indices[3u * f]].camera.xyz;
        const vec3 b = vertices[indices[3u * f + 1u]].camera.xyz;
        const vec3 c = vertices[indices[3u * f + 2u]].camera.xyz;
        const vec3 centre = triangleCentroid(a, b, c);
        if (!(centre.z > 0.0f)) continue;
        const vec2 ideal = cameraToNormalized(centre);
        const vec2 pos = normalizedToPhotoPixel(pc.camera, ideal);
        if (!insidePhoto(pos, pc.photo_width, pc.photo_height)) continue;
        if (maskedTexel(fetchUint(photo, nearestTexel(pos, pc.photo_width)))) continue;
        if (pc.mode == kSubpixelModeTest) testFace(f, centre, ideal);
        else sampleFace(f, a, b, c, centre, pos);
    }
}
