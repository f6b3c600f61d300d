// Per-texel photo consistency: the block layout, the options, and the
// consensus on the device (texel_consistency.h). The CPU reference is in
// consensus_cpu.cpp, the exposure in exposure_from_evidence.cpp, the counts in
// consistency_report.cpp.
#include "texturing/texel_consistency.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "atlas/atlas_raster.h"
#include "core/error.h"
#include "texturing/consensus_vote.h"
#include "spv/texel_consensus_spv.h"
#include "texel_consistency_shared.h"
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

void checkTexelConsistencyOptions(const TexelConsistencyOptions& o) {
    consensusBase(o.base_tolerance);
    if (!(o.misregistration_px >= 0.0) || !(o.misregistration_px <= 16.0))
        throw Error(cat("texel consistency: the misregistration allowance is ", o.misregistration_px,
                        " pixels; expected 0 to 16"));
    if (o.evidence_reduce < 0 || o.evidence_reduce > 2)
        throw Error(cat("texel consistency: the evidence is read at 1/1 or 1/2 of the photo size (0: by size), got 1/",
                        o.evidence_reduce));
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
    checkConsistencyFaces(faces);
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

}  // namespace vktex
