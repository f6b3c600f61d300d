// A photo's noise level, for the per-texel consistency test's tolerance
// (texturing/texel_consistency.h): two photos of the same point differ by
// noise alone up to a few sigma, and that must not count as disagreement.
#pragma once

#include <cstdint>
#include <span>

namespace vktex {

// Noise sigma of the green channel, 8-bit levels, of a packed RGBA8 photo
// (R low byte; alpha 0 = masked). Immerkaer's estimator ("Fast noise variance
// estimation", CVIU 1996: the 3 x 3 kernel [1 -2 1; -2 4 -2; 1 -2 1], which
// cancels planes and ramps, answers 6 sigma on noise), but with the median of
// its magnitude instead of the mean: texture and edges answer too, and a
// median over the whole photo ignores them while they cover less than half
// of it. Every fourth row (fixed), windows with a masked pixel skipped;
// integers and a histogram, so the value depends only on the pixels. 0 for a
// photo smaller than 3 x 3 or without an unmasked window.
double estimatePhotoNoise(std::span<const uint32_t> rgba8, int width, int height);

}  // namespace vktex
