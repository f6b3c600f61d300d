// Round trip through every GPU feature the later stages rely on: storage
// buffers, push constants, 64-bit buffer atomicMin (the compute rasterizer's
// depth test packs depth and triangle id into one uint64) of keys read as
// (low, high) word pairs from a uniform texel buffer (how texel sampling reads
// the rasterizer's keys), and an rgba8 texture
// read through a sampler and written to a storage image (texel sampling).
// One invocation per element; each part ignores indices past its own count.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "shared.h"

layout(local_size_x = kRoundTripGroupSize) in;

layout(std430, binding = kRoundTripBindingIn) readonly buffer InValues { float in_values[]; };
layout(std430, binding = kRoundTripBindingOut) writeonly buffer OutValues { float out_values[]; };
layout(binding = kRoundTripBindingKeys) uniform usamplerBuffer keys;  // R32G32_UINT: low word, high word
layout(std430, binding = kRoundTripBindingBins) buffer Bins { uint64_t bins[]; };
layout(binding = kRoundTripBindingTexture) uniform sampler2D texture_in;
layout(binding = kRoundTripBindingImage, rgba8) uniform writeonly image2D image_out;

layout(push_constant) uniform Push { RoundTripPush pc; };

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (i < pc.value_count) {
        // precise: no fused multiply-add, so the result is bit-identical to the
        // CPU's separately rounded multiply and add.
        precise float scaled = in_values[i] * pc.scale;
        precise float shifted = scaled + pc.offset;
        out_values[i] = shifted;
    }
    if (i < pc.key_count) atomicMin(bins[i % pc.bin_count], packUint2x32(texelFetch(keys, int(i)).xy));
    if (i < pc.image_width * pc.image_height) {
        const ivec2 texel = ivec2(i % pc.image_width, i / pc.image_width);
        // Texel centres with NEAREST filtering return the stored texel exactly.
        const vec2 uv = (vec2(texel) + 0.5) / vec2(pc.image_width, pc.image_height);
        imageStore(image_out, texel, textureLod(texture_in, uv, 0.0));
    }
}
