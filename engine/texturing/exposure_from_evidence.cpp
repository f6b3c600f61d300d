// Exposure measured again on the per-texel consistency test's evidence
// (texel_consistency.h: exposureFromEvidence).
#include <algorithm>
#include <bit>
#include <cmath>
#include <future>
#include <vector>

#include "core/error.h"
#include "texturing/consensus_vote.h"
#include "texturing/texel_consistency.h"

namespace vktex {
namespace {
constexpr uint32_t kSlots = shader::kConsistencySlots;
}  // namespace

std::vector<glm::vec3> exposureFromEvidence(const std::vector<std::span<const uint32_t>>& slots,
                                            const std::vector<std::span<const glm::uvec2>>& verdicts,
                                            const ConsistencyFaces& faces, size_t photo_count) {
    checkConsistencyFaces(faces);
    if (slots.size() != verdicts.size()) throw Error("texel consistency exposure: one evidence and verdict list per page");
    // Residuals in log units, [-kRange, kRange] in bins of one unit (1/256:
    // 0.4 %); beyond it (a factor 2.7) the end bins take them (outliers do
    // not move a median).
    constexpr int kRange = 256;
    constexpr int kBins = 2 * kRange + 1;
    const std::vector<uint32_t>& table = consistencyLogTable();
    for (size_t k = 0; k < slots.size(); ++k)
        if (slots[k].size() != verdicts[k].size() * kSlots)
            throw Error(cat("texel consistency exposure: page ", k, " has ", slots[k].size(), " evidence slots for ",
                            verdicts[k].size(), " blocks"));
    // Each page's blocks in two fixed halves side by side; the histograms
    // are counts, so their sum does not depend on the split.
    struct Counts {
        std::vector<uint32_t> histogram;
        std::vector<uint64_t> count;
    };
    const auto countHalf = [&](int half) {
        Counts out{std::vector<uint32_t>(photo_count * 3 * kBins, 0), std::vector<uint64_t>(photo_count, 0)};
        for (size_t k = 0; k < slots.size(); ++k) {
            const std::span<const uint32_t> page_slots = slots[k];
            const std::span<const glm::uvec2> page_verdicts = verdicts[k];
            const size_t mid = page_verdicts.size() / 2;
            const size_t stride = page_verdicts.size() >= kExposureSubsampleFrom ? kExposureBlockStride : 1;
            for (size_t b = half == 0 ? 0 : mid; b < (half == 0 ? mid : page_verdicts.size()); ++b) {
                if (b % stride != 0) continue;
                const glm::uvec2 v = page_verdicts[b];
                const uint32_t status = shader::verdictStatus(v.y);
                if (v.x == 0u || (status != shader::kBlockAgree && status != shader::kBlockConsensus)) continue;
                const uint32_t face = (v.x >> 4) - 1;
                const uint32_t first = faces.checked->offsets[face];
                const uint32_t n = std::min(faces.checked->offsets[face + 1] - first, kSlots);
                int sum[3] = {0, 0, 0}, l[kSlots][3] = {};
                uint32_t agreeing = 0;
                for (uint32_t i = 0; i < n; ++i) {
                    const uint32_t w = page_slots[b * kSlots + i];
                    if ((w & shader::kSlotPresent) == 0u || ((shader::verdictRejected(v.y) >> i) & 1u) != 0u) continue;
                    for (int c = 0; c < 3; ++c) {
                        l[i][c] = int(table[(w >> (8 * c)) & 255u]);
                        sum[c] += l[i][c];
                    }
                    agreeing |= 1u << i;
                }
                const int others = std::popcount(agreeing) - 1;
                if (others < 2) continue;
                for (uint32_t i = 0; i < n; ++i) {
                    if (((agreeing >> i) & 1u) == 0u) continue;
                    const uint32_t p = faces.checked->photos[first + i];
                    if (p >= photo_count) continue;
                    for (int c = 0; c < 3; ++c) {
                        // l - mean of the others, in log units (rounded towards zero).
                        const int residual = (others * l[i][c] - (sum[c] - l[i][c])) / others;
                        ++out.histogram[(size_t(p) * 3 + size_t(c)) * kBins +
                                        size_t(std::clamp(residual, -kRange, kRange) + kRange)];
                    }
                    ++out.count[p];
                }
            }
        }
        return out;
    };
    auto second = std::async(std::launch::async, [&] { return countHalf(1); });
    Counts counts = countHalf(0);
    {
        const Counts rest = second.get();
        for (size_t i = 0; i < counts.histogram.size(); ++i) counts.histogram[i] += rest.histogram[i];
        for (size_t p = 0; p < photo_count; ++p) counts.count[p] += rest.count[p];
    }
    const std::vector<uint32_t>& histogram = counts.histogram;
    const std::vector<uint64_t>& count = counts.count;
    std::vector<glm::vec3> out(photo_count, glm::vec3(1.0f));
    for (size_t p = 0; p < photo_count; ++p) {
        if (count[p] < kMinExposureBlocks) continue;
        for (int c = 0; c < 3; ++c) {
            const uint32_t* bins = &histogram[(p * 3 + size_t(c)) * kBins];
            const uint64_t rank = (count[p] + 1) / 2;
            uint64_t seen = 0;
            int bin = 0;
            while (bin + 1 < kBins && (seen += bins[bin]) < rank) ++bin;
            const double median = double(bin - kRange) / shader::kLogScale;
            out[p][c] = static_cast<float>(std::clamp(std::exp(-median), 0.5, 2.0));
        }
    }
    return out;
}


}  // namespace vktex
