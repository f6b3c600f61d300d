// What the per-texel consistency test did, counted from the atlas and the
// verdicts (texel_consistency.h: countConsistency, facesWithRejections).
#include <algorithm>
#include <vector>

#include "atlas/atlas_raster.h"
#include "core/error.h"
#include "texel_sample_shared.h"
#include "texturing/consensus_vote.h"
#include "texturing/texel_consistency.h"

namespace vktex {
namespace {
constexpr uint32_t kSide = shader::kConsistencyBlockSide;
constexpr uint32_t kSlots = shader::kConsistencySlots;
}  // namespace

void countConsistency(const std::vector<uint32_t>& owner, int width, const std::vector<uint32_t>& texels,
                      const ConsistencyBlocks& blocks, std::span<const glm::uvec2> verdicts, const ConsistencyFaces& faces,
                      const TexelCandidates& sampled, TexelConsistencyReport& report) {
    checkConsistencyFaces(faces);
    if (owner.size() != texels.size() || verdicts.size() != size_t(blocks.blocks_x) * blocks.blocks_y || width <= 0)
        throw Error("texel consistency report: the owner map, texels and verdicts do not match");
    const std::vector<uint32_t>& offsets = faces.checked->offsets;
    const std::vector<uint32_t>& photos = faces.checked->photos;
    report.run = true;
    const size_t height = owner.size() / size_t(width);
    for (size_t b = 0; b < verdicts.size(); ++b) {
        const glm::uvec2 v = verdicts[b];
        ++report.blocks;
        const uint32_t status = shader::verdictStatus(v.y), rejected = shader::verdictRejected(v.y);
        if (rejected != 0u) ++report.blocks_with_rejections;
        const size_t bx = b % blocks.blocks_x, by = b / blocks.blocks_x;
        const uint32_t rep_face = v.x == 0u ? 0u : (v.x >> 4) - 1;
        for (size_t y = by * kSide; y < std::min(height, (by + 1) * kSide); ++y)
            for (size_t x = bx * kSide; x < std::min(size_t(width), (bx + 1) * kSide); ++x) {
                const size_t i = y * size_t(width) + x;
                if (owner[i] == AtlasPageMap::kFree) continue;
                ++report.owned_texels;
                if (v.x == 0u) continue;
                if (status == shader::kBlockUnverified) ++report.unverified_texels;
                if (shader::verdictSamples(v.y) >= 2u) ++report.checked_texels;
                if (status == shader::kBlockConsensus || status == shader::kBlockPair || status == shader::kBlockSplit)
                    ++report.disagreement_texels;
                if (status == shader::kBlockSplit || (status == shader::kBlockPair && rejected == 0u))
                    ++report.undecided_texels;
                if (rejected == 0u) continue;
                const uint32_t code = texels[i] >> 24;
                if (code <= shader::kTexelUnsampled) continue;
                const uint32_t face = owner[i] - 1;
                const uint32_t rank = shader::texelCodeRank(code);
                if (code <= shader::kTexelRejectedBase) ++report.rejected_fallback_texels;
                // Every photo of this face that the block rejects and that ranks
                // before the texel's own: each lost the texel to the test.
                bool changed = false;
                for (uint32_t r = 0; r < rank && sampled.offsets[face] + r < sampled.offsets[face + 1]; ++r) {
                    const uint32_t p = sampled.photos[sampled.offsets[face] + r];
                    const uint32_t first = offsets[rep_face];
                    const uint32_t n = std::min(offsets[rep_face + 1] - first, kSlots);
                    bool lost = false;
                    for (uint32_t k = 0; k < n && !lost; ++k)
                        lost = photos[first + k] == p && ((rejected >> k) & 1u) != 0u;
                    if (!lost) continue;
                    changed = true;
                    if (report.changed_per_photo.size() <= p) report.changed_per_photo.resize(p + 1, 0);
                    ++report.changed_per_photo[p];
                }
                report.changed_texels += changed;
            }
    }
}

std::vector<uint8_t> facesWithRejections(const uint32_t* owner, int width, int height, const ConsistencyBlocks& blocks,
                                         std::span<const glm::uvec2> verdicts, size_t face_count) {
    std::vector<uint8_t> out(face_count, 0);
    for (size_t b = 0; b < verdicts.size(); ++b) {
        if (shader::verdictRejected(verdicts[b].y) == 0u) continue;
        const size_t bx = b % blocks.blocks_x, by = b / blocks.blocks_x;
        for (size_t y = by * kSide; y < std::min(size_t(height), (by + 1) * kSide); ++y)
            for (size_t x = bx * kSide; x < std::min(size_t(width), (bx + 1) * kSide); ++x) {
                const uint32_t own = owner[y * size_t(width) + x];
                if (own != AtlasPageMap::kFree && own - 1 < face_count) out[own - 1] = 1;
            }
    }
    return out;
}


}  // namespace vktex
