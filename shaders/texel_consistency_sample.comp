// Step 1 of the per-texel consistency test (texel_consistency_shared.h): per
// block listed for this photo (the host lists the blocks whose representative
// face has the photo among its first kConsistencySlots checked candidates,
// so no lane idles on lavapipe), the photo's colour at the block's
// representative texel, where the photo strictly sees it, into the slot of
// the photo among the representative face's checked candidates. One
// invocation per listed block.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "texel_sample_shared.h"
#include "texel_consistency_shared.h"
#include "face_stats_shared.h"
#include "silhouette_map_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kConsistencyGroupSize) in;

layout(binding = kTexelBindingFaces) uniform samplerBuffer faces;  // TexelFaceGpu: three RGBA32F texels
layout(binding = kTexelBindingCheckRanks) uniform usamplerBuffer check_ranks;  // the slot of this photo per face
layout(binding = kTexelBindingTiles) uniform usamplerBuffer blocks;  // the listed block indices
layout(binding = kTexelBindingKeys) uniform usamplerBuffer keys;
layout(binding = kTexelBindingPhoto) uniform usamplerBuffer photo;
layout(std140, binding = kTexelBindingParams) uniform Params { TexelPhotoParams params; };
layout(binding = kTexelBindingSilhouette) uniform usamplerBuffer silhouette;
layout(binding = kTexelBindingReps) uniform usamplerBuffer reps;
layout(std430, binding = kTexelBindingSlots) writeonly buffer Slots { uint slots[]; };

layout(push_constant) uniform Push { TexelSamplePush pc; };

#include "texel_visibility_glsl.h"

// Bilinear RGB (0..255) at `pos`; false where a tap is masked.
bool bilinearRgb(vec2 pos, out vec3 rgb) {
    const BilinearTaps t = bilinearTaps(pos, params.photo_width, params.photo_height);
    const uint t00 = fetchUint(photo, t.i00), t10 = fetchUint(photo, t.i10);
    const uint t01 = fetchUint(photo, t.i01), t11 = fetchUint(photo, t.i11);
    const vec3 a = unpackRgb8(t00), b = unpackRgb8(t10), c = unpackRgb8(t01), d = unpackRgb8(t11);
    rgb = vec3(bilerp(a.x, b.x, c.x, d.x, t.tx, t.ty), bilerp(a.y, b.y, c.y, d.y, t.tx, t.ty),
               bilerp(a.z, b.z, c.z, d.z, t.tx, t.ty));
    return !maskedTexel(t00) && !maskedTexel(t10) && !maskedTexel(t01) && !maskedTexel(t11);
}

void main() {
    const uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    const uint entry = group * kConsistencyGroupSize + gl_LocalInvocationIndex;
    if (entry >= pc.tile_count) return;  // tile_count: the listed blocks
    const uint block = fetchUint(blocks, entry);
    const uint blocks_x = (pc.page_width + kConsistencyBlockSide - 1u) / kConsistencyBlockSide;
    const uint bx = block % blocks_x, by = block / blocks_x;
    const uint rep = fetchUint(reps, block);
    if (rep == 0u) return;
    const uint face = (rep >> 4u) - 1u;
    const uint slot = fetchUint(check_ranks, face);
    if (slot >= kConsistencySlots) return;
    const uint tx = bx * kConsistencyBlockSide + (rep & 3u);
    const uint ty = by * kConsistencyBlockSide + ((rep >> 2u) & 3u);

    const TexelFaceGpu f =
        TexelFaceGpu(texelFetch(faces, int(3u * face)), texelFetch(faces, int(3u * face + 1u)),
                     texelFetch(faces, int(3u * face + 2u)));
    precise vec3 world = f.p0.xyz + f.pu.xyz * (float(tx) + 0.5f) + f.pv.xyz * (float(ty) + 0.5f);
    precise vec3 cam = vec3(dot(params.rotation0.xyz, world), dot(params.rotation1.xyz, world),
                            dot(params.rotation2.xyz, world)) + params.translation.xyz;
    if (!(cam.z > params.near_plane)) return;
    const vec2 normalized = cameraToNormalized(cam);
    const vec2 ideal = normalizedToIdealPixel(params.ideal_projection, normalized);
    const vec2 pos = normalizedToPhotoPixel(params.camera, normalized);
    const bool finite = !isnan(ideal.x) && !isnan(ideal.y) && abs(ideal.x) < 1e9f && abs(ideal.y) < 1e9f;
    if (!finite || !insidePhoto(pos, params.photo_width, params.photo_height)) return;
    // Seen strictly, by the sampler's own rule (texel_visibility_glsl.h).
    const int own_pixel = pixelPasses(int(floor(ideal.x)), int(floor(ideal.y)), face, cam.z);
    if (own_pixel == kPixelOtherBand || own_pixel == kPixelFails) return;
    const int sx = int(floor(ideal.x - 0.5f)) - 1;
    const int sy = int(floor(ideal.y - 0.5f)) - 1;
    if (!strictWindowPasses(sx, sy, face, cam.z)) return;
    if ((params.flags & kTexelFlagSilhouetteGuard) != 0u && nearBackground(sx, sy)) return;
    // A 3 x 3 pixel tent: four bilinear samples half a pixel around the point.
    vec3 s00, s10, s01, s11;
    if (!bilinearRgb(pos + vec2(-0.5f, -0.5f), s00) || !bilinearRgb(pos + vec2(0.5f, -0.5f), s10) ||
        !bilinearRgb(pos + vec2(-0.5f, 0.5f), s01) || !bilinearRgb(pos + vec2(0.5f, 0.5f), s11))
        return;
    const vec3 gain = params.gain.xyz;
    const vec3 colour = clamp((s00 + s10 + s01 + s11) * 0.25f * gain, vec3(0.0f), vec3(255.0f));
    // Per channel the colour change per pixel, and from it and the photo's
    // noise the sample's tolerance in log units: a misregistration of
    // `allowance` pixels moves the colour by about gradient x allowance.
    const vec3 gx = ((s10 + s11) - (s00 + s01)) * 0.5f * gain;
    const vec3 gy = ((s01 + s11) - (s00 + s10)) * 0.5f * gain;
    const vec3 grad = sqrt(gx * gx + gy * gy) * params.consistency.y;
    const vec3 noise = kConsistencyNoiseFactor * params.consistency.x * gain;
    const vec3 spread = sqrt(grad * grad + noise * noise) / (colour + vec3(kLogDarkOffset));
    const float tau = max(spread.x, max(spread.y, spread.z)) * float(kLogScale);
    const uint tau_steps = uint(min(floor(tau / float(kTauStep) + 0.5f), float(kTauMax)));
    const uvec3 c8 = uvec3(floor(colour + 0.5f));
    slots[block * kConsistencySlots + slot] = c8.x | (c8.y << 8u) | (c8.z << 16u) | (tau_steps << 24u) | kSlotPresent;
}
