// The GPU ray caster: the host-built hierarchy in device-local buffers, one
// compute pipeline per query (shaders/ray_cast_{points,samples,frame}.comp),
// queries split into batches that fit the device's dispatch and binding
// limits. Every batch is one synchronous submission: parameters (vkCmdUpdate
// Buffer), a clear where the shader accumulates, the dispatch, and the results
// read from mapped memory. Inputs and outputs are host-visible buffers: each
// element is read or written once per query, so staging copies would cost more
// than they save even across a bus; the hierarchy, read by every ray, is
// device-local.
#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "spv/ray_cast_frame_spv.h"
#include "spv/ray_cast_points_spv.h"
#include "spv/ray_cast_samples_spv.h"
#include "visibility/bvh.h"
#include "visibility/ray_cast.h"
#include "vk/barriers.h"
#include "vk/buffer.h"
#include "vk/context.h"
#include "vk/descriptor_set.h"
#include "vk/pipeline.h"
#include "vk/transfer.h"

namespace vktex {
namespace {

using shader::FaceSampleWork;
using shader::RayCastParams;
using shader::RayCastPush;

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
// Rays one submission traces at most: ~1M keeps a submission well under a
// second on a discrete GPU (desktop drivers reset the device after ~2 s) and
// its buffers at a few megabytes, while the per-submission overhead stays
// negligible.
constexpr uint64_t kMaxBatchRays = uint64_t{1} << 20;
// A face's chunks all go into one batch, so a batch holds at least this many.
constexpr uint64_t kMaxChunksPerFace =
    (uint64_t{kMaxFaceSampleLevel} * kMaxFaceSampleLevel + shader::kFaceSamplesPerChunk - 1) /
    shader::kFaceSamplesPerChunk;
// Counters per work entry in the samples pass: in front, in photo, visible.
constexpr uint64_t kCountsPerFace = 3;

class GpuRayCaster final : public RayCaster {
public:
    GpuRayCaster(vk::Context& context, const RasterMesh& mesh, uint32_t max_batch_items);

    std::vector<uint8_t> pointsOccluded(std::span<const glm::vec4> points, const glm::vec3& eye) override;
    FaceSampleCounts faceSamples(const FaceSampleQuery& query) override;
    VisibilityBuffer castFrame(const RasterView& view) override;
    size_t bvhNodes() const override { return m_bvh.nodes.size(); }
    double buildMs() const override { return m_bvh.build_ms; }

private:
    // Items of `element_bytes` one batch may hold: one dispatch's invocations,
    // one binding, kMaxBatchRays / rays_per_item, and the caller's cap.
    uint64_t batchItems(uint64_t element_bytes, uint64_t rays_per_item) const;
    // Grows `buffer` (host-visible) to at least `bytes` and binds it.
    void ensure(vk::Buffer& buffer, VkDeviceSize bytes, const char* name, vk::DescriptorSet& set, uint32_t binding);
    // One batch: parameters, optional clear of [0, clear_bytes) of `clear`, dispatch.
    void submit(const vk::ComputePipeline& pipeline, const vk::DescriptorSet& set, const RayCastParams& params,
                const RayCastPush& push, const vk::Buffer* clear = nullptr, VkDeviceSize clear_bytes = 0);
    void checkBinding(VkDeviceSize bytes, const char* what) const;
    template <class T>
    vk::Buffer deviceBuffer(std::span<const T> values, const char* name);

    vk::Context& m_ctx;
    Bvh m_bvh;
    uint32_t m_face_count;
    uint32_t m_max_batch_items;
    vk::ComputePipeline m_points_pipeline, m_samples_pipeline, m_frame_pipeline;
    vk::Buffer m_nodes, m_triangles, m_positions, m_indices, m_params;
    vk::Buffer m_points, m_occluded, m_work, m_counts, m_keys;  // per batch, host-visible
    vk::DescriptorSet m_points_set, m_samples_set, m_frame_set;
};

GpuRayCaster::GpuRayCaster(vk::Context& context, const RasterMesh& mesh, uint32_t max_batch_items)
    : m_ctx(context),
      m_bvh(buildBvh(mesh)),
      m_face_count(mesh.faceCount()),
      m_max_batch_items(max_batch_items),
      m_points_pipeline(context, "ray_cast_points", ray_cast_points_spv, shader::kRayPointsBindingCount,
                        sizeof(RayCastPush)),
      m_samples_pipeline(context, "ray_cast_samples", ray_cast_samples_spv, shader::kRaySamplesBindingCount,
                         sizeof(RayCastPush)),
      m_frame_pipeline(context, "ray_cast_frame", ray_cast_frame_spv, shader::kRayFrameBindingCount,
                       sizeof(RayCastPush)) {
    m_nodes = deviceBuffer<shader::BvhNode>(m_bvh.nodes, "hierarchy nodes");
    m_triangles = deviceBuffer<shader::RayTriangle>(m_bvh.triangles, "hierarchy triangles");
    m_positions = deviceBuffer<glm::vec4>(mesh.positions, "mesh vertices");
    m_indices = deviceBuffer<uint32_t>(mesh.indices, "mesh indices");
    m_params = vk::Buffer(m_ctx, sizeof(RayCastParams), kStorage, vk::MemoryKind::DeviceLocal, "ray cast params");
    m_points_set = vk::DescriptorSet(m_ctx, m_points_pipeline);
    m_samples_set = vk::DescriptorSet(m_ctx, m_samples_pipeline);
    m_frame_set = vk::DescriptorSet(m_ctx, m_frame_pipeline);
    for (vk::DescriptorSet* set : {&m_points_set, &m_samples_set, &m_frame_set}) {
        set->bindBuffer(shader::kRayBindingNodes, m_nodes);
        set->bindBuffer(shader::kRayBindingTriangles, m_triangles);
        set->bindBuffer(shader::kRayBindingParams, m_params);
    }
    m_samples_set.bindBuffer(shader::kRaySamplesBindingPositions, m_positions);
    m_samples_set.bindBuffer(shader::kRaySamplesBindingIndices, m_indices);
}

void GpuRayCaster::checkBinding(VkDeviceSize bytes, const char* what) const {
    const VkDeviceSize range = m_ctx.limits().maxStorageBufferRange;
    if (bytes > range)
        throw Error(cat("GPU ray caster: the ", what, " of this ", m_face_count, "-face mesh need ", bytes,
                        " bytes, more than the device's ", range,
                        "-byte storage buffer limit (maxStorageBufferRange); use the CPU backend or split the mesh"));
}

template <class T>
vk::Buffer GpuRayCaster::deviceBuffer(std::span<const T> values, const char* name) {
    const VkDeviceSize bytes = values.size_bytes();
    checkBinding(bytes, name);
    vk::Buffer buffer(m_ctx, bytes, kStorage, vk::MemoryKind::DeviceLocal, name);
    vk::uploadSpan<T>(m_ctx, buffer, values);
    return buffer;
}

uint64_t GpuRayCaster::batchItems(uint64_t element_bytes, uint64_t rays_per_item) const {
    const VkPhysicalDeviceLimits& limits = m_ctx.limits();
    uint64_t items = uint64_t{limits.maxComputeWorkGroupCount[0]} * shader::kRayCastGroupSize;
    items = std::min(items, limits.maxStorageBufferRange / element_bytes);
    items = std::min(items, kMaxBatchRays / rays_per_item);
    if (m_max_batch_items > 0) items = std::min<uint64_t>(items, m_max_batch_items);
    return std::max<uint64_t>(items, 1);
}

void GpuRayCaster::ensure(vk::Buffer& buffer, VkDeviceSize bytes, const char* name, vk::DescriptorSet& set,
                          uint32_t binding) {
    if (buffer.valid() && buffer.size() >= bytes) return;
    buffer = vk::Buffer(m_ctx, bytes, kStorage, vk::MemoryKind::HostVisible, name);
    set.bindBuffer(binding, buffer);
}

void GpuRayCaster::submit(const vk::ComputePipeline& pipeline, const vk::DescriptorSet& set,
                          const RayCastParams& params, const RayCastPush& push, const vk::Buffer* clear,
                          VkDeviceSize clear_bytes) {
    m_ctx.submitAndWait([&](VkCommandBuffer cmd) {
        vk::allBeforeBarrier(cmd);
        vkCmdUpdateBuffer(cmd, m_params.handle(), 0, sizeof(RayCastParams), &params);
        if (clear) vkCmdFillBuffer(cmd, clear->handle(), 0, clear_bytes, 0);
        vk::transferToComputeBarrier(cmd);
        pipeline.bind(cmd, set);
        pipeline.push(cmd, push);
        pipeline.dispatch(cmd, vk::groupCount(push.count, shader::kRayCastGroupSize));
        vk::deviceToHostBarrier(cmd);
    });
}

std::vector<uint8_t> GpuRayCaster::pointsOccluded(std::span<const glm::vec4> points, const glm::vec3& eye) {
    checkPoints(points, eye);
    std::vector<uint8_t> out(points.size(), 0);
    const RayCastParams params = pointsParams(eye, m_bvh.epsilon);
    const uint64_t per_batch = batchItems(sizeof(glm::vec4), 1);
    for (size_t first = 0; first < points.size(); first += per_batch) {
        const size_t n = static_cast<size_t>(std::min<uint64_t>(per_batch, points.size() - first));
        ensure(m_points, n * sizeof(glm::vec4), "ray cast points", m_points_set, shader::kRayPointsBindingPoints);
        ensure(m_occluded, n * sizeof(uint32_t), "ray cast occluded", m_points_set,
               shader::kRayPointsBindingOccluded);
        std::memcpy(m_points.mapped(), points.data() + first, n * sizeof(glm::vec4));
        m_points.flush(0, n * sizeof(glm::vec4));
        submit(m_points_pipeline, m_points_set, params, RayCastPush{static_cast<uint32_t>(n), 0, 0, 0});
        m_occluded.invalidate(0, n * sizeof(uint32_t));
        const auto* result = reinterpret_cast<const uint32_t*>(m_occluded.mapped());
        for (size_t i = 0; i < n; ++i) out[first + i] = result[i] != 0 ? 1 : 0;
    }
    return out;
}

FaceSampleCounts GpuRayCaster::faceSamples(const FaceSampleQuery& query) {
    checkFaceSampleQuery(query, m_face_count);
    const RayCastParams params = viewParams(*query.view, query.camera, m_bvh.epsilon);
    FaceSampleCounts counts;
    counts.in_front.assign(m_face_count, 0);
    counts.in_photo.assign(m_face_count, 0);
    counts.visible.assign(m_face_count, 0);
    // Chunks per batch; the work entries (at most one per chunk) and their
    // counters must fit one binding each.
    const uint64_t max_chunks = std::max(
        batchItems(std::max(sizeof(FaceSampleWork), kCountsPerFace * sizeof(uint32_t)), shader::kFaceSamplesPerChunk),
        kMaxChunksPerFace);
    std::vector<FaceSampleWork> batch;
    uint64_t chunks = 0;
    auto run = [&] {
        if (batch.empty()) return;
        const VkDeviceSize work_bytes = batch.size() * sizeof(FaceSampleWork);
        const VkDeviceSize count_bytes = batch.size() * kCountsPerFace * sizeof(uint32_t);
        ensure(m_work, work_bytes, "ray cast sample work", m_samples_set, shader::kRaySamplesBindingWork);
        ensure(m_counts, count_bytes, "ray cast sample counts", m_samples_set, shader::kRaySamplesBindingCounts);
        std::memcpy(m_work.mapped(), batch.data(), work_bytes);
        m_work.flush(0, work_bytes);
        submit(m_samples_pipeline, m_samples_set, params,
               RayCastPush{static_cast<uint32_t>(chunks), 0, static_cast<uint32_t>(batch.size()), 0}, &m_counts,
               count_bytes);
        m_counts.invalidate(0, count_bytes);
        const auto* c = reinterpret_cast<const uint32_t*>(m_counts.mapped());
        for (size_t e = 0; e < batch.size(); ++e) {
            counts.in_front[batch[e].face] = c[kCountsPerFace * e];
            counts.in_photo[batch[e].face] = c[kCountsPerFace * e + 1];
            counts.visible[batch[e].face] = c[kCountsPerFace * e + 2];
        }
        batch.clear();
        chunks = 0;
    };
    for (uint32_t f = 0; f < m_face_count; ++f) {
        const uint32_t level = query.levels[f];
        if (level == 0) continue;
        const uint64_t face_chunks = faceSampleChunks(level);
        if (chunks + face_chunks > max_chunks) run();
        batch.push_back(FaceSampleWork{static_cast<uint32_t>(chunks), f, level, 0});
        chunks += face_chunks;
    }
    run();
    return counts;
}

VisibilityBuffer GpuRayCaster::castFrame(const RasterView& view) {
    const RayCastParams params = viewParams(view, nullptr, m_bvh.epsilon);
    VisibilityBuffer buffer;
    buffer.width = view.frame.width;
    buffer.height = view.frame.height;
    buffer.keys.resize(static_cast<size_t>(buffer.width) * static_cast<size_t>(buffer.height));
    const size_t width = static_cast<size_t>(buffer.width);
    const size_t rows_per_batch = std::max<size_t>(1, static_cast<size_t>(batchItems(sizeof(uint64_t), 1)) / width);
    for (size_t y0 = 0; y0 < static_cast<size_t>(buffer.height); y0 += rows_per_batch) {
        const size_t rows = std::min(rows_per_batch, static_cast<size_t>(buffer.height) - y0);
        const size_t n = rows * width;
        ensure(m_keys, n * sizeof(uint64_t), "ray cast keys", m_frame_set, shader::kRayFrameBindingKeys);
        submit(m_frame_pipeline, m_frame_set, params,
               RayCastPush{static_cast<uint32_t>(n), static_cast<uint32_t>(y0), 0, 0});
        m_keys.invalidate(0, n * sizeof(uint64_t));
        std::memcpy(buffer.keys.data() + y0 * width, m_keys.mapped(), n * sizeof(uint64_t));
    }
    return buffer;
}

}  // namespace

std::unique_ptr<RayCaster> makeGpuRayCaster(vk::Context& context, const RasterMesh& mesh, uint32_t max_batch_items) {
    return std::make_unique<GpuRayCaster>(context, mesh, max_batch_items);
}

}  // namespace vktex
