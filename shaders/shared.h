// Structs and constants shared by the C++ host code and the GLSL compute
// shaders. Included by both: C++ sees them in namespace vktex::shader with
// GLSL's type names mapped to <cstdint>/GLM; GLSL includes it with
// GL_GOOGLE_include_directive (glslangValidator -I shaders/).
//
// Layout rules, so the two sides agree byte for byte (checked below by
// static_asserts on sizeof/offsetof on the C++ side):
//  - Push constants and storage buffers use std430. Scalars align to 4 bytes
//    (uint64_t/double to 8), vec2 to 8, vec4 to 16.
//  - No vec3/uvec3 members: std430 aligns them to 16 bytes while glm::vec3 is
//    12 bytes with 4-byte alignment, so the offsets would drift. Use vec4 (or
//    three scalars).
//  - No bool: GLSL bool is 4 bytes, C++ bool 1. Use uint.
//  - Order members largest alignment first and pad explicitly to a multiple of
//    the struct's alignment, so there is no implicit padding on either side.
//  - Constants are written VKTEX_CONST(type, name, value): constexpr in C++,
//    const in GLSL (usable in layout(local_size_x = ...)).
#ifndef VKTEX_SHADERS_SHARED_H
#define VKTEX_SHADERS_SHARED_H

#ifdef __cplusplus
#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

namespace vktex::shader {
using uint = std::uint32_t;
using uint64_t = std::uint64_t;
using vec2 = glm::vec2;
using vec4 = glm::vec4;
using uvec2 = glm::uvec2;
using uvec4 = glm::uvec4;
using ivec2 = glm::ivec2;
#define VKTEX_CONST(type, name, value) inline constexpr type name = value
#else
#define VKTEX_CONST(type, name, value) const type name = value
#endif

// ---- roundtrip.comp: proves buffers, push constants, 64-bit atomics and
// ---- image sampling/storage work on the device (tests/test_vk_roundtrip.cpp).

// Invocations per workgroup: a multiple of every common subgroup size (8..64).
VKTEX_CONST(uint, kRoundTripGroupSize, 64);

struct RoundTripPush {
    float scale;       // out_values[i] = in_values[i] * scale + offset
    float offset;
    uint value_count;  // elements of in_values/out_values
    uint key_count;    // elements of keys
    uint bin_count;    // elements of bins; key i goes to bin i % bin_count (> 0)
    uint image_width;  // texels of the sampled input and storage output image
    uint image_height;
    uint pad0;
};

#ifdef __cplusplus
static_assert(sizeof(RoundTripPush) == 32);
static_assert(offsetof(RoundTripPush, scale) == 0);
static_assert(offsetof(RoundTripPush, offset) == 4);
static_assert(offsetof(RoundTripPush, value_count) == 8);
static_assert(offsetof(RoundTripPush, key_count) == 12);
static_assert(offsetof(RoundTripPush, bin_count) == 16);
static_assert(offsetof(RoundTripPush, image_width) == 20);
static_assert(offsetof(RoundTripPush, image_height) == 24);
#endif

// Bindings of roundtrip.comp (set 0).
VKTEX_CONST(uint, kRoundTripBindingIn, 0);      // float in_values[]
VKTEX_CONST(uint, kRoundTripBindingOut, 1);     // float out_values[]
VKTEX_CONST(uint, kRoundTripBindingKeys, 2);    // uint64_t keys[], a uniform texel buffer (R32G32_UINT)
VKTEX_CONST(uint, kRoundTripBindingBins, 3);    // uint64_t bins[] (atomicMin targets)
VKTEX_CONST(uint, kRoundTripBindingTexture, 4); // sampler2D, rgba8
VKTEX_CONST(uint, kRoundTripBindingImage, 5);   // image2D rgba8, written

#ifdef __cplusplus
}  // namespace vktex::shader
#endif

#endif  // VKTEX_SHADERS_SHARED_H
