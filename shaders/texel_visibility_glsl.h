// GLSL-only: the texel sampler's visibility test of a point against one band
// of a photo's visibility buffer (step 3 of texel_sample_shared.h), shared by
// texel_sample.comp and texel_consistency_sample.comp so both passes call a
// point seen by exactly the same rule. The including shader declares the
// bindings `keys` (the band, usamplerBuffer), `silhouette` (the band's
// silhouette map, usamplerBuffer), the uniform block `params`
// (TexelPhotoParams) and the push constants `pc` (TexelSamplePush), and
// includes texel_sample_shared.h, face_stats_shared.h, silhouette_map_shared.h
// and texel_fetch_glsl.h first.
#ifndef VKTEX_SHADERS_TEXEL_VISIBILITY_GLSL_H
#define VKTEX_SHADERS_TEXEL_VISIBILITY_GLSL_H

const int kPixelOtherBand = -1;  // outside this band: decided by another dispatch
const int kPixelFails = 0;
const int kPixelPasses = 1;
const int kPixelEmpty = 2;      // nothing rasterized at the pixel centre
const int kStrictSide = int(kSilhouetteStrictSide);  // ideal pixels a strict sample checks per axis

int pixelPasses(int x, int y, uint face, float z) {
    if (x < 0 || y < 0 || x >= int(params.frame_width) || y >= int(params.frame_height)) return kPixelFails;
    if (y < int(pc.band_y0) || y >= int(pc.band_y0 + pc.band_rows)) return kPixelOtherBand;
    if ((params.flags & kTexelFlagNoDepthTest) != 0u) return kPixelPasses;
    const uint64_t key = fetchKey(keys, uint(y - int(pc.band_y0)) * params.frame_width + uint(x));
    if (key == kEmptyKey) return kPixelEmpty;
    if (keyFace(key) == face) return 1;
    const float inv_z = keyInverseDepth(key);
    // The nearest surface there is at depth 1 / inv_z: the point is seen
    // unless it lies behind it by more than the tolerance.
    precise float ratio = z * inv_z;
    return ratio <= 1.0f + params.depth_tolerance ? kPixelPasses : kPixelFails;
}

// The strict window: the 2 x 2 ideal pixels whose centres surround the point
// (the bilinear footprint) and their neighbours, kStrictSide x kStrictSide
// pixels from (sx, sy), all hold the face or nothing nearer than the point by
// more than the tolerance (an empty key decodes to inverse depth 0: it passes
// the depth comparison). A pixel outside the frame fails and one outside the
// band is not known, so the window must lie inside both. A photo pixel next to
// an occlusion edge mixes both surfaces (lens blur, anti-aliasing), so only a
// point a pixel away from any edge is a strict sample.
bool strictWindowPasses(int sx, int sy, uint face, float z) {
    if ((params.flags & kTexelFlagNoDepthTest) != 0u) return true;
    bool strict = sx >= 0 && sx + kStrictSide <= int(params.frame_width) && sy >= int(pc.band_y0) &&
                  sy + kStrictSide <= int(pc.band_y0 + pc.band_rows);
    if (strict) {
        const float limit = 1.0f + params.depth_tolerance;
        uint row = uint(sy - int(pc.band_y0)) * params.frame_width + uint(sx);
        for (int dy = 0; dy < kStrictSide; ++dy, row += params.frame_width)
            for (int dx = 0; dx < kStrictSide; ++dx) {
                const uvec2 key = texelFetch(keys, int(row + uint(dx))).xy;  // (face, depth bits)
                precise float ratio = z * uintBitsToFloat(0xFFFFFFFFu - key.y);
                strict = strict && (key.x == face || ratio <= limit);
            }
    }
    return strict;
}

// Whether the band holds an empty pixel in the silhouette guard's window of
// origin (sx, sy) (frame pixels; the map's origins cover every window that
// meets the band, any other holds none of its pixels).
bool nearBackground(int sx, int sy) {
    const uint reach = uint(params.silhouette_px);
    const int lead = int(silhouetteMapLead(reach));
    const int ex = sx + lead, ey = sy - int(pc.band_y0) + lead;
    const uint words = silhouetteMapWords(params.frame_width, reach);
    if (ex < 0 || ey < 0 || ex >= int(32u * words) || ey >= int(silhouetteMapRows(pc.band_rows, reach))) return false;
    return ((fetchUint(silhouette, uint(ey) * words + uint(ex) / 32u) >> (uint(ex) & 31u)) & 1u) != 0u;
}

#endif
