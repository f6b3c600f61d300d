#include "texturing/silhouette_map.h"

#include <algorithm>

#include "silhouette_map_shared.h"
#include "spv/silhouette_map_spv.h"
#include "vk/barriers.h"

namespace vktex {
namespace {

using shader::SilhouetteMapPush;

uint32_t strideGroups(uint64_t items) {
    const uint64_t groups = std::max<uint64_t>(1, vk::groupCount(items, shader::kSilhouetteGroupSize));
    return static_cast<uint32_t>(std::min<uint64_t>(groups, 65535));
}

}  // namespace

GpuSilhouetteMap::GpuSilhouetteMap(vk::Context& context)
    : m_ctx(context),
      m_pipeline(context, "silhouette_map", silhouette_map_spv, shader::kSilhouetteBindingCount,
                 sizeof(SilhouetteMapPush)),
      m_set(context, m_pipeline) {}

void GpuSilhouetteMap::prepare(uint32_t frame_width, uint32_t band_rows, uint32_t reach) {
    m_width = frame_width;
    m_rows_count = band_rows;
    m_reach = reach;
    const VkDeviceSize words = shader::silhouetteMapWords(frame_width, reach);
    const VkDeviceSize row_bytes = std::max<VkDeviceSize>(1, words * band_rows) * sizeof(uint32_t);
    const VkDeviceSize map_bytes =
        std::max<VkDeviceSize>(1, words * shader::silhouetteMapRows(band_rows, reach)) * sizeof(uint32_t);
    const vk::MemoryKind kind = vk::MemoryKind::DeviceLocal;
    if (!m_rows.valid() || m_rows.size() < row_bytes) {
        m_rows = vk::Buffer(m_ctx, row_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, kind, "silhouette rows");
        m_set.bindBuffer(shader::kSilhouetteBindingRows, m_rows);
    }
    if (!m_map.valid() || m_map.size() < map_bytes) {
        // Transfer source: tests read the map back.
        m_map = vk::Buffer(m_ctx, map_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                           kind, "silhouette map");
        m_set.bindBuffer(shader::kSilhouetteBindingMap, m_map);
    }
}

void GpuSilhouetteMap::record(VkCommandBuffer cmd, const vk::Buffer& keys) {
    m_set.bindBuffer(shader::kSilhouetteBindingKeys, keys);
    SilhouetteMapPush push{m_width, m_rows_count, m_reach, shader::kSilhouetteModeRows};
    const uint64_t words = shader::silhouetteMapWords(m_width, m_reach);
    const uint64_t row_runs =
        (words + shader::kSilhouetteRunWords - 1) / shader::kSilhouetteRunWords * uint64_t{m_rows_count};
    const uint64_t map_rows = shader::silhouetteMapRows(m_rows_count, m_reach);
    const uint64_t column_runs = (map_rows + shader::kSilhouetteRunRows - 1) / shader::kSilhouetteRunRows * words;
    m_pipeline.bind(cmd, m_set);
    m_pipeline.push(cmd, &push, sizeof(push));
    m_pipeline.dispatch(cmd, strideGroups(row_runs));
    vk::computeBarrier(cmd);
    push.mode = shader::kSilhouetteModeColumns;
    m_pipeline.push(cmd, &push, sizeof(push));
    m_pipeline.dispatch(cmd, strideGroups(column_runs));
    vk::computeBarrier(cmd);
}

}  // namespace vktex
