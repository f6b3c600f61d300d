// Per photo pixel, the Sobel gradient magnitude of luminance (face_stats_shared.h:
// luminance8, sobelMagnitude), with clamp-to-edge neighbours. Input: the photo
// as packed RGBA8; output: one float per pixel, 0..sqrt(1/2).
//
// Work is split into strips of kGradientStripWidth columns x kGradientStripRows
// rows; one workgroup takes a strip, one invocation a column of it, walking
// down with a sliding 3 x 3 window of luminances, so each step reads one new
// row of three texels and no shared memory or barrier is needed (on CPU
// devices such as lavapipe, barriers and shared-memory traffic cost more than
// the two extra luminance conversions). Adjacent invocations own adjacent
// columns, so every load and store is contiguous across a subgroup.
// Workgroups take strips grid-stride by their linear index, so any grid works:
// the host dispatches one group per strip (capped, kMaxGroupsPerDimension), a
// kGradientGroupSide-tile grid (ceil(w / 8) x ceil(h / 8)) covers every strip too.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "face_stats_shared.h"

layout(local_size_x = kGradientStripWidth) in;

layout(std430, binding = kGradientBindingPhoto) readonly buffer Photo { uint photo[]; };
layout(std430, binding = kGradientBindingGradient) writeonly buffer Gradient { float gradient[]; };

layout(push_constant) uniform Push { PhotoGradientPush pc; };

// Luminance of the three clamped texels (x - 1, x, x + 1) of row y.
vec3 rowLuminance(uint y, uint xl, uint x, uint xr) {
    const uint row = y * pc.width;
    return vec3(luminance8(photo[row + xl]), luminance8(photo[row + x]), luminance8(photo[row + xr]));
}

void main() {
    const uint strips_x = (pc.width + kGradientStripWidth - 1u) / kGradientStripWidth;
    const uint strips = strips_x * ((pc.height + kGradientStripRows - 1u) / kGradientStripRows);
    const uint groups = gl_NumWorkGroups.x * gl_NumWorkGroups.y;
    for (uint s = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x; s < strips; s += groups) {
        const uint x = (s % strips_x) * kGradientStripWidth + gl_LocalInvocationID.x;
        if (x >= pc.width) continue;
        const uint xl = x == 0u ? 0u : x - 1u;
        const uint xr = min(x + 1u, pc.width - 1u);
        const uint y0 = (s / strips_x) * kGradientStripRows;
        const uint y1 = min(y0 + kGradientStripRows, pc.height);
        vec3 above = rowLuminance(y0 == 0u ? 0u : y0 - 1u, xl, x, xr);
        vec3 centre = rowLuminance(y0, xl, x, xr);
        for (uint y = y0; y < y1; ++y) {
            const vec3 below = rowLuminance(min(y + 1u, pc.height - 1u), xl, x, xr);
            gradient[y * pc.width + x] = sobelMagnitude(above, centre, below);
            above = centre;
            centre = below;
        }
    }
}
