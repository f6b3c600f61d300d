// Samples one photo into the atlas texels texel_compact.comp listed (steps 2-4
// of texel_sample_shared.h). One invocation per work-list entry.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "texel_sample_shared.h"
#include "texel_consistency_shared.h"
#include "face_stats_shared.h"
#include "silhouette_map_shared.h"
#include "texel_fetch_glsl.h"

layout(local_size_x = kTexelTileSide, local_size_y = kTexelTileSide) in;

// Read-only arrays as texel buffers (texel_fetch_glsl.h).
layout(binding = kTexelBindingOwner) uniform usamplerBuffer owner;
layout(std430, binding = kTexelBindingTexels) buffer Texels { uint texels[]; };
layout(binding = kTexelBindingFaces) uniform samplerBuffer faces;  // TexelFaceGpu: three RGBA32F texels
layout(binding = kTexelBindingRanks) uniform usamplerBuffer ranks;
layout(binding = kTexelBindingWork) uniform usamplerBuffer work;
layout(binding = kTexelBindingKeys) uniform usamplerBuffer keys;  // texel_fetch_glsl.h
layout(binding = kTexelBindingPhoto) uniform usamplerBuffer photo;  // packed RGBA8 as R32_UINT texels
layout(std140, binding = kTexelBindingParams) uniform Params { TexelPhotoParams params; };
layout(std430, binding = kTexelBindingAffine) readonly buffer Affine { TexelAffineGpu affine[]; };
layout(std430, binding = kTexelBindingAccum) buffer Accum { uvec4 accum[]; };
layout(binding = kTexelBindingSilhouette) uniform usamplerBuffer silhouette;
layout(binding = kTexelBindingVerdicts) uniform usamplerBuffer verdicts;
layout(binding = kTexelBindingCheckRanks) uniform usamplerBuffer check_ranks;

layout(push_constant) uniform Push { TexelSamplePush pc; };

#include "texel_visibility_glsl.h"
#include "texel_verdict_glsl.h"

vec4 catmullRomWeights(float t) {
    const float t2 = t * t, t3 = t2 * t;
    return vec4(-0.5f * t3 + t2 - 0.5f * t, 1.5f * t3 - 2.5f * t2 + 1.0f, -1.5f * t3 + 2.0f * t2 + 0.5f * t,
                0.5f * t3 - 0.5f * t2);
}

// Catmull-Rom over the 4 x 4 photo texels around `pos` (edges clamped);
// false where one of them is masked.
bool bicubicRgb(vec2 pos, out vec3 rgb) {
    const float x = pos.x - 0.5f, y = pos.y - 0.5f;
    const float fx = floor(x), fy = floor(y);
    const vec4 wx = catmullRomWeights(x - fx), wy = catmullRomWeights(y - fy);
    const int last_x = int(params.photo_width) - 1, last_y = int(params.photo_height) - 1;
    precise vec3 sum = vec3(0.0f);
    for (int j = 0; j < 4; ++j) {
        const int yy = clamp(int(fy) - 1 + j, 0, last_y);
        precise vec3 row = vec3(0.0f);
        for (int i = 0; i < 4; ++i) {
            const int xx = clamp(int(fx) - 1 + i, 0, last_x);
            const uint t = fetchUint(photo, uint(yy) * params.photo_width + uint(xx));
            if (maskedTexel(t)) return false;
            row += wx[i] * unpackRgb8(t);
        }
        sum += wy[j] * row;
    }
    rgb = clamp(sum, vec3(0.0f), vec3(255.0f));
    return true;
}

void main() {
    const uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    const uint entry = group * (kTexelTileSide * kTexelTileSide) + gl_LocalInvocationIndex;
    if (entry >= pc.work_count) return;
    const uint index = fetchUint(work, entry);
    const uint tx = index % pc.page_width;
    const uint ty = index / pc.page_width;
    // Step 1 passed (texel_compact.comp); its values are read again here.
    const uint own = fetchUint(owner, index);
    if (own == 0u) return;
    const uint face = own - 1u;
    const uint rank = fetchUint(ranks, face);
    if (rank == kNotCandidate) return;
    const uint current = texels[index];
    const uint current_code = current >> 24u;
    const bool blend = (params.flags & kTexelFlagBlend) != 0u;
    const bool rejected = photoRejectedAt(tx, ty);
    if (!blend && texelCodeChecked(true, rejected, rank) <= current_code) return;  // cannot improve

    const TexelFaceGpu f =
        TexelFaceGpu(texelFetch(faces, int(3u * face)), texelFetch(faces, int(3u * face + 1u)),
                     texelFetch(faces, int(3u * face + 2u)));
    precise vec3 world = f.p0.xyz + f.pu.xyz * (float(tx) + 0.5f) + f.pv.xyz * (float(ty) + 0.5f);
    precise vec3 cam = vec3(dot(params.rotation0.xyz, world), dot(params.rotation1.xyz, world),
                            dot(params.rotation2.xyz, world)) + params.translation.xyz;

    uint code = 0u;  // 0: not seen here
    vec3 colour = vec3(0.0f);
    float weight = 0.0f;  // blend mode
    bool decided_elsewhere = false;
    if (cam.z > params.near_plane) {
        const vec2 normalized = cameraToNormalized(cam);
        const vec2 ideal = normalizedToIdealPixel(params.ideal_projection, normalized);
        vec2 pos = normalizedToPhotoPixel(params.camera, normalized);
        bool affine_valid = true;
        if ((params.flags & kTexelFlagAffine) != 0u) {
            const TexelAffineGpu m = affine[face];
            precise vec2 p = m.a.xy + m.a.zw * (float(tx) + 0.5f) + m.b.xy * (float(ty) + 0.5f);
            pos = p;
            affine_valid = m.b.z != 0.0f;
        }
        const int px = int(floor(ideal.x));
        const int py = int(floor(ideal.y));
        const bool finite = !isnan(ideal.x) && !isnan(ideal.y) && abs(ideal.x) < 1e9f && abs(ideal.y) < 1e9f;
        if (finite && affine_valid && insidePhoto(pos, params.photo_width, params.photo_height) &&
            !maskedTexel(fetchUint(photo, nearestTexel(pos, params.photo_width)))) {
            const int own_pixel = pixelPasses(px, py, face, cam.z);
            if (own_pixel == kPixelOtherBand) {
                decided_elsewhere = true;
            } else if (own_pixel != kPixelFails) {
                // Seen: the pixel holds this surface, or nothing nearer (an
                // empty pixel centre next to the face's own silhouette).
                // Strict where the whole window around it passes.
                const int sx = int(floor(ideal.x - 0.5f)) - 1;
                const int sy = int(floor(ideal.y - 0.5f)) - 1;
                bool strict = strictWindowPasses(sx, sy, face, cam.z);
                // The silhouette guard: no background anywhere near.
                if (strict && (params.flags & kTexelFlagSilhouetteGuard) != 0u) strict = !nearBackground(sx, sy);
                const BilinearTaps t = bilinearTaps(pos, params.photo_width, params.photo_height);
                const uint t00 = fetchUint(photo, t.i00), t10 = fetchUint(photo, t.i10);
                const uint t01 = fetchUint(photo, t.i01), t11 = fetchUint(photo, t.i11);
                strict = strict && !maskedTexel(t00) && !maskedTexel(t10) && !maskedTexel(t01) && !maskedTexel(t11);
                code = texelCodeChecked(strict, rejected, rank);
                if (blend && strict && !rejected) {
                    const vec3 n = cross(f.pu.xyz, f.pv.xyz);
                    const float area = length(n);  // world area of one texel
                    if (area > 0.0f) {
                        const vec3 n_cam = vec3(dot(params.rotation0.xyz, n), dot(params.rotation1.xyz, n),
                                                dot(params.rotation2.xyz, n)) / area;
                        const float c = abs(dot(n_cam, normalize(cam)));
                        const float res = min(1.0f, params.ideal_projection.x * sqrt(area) / cam.z);
                        const float edge = min(min(pos.x, pos.y), min(float(params.photo_width) - pos.x,
                                                                      float(params.photo_height) - pos.y));
                        const float border = clamp(edge / kBlendBorderPx, 0.0f, 1.0f);
                        weight = c * c * res * res * border;
                    }
                }
                // The colour only where it is kept: as the texel's best
                // sample, or added to the blend.
                if (code > current_code || weight > 0.0f) {
                    vec3 sharp;
                    if ((params.flags & kTexelFlagBicubic) != 0u && bicubicRgb(pos, sharp)) {
                        colour = sharp;
                    } else {
                        const vec3 a = unpackRgb8(t00), b = unpackRgb8(t10), c = unpackRgb8(t01), d = unpackRgb8(t11);
                        colour = vec3(bilerp(a.x, b.x, c.x, d.x, t.tx, t.ty), bilerp(a.y, b.y, c.y, d.y, t.tx, t.ty),
                                      bilerp(a.z, b.z, c.z, d.z, t.tx, t.ty));
                    }
                }
            }
        }
    }
    if (decided_elsewhere) return;
    precise vec3 adjusted = colour * params.gain.xyz;
    const uvec3 c8 = uvec3(clamp(floor(adjusted + 0.5f), vec3(0.0f), vec3(255.0f)));
    const uint w8 = uint(floor(weight * kBlendWeightScale + 0.5f));
    if (w8 > 0u) accum[index] += uvec4(c8 * w8, w8);
    if (code > current_code) {
        texels[index] = c8.x | (c8.y << 8u) | (c8.z << 16u) | (code << 24u);
    } else if (current_code == kTexelFree) {
        texels[index] = kTexelUnsampled << 24u;
    }
}
