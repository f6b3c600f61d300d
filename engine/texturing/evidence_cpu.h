// CPU reference of the per-texel consistency test's evidence pass
// (shaders/texel_consistency_sample.comp): one block's slot word for one photo
// and visibility band, from the same inputs the shader reads. The texel
// sampler compares the device's evidence with it when
// TexelConsistencyOptions::cpu_check is set (texel_sampler.cpp).
#pragma once

#include <cstdint>
#include <span>

#include "texel_sample_shared.h"

namespace vktex {

struct EvidenceBand {
    std::span<const uint64_t> keys;  // the band: rows x frame_width visibility keys
    uint32_t y0 = 0, rows = 0;
};

// The slot word (texel_consistency_shared.h) the photo writes for the texel
// (tx, ty) of `face` (its face map `map`), or 0 where it does not strictly
// see it; `other_band` is set where the point's pixel lies in another band
// (that band's dispatch decides). `photo` is the packed RGBA8 photo.
uint32_t evidenceSampleCpu(const shader::TexelFaceGpu& map, uint32_t face, uint32_t tx, uint32_t ty,
                           const shader::TexelPhotoParams& params, const EvidenceBand& band,
                           std::span<const uint32_t> photo, bool& other_band);

}  // namespace vktex
