// GLSL-only reads of read-only arrays bound as uniform texel buffers
// (vk/buffer_view.h says why: one gather on lavapipe, where a storage-buffer
// load is a loop over the SIMD lanes). The host's layouts are unchanged: a
// uint64_t array is an R32G32_UINT view (low word, high word), a packed
// RGBA8 photo an R32_UINT view, a float array an R32_SFLOAT view.
#ifndef VKTEX_SHADERS_TEXEL_FETCH_GLSL_H
#define VKTEX_SHADERS_TEXEL_FETCH_GLSL_H

uint64_t fetchKey(usamplerBuffer keys, uint i) { return packUint2x32(texelFetch(keys, int(i)).xy); }
uint fetchUint(usamplerBuffer values, uint i) { return texelFetch(values, int(i)).x; }
float fetchFloat(samplerBuffer values, uint i) { return texelFetch(values, int(i)).x; }

#ifdef VKTEX_SHADERS_VISIBILITY_SHARED_H
// GpuCameraVertex i of an R32G32B32A32_UINT view: two texels per vertex.
GpuCameraVertex fetchCameraVertex(usamplerBuffer vertices, uint i) {
    const uvec4 a = texelFetch(vertices, int(2u * i));
    const uvec4 b = texelFetch(vertices, int(2u * i + 1u));
    return GpuCameraVertex(uintBitsToFloat(a), ivec2(b.xy), b.z, b.w);
}
// Its camera-space position only (one texel).
vec3 fetchCameraPosition(usamplerBuffer vertices, uint i) {
    return uintBitsToFloat(texelFetch(vertices, int(2u * i)).xyz);
}
#endif

#endif
