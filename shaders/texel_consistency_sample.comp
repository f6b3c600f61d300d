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

// The 3 x 3 pixel tent around `pos`: the mean of four bilinear samples half a
// pixel around it (their taps are 3 x 3 pixels, read once each), with the
// horizontal and vertical colour changes between those samples; false where
// a pixel is masked.
bool tentRgb(vec2 pos, out vec3 mean, out vec3 gx, out vec3 gy) {
    // The bilinear sample at pos + (dx, dy) / 2 weighs pixels x0 + i,
    // y0 + j (i, j in 0..2) by the tent weights of its offset.
    const vec2 p = pos - vec2(1.0f);  // the corner-origin position of the (-0.5, -0.5) sample, minus 0.5
    const float fx = floor(p.x), fy = floor(p.y);
    const float tx = p.x - fx, ty = p.y - fy;
    const int last_x = int(params.photo_width) - 1, last_y = int(params.photo_height) - 1;
    // Weights of the left (-0.5) and right (+0.5) samples per column, and of
    // the top and bottom samples per row.
    const vec3 wl = vec3(1.0f - tx, tx, 0.0f), wr = vec3(0.0f, 1.0f - tx, tx);
    const vec3 wt = vec3(1.0f - ty, ty, 0.0f), wb = vec3(0.0f, 1.0f - ty, ty);
    vec3 s00 = vec3(0.0f), s10 = vec3(0.0f), s01 = vec3(0.0f), s11 = vec3(0.0f);
    bool clean = true;
    for (int j = 0; j < 3; ++j) {
        const int yy = clamp(int(fy) + j, 0, last_y);
        vec3 left = vec3(0.0f), right = vec3(0.0f);
        for (int i = 0; i < 3; ++i) {
            const int xx = clamp(int(fx) + i, 0, last_x);
            const uint t = fetchUint(photo, uint(yy) * params.photo_width + uint(xx));
            clean = clean && !maskedTexel(t);
            const vec3 c = unpackRgb8(t);
            left += wl[i] * c;
            right += wr[i] * c;
        }
        s00 += wt[j] * left;
        s10 += wt[j] * right;
        s01 += wb[j] * left;
        s11 += wb[j] * right;
    }
    mean = (s00 + s10 + s01 + s11) * 0.25f;
    gx = ((s10 + s11) - (s00 + s01)) * 0.5f;
    gy = ((s01 + s11) - (s00 + s10)) * 0.5f;
    return clean;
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
    vec3 mean, dx, dy;
    if (!tentRgb(pos, mean, dx, dy)) return;
    const vec3 gain = params.gain.xyz;
    const vec3 colour = clamp(mean * gain, vec3(0.0f), vec3(255.0f));
    // Per channel the colour change per pixel, and from it and the photo's
    // noise the sample's tolerance in log units: a misregistration of
    // `allowance` pixels moves the colour by about gradient x allowance.
    const vec3 gx = dx * gain;
    const vec3 gy = dy * gain;
    const vec3 grad = sqrt(gx * gx + gy * gy) * params.consistency.y;
    const vec3 noise = kConsistencyNoiseFactor * params.consistency.x * gain;
    const vec3 spread = sqrt(grad * grad + noise * noise) / (colour + vec3(kLogDarkOffset));
    const float tau = max(spread.x, max(spread.y, spread.z)) * float(kLogScale);
    const uint tau_steps = uint(min(floor(tau / float(kTauStep) + 0.5f), float(kTauMax)));
    const uvec3 c8 = uvec3(floor(colour + 0.5f));
    slots[block * kConsistencySlots + slot] = c8.x | (c8.y << 8u) | (c8.z << 16u) | (tau_steps << 24u) | kSlotPresent;
}
