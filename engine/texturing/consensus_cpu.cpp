// The CPU reference of the per-texel consistency test's consensus
// (texel_consistency.h: resolveConsistencyCpu; consensus_vote.h: the vote),
// the same steps and integers as texel_consensus.comp.
#include <algorithm>
#include <future>
#include <vector>

#include "core/error.h"
#include "texturing/consensus_vote.h"
#include "texturing/texel_consistency.h"

namespace vktex {
namespace {

constexpr uint32_t kSlots = shader::kConsistencySlots;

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

void checkConsistencyFaces(const ConsistencyFaces& faces) {
    if (!faces.checked || !faces.chart_of_face || faces.checked->offsets.empty() ||
        faces.chart_of_face->size() + 1 != faces.checked->offsets.size() ||
        faces.checked->offsets.back() != faces.checked->photos.size())
        throw Error("texel consistency: expected candidate offsets and a chart for every face");
}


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


BlockVerdicts resolveConsistencyCpu(std::span<const uint32_t> slots, const ConsistencyBlocks& blocks,
                                    const ConsistencyFaces& faces, int base) {
    checkConsistencyFaces(faces);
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


}  // namespace vktex
