// The photos that may texture each face, as the texel passes take them.
#pragma once

#include <cstdint>
#include <vector>

namespace vktex {

// Candidates one face may have (ranks 0 .. 62 fit the alpha codes).
inline constexpr uint32_t kMaxTexelCandidates = 63;

// Per face, the photos that may texture it, best first (the chart photo
// first): photos[offsets[f] .. offsets[f + 1]), at most kMaxTexelCandidates.
struct TexelCandidates {
    std::vector<uint32_t> offsets;
    std::vector<uint32_t> photos;
};

}  // namespace vktex
