// Per-texel photo consistency: block layout, the consensus on the device and
// its CPU reference, the report (texel_consistency.h).
#include "texturing/texel_consistency.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <future>

#include "atlas/atlas_raster.h"
#include "core/error.h"
#include "texturing/consensus_vote.h"
#include "spv/texel_consensus_spv.h"
#include "texel_consistency_shared.h"
#include "texel_sample_shared.h"
#include "vk/barriers.h"
#include "vk/descriptor_set.h"
#include "vk/pipeline.h"

namespace vktex {
namespace {

constexpr uint32_t kSide = shader::kConsistencyBlockSide;
constexpr uint32_t kSlots = shader::kConsistencySlots;
constexpr VkBufferUsageFlags kTexels = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;

// The block's texel positions (y * side + x), nearest the block centre first
// (ties: row, then column).
std::array<uint32_t, kSide * kSide> representativeOrder() {
    std::array<uint32_t, kSide * kSide> order{};
    for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    const auto d2 = [](uint32_t i) {
        const int x = 2 * int(i % kSide) + 1 - int(kSide), y = 2 * int(i / kSide) + 1 - int(kSide);
        return x * x + y * y;
    };
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return d2(a) < d2(b); });
    return order;
}

// ---- CPU reference of texel_consensus.comp (the same steps, the same integers).
struct CpuConsensus {
    std::span<const uint32_t> slots;
    const ConsistencyBlocks& blocks;
    const ConsistencyFaces& faces;
    int base;

    static uint32_t faceOf(uint32_t rep) { return (rep >> 4) - 1; }

    shader::BlockSamples decode(size_t block) const {
        const std::vector<uint32_t>& table = consistencyLogTable();
        shader::BlockSamples s{};
        for (uint32_t i = 0; i < kSlots; ++i) {
            const uint32_t w = slots[block * kSlots + i];
            s.r[i] = int(table[w & 255u]);
            s.g[i] = int(table[(w >> 8) & 255u]);
            s.b[i] = int(table[(w >> 16) & 255u]);
            s.tau[i] = int((w >> 24) & shader::kTauMax) * shader::kTauStep;
            if ((w & shader::kSlotPresent) != 0u) {
                s.present |= 1u << i;
                ++s.count;
            }
        }
        return s;
    }
    uint32_t slotOfPhoto(uint32_t face, uint32_t p) const {
        const uint32_t first = faces.checked->offsets[face];
        const uint32_t n = std::min(faces.checked->offsets[face + 1] - first, kSlots);
        for (uint32_t i = 0; i < n; ++i)
            if (faces.checked->photos[first + i] == p) return i;
        return kSlots;
    }
    uint32_t chartOf(uint32_t face) const { return (*faces.chart_of_face)[face]; }
    bool neighbourRejects(const std::vector<glm::uvec4>& in, int x, int y, uint32_t chart, uint32_t p) const {
        if (x < 0 || y < 0 || x >= int(blocks.blocks_x) || y >= int(blocks.blocks_y)) return false;
        const glm::uvec4& n = in[size_t(y) * blocks.blocks_x + size_t(x)];
        if (n.x == 0u || shader::verdictRejected(n.y) == 0u || chartOf(faceOf(n.x)) != chart) return false;
        const uint32_t slot = slotOfPhoto(faceOf(n.x), p);
        return slot < kSlots && ((shader::verdictRejected(n.y) >> slot) & 1u) != 0u;
    }
    bool anyNeighbourRejects(const std::vector<glm::uvec4>& in, int bx, int by, uint32_t chart, uint32_t p) const {
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if ((dx != 0 || dy != 0) && neighbourRejects(in, bx + dx, by + dy, chart, p)) return true;
        return false;
    }

    // Both steps below run over block rows in two fixed halves side by side:
    // each block reads only the previous step's states, so the split does
    // not change the result.
    template <class F>
    void forRows(F body) const {
        const size_t mid = blocks.blocks_y / 2;
        auto lower = std::async(std::launch::async, [&] { body(mid, size_t(blocks.blocks_y)); });
        body(0, mid);
        lower.get();
    }

    std::vector<glm::uvec4> vote() const {
        std::vector<glm::uvec4> out(blocks.reps.size(), glm::uvec4(0u));
        forRows([&](size_t y0, size_t y1) {
            for (size_t b = y0 * blocks.blocks_x; b < y1 * blocks.blocks_x; ++b) {
                if (blocks.reps[b] == 0u) continue;
                uint32_t count = 0;
                const shader::BlockVote v = voteFast(slots.subspan(b * kSlots, kSlots), count);
                out[b] = glm::uvec4(blocks.reps[b], shader::makeVerdict(v.rejected, v.status, count, present(b)),
                                    shader::pack16(v.mode_r, v.mode_g), uint32_t(v.mode_b));
            }
        });
        return out;
    }

    // shader::voteBlock over the present samples only, with each pair's
    // distance computed once: the same result (the unit tests compare the
    // two on random evidence), several times faster on the host.
    shader::BlockVote voteFast(std::span<const uint32_t> words, uint32_t& count) const {
        return voteBlockFast(words, base, count);
    }

    uint32_t present(size_t block) const {
        uint32_t bits = 0;
        for (uint32_t i = 0; i < kSlots; ++i)
            if ((slots[block * kSlots + i] & shader::kSlotPresent) != 0u) bits |= 1u << i;
        return bits;
    }

    // One step (pair, speck or grow) over the blocks it can change only:
    // every other block keeps its state (a pair step changes only
    // kBlockPair blocks, a speck step only blocks that reject, a grow step
    // only blocks beside one that rejects). The new states are computed from
    // the old ones first and written after, as the shader's separate
    // dispatches do.
    void step(std::vector<glm::uvec4>& state, uint32_t which) const {
        std::vector<size_t> visit;
        const int bw = int(blocks.blocks_x), bh = int(blocks.blocks_y);
        if (which == shader::kConsensusStepGrow) {
            std::vector<uint8_t> marked(state.size(), 0);
            for (size_t b = 0; b < state.size(); ++b) {
                if (state[b].x == 0u || shader::verdictRejected(state[b].y) == 0u) continue;
                const int bx = int(b % blocks.blocks_x), by = int(b / blocks.blocks_x);
                for (int y = std::max(by - 1, 0); y <= std::min(by + 1, bh - 1); ++y)
                    for (int x = std::max(bx - 1, 0); x <= std::min(bx + 1, bw - 1); ++x)
                        marked[size_t(y) * blocks.blocks_x + size_t(x)] = 1;
            }
            for (size_t b = 0; b < state.size(); ++b)
                if (marked[b] != 0) visit.push_back(b);
        } else {
            for (size_t b = 0; b < state.size(); ++b) {
                const uint32_t v = state[b].y;
                if (state[b].x == 0u) continue;
                if (which == shader::kConsensusStepPair ? shader::verdictStatus(v) == shader::kBlockPair
                                                        : shader::verdictRejected(v) != 0u)
                    visit.push_back(b);
            }
        }
        std::vector<glm::uvec4> changed(visit.size());
        for (size_t i = 0; i < visit.size(); ++i) changed[i] = stepBlock(state, which, visit[i]);
        for (size_t i = 0; i < visit.size(); ++i) state[visit[i]] = changed[i];
    }

    glm::uvec4 stepBlock(const std::vector<glm::uvec4>& in, uint32_t which, size_t b) const {
        const int reach = shader::kPairReachBlocks;
        const int bw = int(blocks.blocks_x), bh = int(blocks.blocks_y);
        glm::uvec4 state = in[b];
        if (state.x == 0u) return state;
        const int bx = int(b % blocks.blocks_x), by = int(b / blocks.blocks_x);
        uint32_t rejected = shader::verdictRejected(state.y);
        if (which == shader::kConsensusStepPair) {
            if (shader::verdictStatus(state.y) != shader::kBlockPair) return state;
            const uint32_t chart = chartOf(faceOf(state.x));
            int sr = 0, sg = 0, sb = 0, n = 0;
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dx = -reach; dx <= reach; ++dx) {
                    const int x = bx + dx, y = by + dy;
                    if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= bw || y >= bh) continue;
                    const glm::uvec4& o = in[size_t(y) * blocks.blocks_x + size_t(x)];
                    if (o.x == 0u || !shader::verifiedBlock(o.y) || chartOf(faceOf(o.x)) != chart) continue;
                    sr += shader::packedLow16(o.z);
                    sg += shader::packedHigh16(o.z);
                    sb += shader::packedLow16(o.w);
                    ++n;
                }
            if (n > 0) rejected = shader::pairRejection(decode(b), sr / n, sg / n, sb / n);
        } else if (which == shader::kConsensusStepSpeck) {
            if (rejected == 0u) return state;
            const uint32_t face = faceOf(state.x), chart = chartOf(face);
            for (uint32_t slot = 0; slot < kSlots; ++slot) {
                if (((rejected >> slot) & 1u) == 0u) continue;
                const uint32_t p = faces.checked->photos[faces.checked->offsets[face] + slot];
                if (!anyNeighbourRejects(in, bx, by, chart, p)) rejected &= ~(1u << slot);
            }
        } else {
            // Each photo a same-chart neighbour rejects, among this face's
            // checked candidates (texel_consensus.comp reads the same).
            uint32_t grown = rejected;
            const uint32_t face = faceOf(state.x);
            uint32_t chart = ~0u;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int x = bx + dx, y = by + dy;
                    if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= bw || y >= bh) continue;
                    const glm::uvec4& o = in[size_t(y) * blocks.blocks_x + size_t(x)];
                    const uint32_t theirs = shader::verdictRejected(o.y);
                    if (o.x == 0u || theirs == 0u) continue;
                    if (chart == ~0u) chart = chartOf(face);
                    if (chartOf(faceOf(o.x)) != chart) continue;
                    const uint32_t first = faces.checked->offsets[faceOf(o.x)];
                    for (uint32_t slot = 0; slot < kSlots; ++slot) {
                        if (((theirs >> slot) & 1u) == 0u) continue;
                        const uint32_t mine = slotOfPhoto(face, faces.checked->photos[first + slot]);
                        if (mine < kSlots) grown |= 1u << mine;
                    }
                }
            if (grown != rejected && (shader::verdictPresent(state.y) & ~grown) != 0u) rejected = grown;
        }
        state.y = shader::withRejected(state.y, rejected);
        return state;
    }
};

}  // namespace

shader::BlockVote voteBlockFast(std::span<const uint32_t> words, int base, uint32_t& count) {
    const std::vector<uint32_t>& table = consistencyLogTable();
    int l[kSlots][3], tau2[kSlots];
    uint32_t slot[kSlots];
    uint32_t n = 0;
    for (uint32_t i = 0; i < kSlots; ++i) {
        const uint32_t w = words[i];
        if ((w & shader::kSlotPresent) == 0u) continue;
        l[n][0] = int(table[w & 255u]);
        l[n][1] = int(table[(w >> 8) & 255u]);
        l[n][2] = int(table[(w >> 16) & 255u]);
        const int tau = int((w >> 24) & shader::kTauMax) * shader::kTauStep;
        tau2[n] = tau * tau;
        slot[n] = i;
        ++n;
    }
    count = n;
    shader::BlockVote v{};
    v.status = shader::kBlockEmpty;
    if (n == 0) return v;
    const int base2 = base * base;
    uint32_t agree[kSlots] = {};  // bit j of agree[i]: samples i and j agree
    int support[kSlots], spread[kSlots];
    for (uint32_t i = 0; i < n; ++i) {
        agree[i] |= 1u << i;
        support[i] = 1;
        spread[i] = 0;
    }
    for (uint32_t i = 0; i < n; ++i)
        for (uint32_t j = i + 1; j < n; ++j) {
            const int d = shader::squaredDistance(l[i][0], l[i][1], l[i][2], l[j][0], l[j][1], l[j][2]);
            if (d > base2 + tau2[i] + tau2[j]) continue;
            agree[i] |= 1u << j;
            agree[j] |= 1u << i;
            ++support[i];
            ++support[j];
            spread[i] += d;
            spread[j] += d;
        }
    uint32_t best = 0;
    for (uint32_t i = 1; i < n; ++i)
        if (support[i] > support[best] || (support[i] == support[best] && spread[i] < spread[best])) best = i;
    int sum[3] = {0, 0, 0};
    uint32_t outside = 0;
    for (uint32_t j = 0; j < n; ++j) {
        if (((agree[best] >> j) & 1u) != 0u) {
            for (int c = 0; c < 3; ++c) sum[c] += l[j][c];
        } else {
            outside |= 1u << slot[j];
        }
    }
    v.mode_r = sum[0] / support[best];
    v.mode_g = sum[1] / support[best];
    v.mode_b = sum[2] / support[best];
    const uint32_t best_support = uint32_t(support[best]);
    if (n == 1) {
        v.status = shader::kBlockUnverified;
    } else if (outside == 0u) {
        v.status = shader::kBlockAgree;
    } else if (n == 2) {
        v.status = shader::kBlockPair;
    } else if (2u * best_support > n) {
        v.status = shader::kBlockConsensus;
        v.rejected = outside;
    } else {
        v.status = shader::kBlockSplit;
    }
    return v;
}

namespace {

void checkFaces(const ConsistencyFaces& faces) {
    if (!faces.checked || !faces.chart_of_face || faces.checked->offsets.empty() ||
        faces.chart_of_face->size() + 1 != faces.checked->offsets.size() ||
        faces.checked->offsets.back() != faces.checked->photos.size())
        throw Error("texel consistency: expected candidate offsets and a chart for every face");
}

}  // namespace

ConsistencyBlocks consistencyBlocks(const uint32_t* owner, int width, int height) {
    static const std::array<uint32_t, kSide * kSide> order = representativeOrder();
    ConsistencyBlocks out;
    out.blocks_x = (static_cast<uint32_t>(width) + kSide - 1) / kSide;
    out.blocks_y = (static_cast<uint32_t>(height) + kSide - 1) / kSide;
    out.reps.assign(size_t(out.blocks_x) * out.blocks_y, 0u);
    for (uint32_t by = 0; by < out.blocks_y; ++by)
        for (uint32_t bx = 0; bx < out.blocks_x; ++bx)
            for (uint32_t i : order) {
                const uint32_t x = bx * kSide + i % kSide, y = by * kSide + i / kSide;
                if (x >= uint32_t(width) || y >= uint32_t(height)) continue;
                const uint32_t own = owner[size_t(y) * size_t(width) + x];
                if (own == AtlasPageMap::kFree) continue;
                if (own >= (1u << 28))
                    throw Error(cat("texel consistency: face ", own - 1, " does not fit the block layout (at most ",
                                    (1u << 28) - 1, " faces)"));
                out.reps[size_t(by) * out.blocks_x + bx] = (own << 4) | i;
                break;
            }
    return out;
}

const std::vector<uint32_t>& consistencyLogTable() {
    static const std::vector<uint32_t> table = [] {
        std::vector<uint32_t> t(256);
        const double dark = shader::kLogDarkOffset;
        for (int c = 0; c < 256; ++c)
            t[size_t(c)] = static_cast<uint32_t>(std::lround(shader::kLogScale * std::log((c + dark) / dark)));
        return t;
    }();
    return table;
}

int consensusBase(double base_tolerance) {
    if (!(base_tolerance > 0.0) || !(base_tolerance <= 4.0))
        throw Error(cat("texel consistency: the base tolerance is ", base_tolerance,
                        "; expected a log-RGB distance in (0, 4] (default 0.3)"));
    return static_cast<int>(std::lround(base_tolerance * shader::kLogScale));
}

BlockVerdicts resolveConsistencyCpu(std::span<const uint32_t> slots, const ConsistencyBlocks& blocks,
                                    const ConsistencyFaces& faces, int base) {
    checkFaces(faces);
    if (slots.size() != blocks.reps.size() * kSlots)
        throw Error(cat("texel consistency: expected ", blocks.reps.size() * kSlots, " evidence slots, got ",
                        slots.size()));
    const CpuConsensus c{slots, blocks, faces, base};
    std::vector<glm::uvec4> state = c.vote();
    c.step(state, shader::kConsensusStepPair);
    c.step(state, shader::kConsensusStepSpeck);
    c.step(state, shader::kConsensusStepGrow);
    BlockVerdicts out(state.size());
    for (size_t i = 0; i < state.size(); ++i) out[i] = glm::uvec2(state[i].x, state[i].y);
    return out;
}

std::vector<glm::vec3> exposureFromEvidence(const std::vector<std::span<const uint32_t>>& slots,
                                            const std::vector<std::span<const glm::uvec2>>& verdicts,
                                            const ConsistencyFaces& faces, size_t photo_count) {
    checkFaces(faces);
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

// ---- The device side.

struct GpuTexelConsistency::Impl {
    vk::Context& ctx;
    ConsistencyFaces faces;
    int base = 0;
    vk::ComputePipeline pipeline;
    vk::Buffer log_table, charts, offsets, photos;
    vk::BufferView log_texels, chart_texels, offset_texels, photo_texels;
    struct Page {
        ConsistencyBlocks blocks;
        vk::Buffer reps, slots, verdicts;
        vk::BufferView rep_texels, slot_texels, verdict_texels;
        size_t verdict_count = 0;
    };
    std::vector<Page> pages;
    bool resolved = false;
    // Where the consensus steps run (TexelConsistencyOptions::consensus).
    bool on_device = true;
    BlockVerdicts resolveOnDevice(Page& page, vk::GpuTimer* timer);
    bool cpu_check = false;
    bool correct_exposure = true;
    uint64_t cpu_checked = 0;
    size_t photo_count = 0;
    std::vector<glm::vec3> corrections;

    Impl(vk::Context& context, const ConsistencyFaces& f, const TexelConsistencyOptions& options)
        : ctx(context),
          faces(f),
          base(consensusBase(options.base_tolerance)),
          pipeline(context, "texel_consensus", texel_consensus_spv, bindingKinds(),
                   sizeof(shader::TexelConsensusPush)),
          on_device(options.consensus == ConsensusPlace::Device ||
                    (options.consensus == ConsensusPlace::Auto &&
                     context.info().type != VK_PHYSICAL_DEVICE_TYPE_CPU)),
          cpu_check(options.cpu_check),
          correct_exposure(options.correct_exposure) {}

    static std::vector<vk::BindingKind> bindingKinds() {
        std::vector<vk::BindingKind> kinds(shader::kConsensusBindingCount, vk::BindingKind::UniformTexelBuffer);
        kinds[shader::kConsensusBindingStateOut] = vk::BindingKind::StorageBuffer;
        return kinds;
    }
    // A host-visible texel buffer holding `values` (uint32).
    void texelArray(const std::vector<uint32_t>& values, vk::Buffer& buffer, vk::BufferView& view, const char* name) {
        const VkDeviceSize bytes = std::max<size_t>(values.size(), 1) * sizeof(uint32_t);
        buffer = vk::Buffer(ctx, bytes, kTexels, vk::MemoryKind::HostVisible, name);
        std::memset(buffer.mapped(), 0, bytes);
        if (!values.empty()) std::memcpy(buffer.mapped(), values.data(), values.size() * sizeof(uint32_t));
        buffer.flush();
        view = vk::BufferView(ctx, buffer, VK_FORMAT_R32_UINT, 0, bytes, name);
    }
};

GpuTexelConsistency::GpuTexelConsistency(vk::Context& context, std::vector<ConsistencyBlocks> pages,
                                         const ConsistencyFaces& faces, const TexelConsistencyOptions& options,
                                         size_t photo_count)
    : m_impl(std::make_unique<Impl>(context, faces, options)) {
    checkFaces(faces);
    Impl& s = *m_impl;
    s.photo_count = photo_count;
    s.texelArray(consistencyLogTable(), s.log_table, s.log_texels, "consistency log table");
    s.texelArray(*faces.chart_of_face, s.charts, s.chart_texels, "consistency charts");
    s.texelArray(faces.checked->offsets, s.offsets, s.offset_texels, "consistency candidate offsets");
    s.texelArray(faces.checked->photos, s.photos, s.photo_texels, "consistency candidate photos");
    for (ConsistencyBlocks& blocks : pages) {
        Impl::Page page;
        page.blocks = std::move(blocks);
        s.texelArray(page.blocks.reps, page.reps, page.rep_texels, "consistency representatives");
        const VkDeviceSize slot_bytes = std::max<size_t>(page.blocks.reps.size(), 1) * kSlots * sizeof(uint32_t);
        page.slots = vk::Buffer(s.ctx, slot_bytes, kStorage | kTexels, vk::MemoryKind::HostVisible,
                                "consistency evidence");
        std::memset(page.slots.mapped(), 0, slot_bytes);
        page.slots.flush();
        page.slot_texels = vk::BufferView(s.ctx, page.slots, VK_FORMAT_R32_UINT, 0, slot_bytes, "consistency evidence");
        s.pages.push_back(std::move(page));
    }
}

GpuTexelConsistency::~GpuTexelConsistency() = default;

size_t GpuTexelConsistency::pageCount() const { return m_impl->pages.size(); }
const ConsistencyBlocks& GpuTexelConsistency::blocks(size_t page) const { return m_impl->pages.at(page).blocks; }
const vk::Buffer& GpuTexelConsistency::slots(size_t page) const { return m_impl->pages.at(page).slots; }
const vk::BufferView& GpuTexelConsistency::repTexels(size_t page) const { return m_impl->pages.at(page).rep_texels; }
bool GpuTexelConsistency::resolved() const { return m_impl->resolved; }
uint64_t GpuTexelConsistency::cpuCheckedBlocks() const { return m_impl->cpu_checked; }

// The consensus steps of one page on the device (texel_consensus.comp).
BlockVerdicts GpuTexelConsistency::Impl::resolveOnDevice(Page& page, vk::GpuTimer* timer) {
    Impl& s = *this;
    const size_t blocks = page.blocks.reps.size();
    const VkDeviceSize state_bytes = std::max<size_t>(blocks, 1) * sizeof(glm::uvec4);
    vk::Buffer state[2];
    vk::BufferView state_texels[2];
    for (int i = 0; i < 2; ++i) {
        state[i] = vk::Buffer(s.ctx, state_bytes, kStorage | kTexels, vk::MemoryKind::HostVisible,
                              "consistency block states");
        state_texels[i] =
            vk::BufferView(s.ctx, state[i], VK_FORMAT_R32G32B32A32_UINT, 0, state_bytes, "consistency block states");
    }
    // sets[i] reads state i and writes state 1 - i.
    vk::DescriptorSet sets[2] = {vk::DescriptorSet(s.ctx, s.pipeline), vk::DescriptorSet(s.ctx, s.pipeline)};
    for (int i = 0; i < 2; ++i) {
        sets[i].bindTexelBuffer(shader::kConsensusBindingSlots, page.slot_texels);
        sets[i].bindTexelBuffer(shader::kConsensusBindingReps, page.rep_texels);
        sets[i].bindTexelBuffer(shader::kConsensusBindingLog, s.log_texels);
        sets[i].bindTexelBuffer(shader::kConsensusBindingCharts, s.chart_texels);
        sets[i].bindTexelBuffer(shader::kConsensusBindingOffsets, s.offset_texels);
        sets[i].bindTexelBuffer(shader::kConsensusBindingPhotos, s.photo_texels);
        sets[i].bindTexelBuffer(shader::kConsensusBindingStateIn, state_texels[i]);
        sets[i].bindBuffer(shader::kConsensusBindingStateOut, state[1 - i]);
    }
    shader::TexelConsensusPush push{};
    push.blocks_x = page.blocks.blocks_x;
    push.blocks_y = page.blocks.blocks_y;
    push.base = s.base;
    const uint32_t groups = vk::groupCount(std::max<size_t>(blocks, 1), shader::kConsistencyGroupSize);
    const uint32_t gx = std::min<uint32_t>(groups, 65535u), gy = (groups + gx - 1) / gx;
    // Vote: state 1 (reads nothing of state 0); pair: 1 -> 0; speck: 0 -> 1; grow: 1 -> 0.
    const std::pair<uint32_t, int> steps[] = {{shader::kConsensusStepVote, 0},
                                              {shader::kConsensusStepPair, 1},
                                              {shader::kConsensusStepSpeck, 0},
                                              {shader::kConsensusStepGrow, 1}};
    s.ctx.submitAndWait([&](VkCommandBuffer cmd) {
        vk::allBeforeBarrier(cmd);
        if (timer) timer->begin(cmd, "texel consensus");
        for (const auto& [step, set] : steps) {
            push.step = step;
            s.pipeline.bind(cmd, sets[set]);
            s.pipeline.push(cmd, push);
            s.pipeline.dispatch(cmd, gx, gy);
            vk::allBeforeBarrier(cmd);
        }
        if (timer) timer->end(cmd, "texel consensus");
        vk::deviceToHostBarrier(cmd);
    });
    state[0].invalidate();
    const auto* final_state = reinterpret_cast<const glm::uvec4*>(state[0].mapped());
    BlockVerdicts out(blocks);
    for (size_t b = 0; b < blocks; ++b) out[b] = glm::uvec2(final_state[b].x, final_state[b].y);
    return out;
}

void GpuTexelConsistency::resolve(vk::GpuTimer* timer) {
    Impl& s = *m_impl;
    if (s.resolved) throw Error("texel consistency: already resolved");
    // Every dispatch that wrote evidence ended with a fence wait; make its
    // writes visible to the host (the slots are host-visible memory).
    s.ctx.submitAndWait([&](VkCommandBuffer cmd) { vk::deviceToHostBarrier(cmd); });
    std::vector<std::span<const uint32_t>> evidence(s.pages.size());
    std::vector<BlockVerdicts> verdicts(s.pages.size());
    for (size_t k = 0; k < s.pages.size(); ++k) {
        Impl::Page& page = s.pages[k];
        page.slots.invalidate();
        evidence[k] = {reinterpret_cast<const uint32_t*>(page.slots.mapped()), page.blocks.reps.size() * kSlots};
        verdicts[k] =
            s.on_device ? s.resolveOnDevice(page, timer) : resolveConsistencyCpu(evidence[k], page.blocks, s.faces, s.base);
        if (s.cpu_check) {
            const BlockVerdicts cpu = resolveConsistencyCpu(evidence[k], page.blocks, s.faces, s.base);
            const BlockVerdicts& ours = verdicts[k];
            for (size_t b = 0; b < cpu.size(); ++b)
                if (cpu[b] != ours[b])
                    throw Error(cat("texel consistency: page ", k, " block ", b, " (", b % page.blocks.blocks_x, ", ",
                                    b / page.blocks.blocks_x, "): the ", s.on_device ? "device's" : "host's",
                                    " verdict (", ours[b].x, ", ", ours[b].y, ") differs from the CPU reference's (",
                                    cpu[b].x, ", ", cpu[b].y, ")"));
            s.cpu_checked += cpu.size();
        }
    }
    std::vector<std::span<const glm::uvec2>> verdict_pages(verdicts.begin(), verdicts.end());
    s.corrections = s.correct_exposure ? exposureFromEvidence(evidence, verdict_pages, s.faces, s.photo_count)
                                       : std::vector<glm::vec3>(s.photo_count, glm::vec3(1.0f));
    // The evidence, the representatives and the consensus's inputs go; the
    // verdicts stay (one copy: host-visible, read by the texel passes and
    // the report).
    for (vk::BufferView* view : {&s.log_texels, &s.chart_texels, &s.offset_texels, &s.photo_texels}) *view = vk::BufferView();
    for (vk::Buffer* buffer : {&s.log_table, &s.charts, &s.offsets, &s.photos}) *buffer = vk::Buffer();
    for (size_t k = 0; k < s.pages.size(); ++k) {
        Impl::Page& page = s.pages[k];
        page.slot_texels = vk::BufferView();
        page.rep_texels = vk::BufferView();
        page.slots = vk::Buffer();
        page.reps = vk::Buffer();
        std::vector<uint32_t>().swap(page.blocks.reps);
        const size_t blocks = verdicts[k].size();
        const VkDeviceSize verdict_bytes = std::max<size_t>(blocks, 1) * sizeof(glm::uvec2);
        page.verdicts = vk::Buffer(s.ctx, verdict_bytes, kTexels, vk::MemoryKind::HostVisible, "consistency verdicts");
        std::memset(page.verdicts.mapped(), 0, verdict_bytes);
        if (blocks > 0) std::memcpy(page.verdicts.mapped(), verdicts[k].data(), blocks * sizeof(glm::uvec2));
        page.verdicts.flush();
        page.verdict_count = blocks;
        BlockVerdicts().swap(verdicts[k]);
        page.verdict_texels =
            vk::BufferView(s.ctx, page.verdicts, VK_FORMAT_R32G32_UINT, 0, verdict_bytes, "consistency verdicts");
    }
    s.resolved = true;
}

const std::vector<glm::vec3>& GpuTexelConsistency::exposureCorrections() const {
    if (!m_impl->resolved) throw Error("texel consistency: exposure asked for before resolve()");
    return m_impl->corrections;
}

std::span<const glm::uvec2> GpuTexelConsistency::verdicts(size_t page) const {
    if (!m_impl->resolved) throw Error("texel consistency: verdicts asked for before resolve()");
    const Impl::Page& p = m_impl->pages.at(page);
    return {reinterpret_cast<const glm::uvec2*>(p.verdicts.mapped()), p.verdict_count};
}

const vk::BufferView& GpuTexelConsistency::verdictTexels(size_t page) const {
    if (!m_impl->resolved) throw Error("texel consistency: verdicts asked for before resolve()");
    return m_impl->pages.at(page).verdict_texels;
}

// ---- The report.

void countConsistency(const std::vector<uint32_t>& owner, int width, const std::vector<uint32_t>& texels,
                      const ConsistencyBlocks& blocks, std::span<const glm::uvec2> verdicts, const ConsistencyFaces& faces,
                      const TexelCandidates& sampled, TexelConsistencyReport& report) {
    checkFaces(faces);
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
                uint32_t rank = 0;
                if (code > shader::kTexelLenientBase) rank = shader::kTexelStrictBase - code;
                else if (code > shader::kTexelRejectedBase) rank = shader::kTexelLenientBase - code;
                else rank = shader::kTexelRejectedBase - code;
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
