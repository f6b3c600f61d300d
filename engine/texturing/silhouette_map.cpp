#include "texturing/silhouette_map.h"

#include <algorithm>
#include <vector>

#include "core/error.h"
#include "silhouette_map_shared.h"
#include "spv/silhouette_map_spv.h"
#include "texturing/texel_sampler.h"
#include "vk/barriers.h"

namespace vktex {
namespace {

using shader::SilhouetteMapPush;

static_assert(kMaxSilhouettePx == int(shader::kSilhouetteMaxReach), "the sampler's limit is the map's");

uint32_t strideGroups(uint64_t items) {
    const uint64_t groups = std::max<uint64_t>(1, vk::groupCount(items, shader::kSilhouetteGroupSize));
    return static_cast<uint32_t>(std::min<uint64_t>(groups, 65535));
}

std::vector<vk::BindingKind> silhouetteBindings() {
    std::vector<vk::BindingKind> kinds(shader::kSilhouetteBindingCount, vk::BindingKind::StorageBuffer);
    kinds[shader::kSilhouetteBindingKeys] = vk::BindingKind::UniformTexelBuffer;
    kinds[shader::kSilhouetteBindingMaskTexels] = vk::BindingKind::UniformTexelBuffer;
    return kinds;
}

}  // namespace

GpuSilhouetteMap::GpuSilhouetteMap(vk::Context& context)
    : m_ctx(context),
      m_pipeline(context, "silhouette_map", silhouette_map_spv, silhouetteBindings(), sizeof(SilhouetteMapPush)),
      m_set(context, m_pipeline) {}

void GpuSilhouetteMap::prepare(uint32_t frame_width, uint32_t band_rows, uint32_t reach) {
    if (reach > shader::kSilhouetteMaxReach)
        throw Error(cat("silhouette map: a reach of ", reach, " pixels; expected at most ", shader::kSilhouetteMaxReach));
    m_width = frame_width;
    m_rows_count = band_rows;
    m_reach = reach;
    const VkDeviceSize mask_bytes =
        std::max<VkDeviceSize>(1, VkDeviceSize{shader::silhouetteMaskWords(frame_width)} * band_rows) * sizeof(uint32_t);
    const VkDeviceSize map_bytes =
        std::max<VkDeviceSize>(1, VkDeviceSize{shader::silhouetteMapWords(frame_width, reach)} *
                                      shader::silhouetteMapRows(band_rows, reach)) *
        sizeof(uint32_t);
    const vk::MemoryKind kind = vk::MemoryKind::DeviceLocal;
    constexpr VkBufferUsageFlags kUsage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
    if (!m_mask.valid() || m_mask.size() < mask_bytes) {
        m_mask_texels = vk::BufferView();
        m_mask = vk::Buffer(m_ctx, mask_bytes, kUsage, kind, "silhouette mask");
        m_mask_texels = vk::BufferView(m_ctx, m_mask, VK_FORMAT_R32_UINT, 0, mask_bytes, "silhouette mask");
        m_set.bindBuffer(shader::kSilhouetteBindingMask, m_mask);
        m_set.bindTexelBuffer(shader::kSilhouetteBindingMaskTexels, m_mask_texels);
    }
    if (!m_map.valid() || m_map.size() < map_bytes) {
        // Transfer source: tests read the map back.
        m_map_texels = vk::BufferView();
        m_map = vk::Buffer(m_ctx, map_bytes, kUsage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, kind, "silhouette map");
        m_map_texels = vk::BufferView(m_ctx, m_map, VK_FORMAT_R32_UINT, 0, map_bytes, "silhouette map");
        m_set.bindBuffer(shader::kSilhouetteBindingMap, m_map);
    }
}

void GpuSilhouetteMap::record(VkCommandBuffer cmd, const vk::Buffer& keys) {
    const VkDeviceSize key_bytes = VkDeviceSize{m_rows_count} * m_width * sizeof(uint64_t);
    m_set.bindTexelBuffer(shader::kSilhouetteBindingKeys,
                          m_keys_view.view(m_ctx, keys, VK_FORMAT_R32G32_UINT, key_bytes, "silhouette keys"));
    SilhouetteMapPush push{m_width, m_rows_count, m_reach, shader::kSilhouetteModeMask};
    const uint64_t mask_words = uint64_t{shader::silhouetteMaskWords(m_width)} * m_rows_count;
    const uint64_t map_words =
        uint64_t{shader::silhouetteMapWords(m_width, m_reach)} * shader::silhouetteMapRows(m_rows_count, m_reach);
    m_pipeline.bind(cmd, m_set);
    m_pipeline.push(cmd, &push, sizeof(push));
    m_pipeline.dispatch(cmd, strideGroups(mask_words));
    vk::computeBarrier(cmd);
    push.mode = shader::kSilhouetteModeDilate;
    m_pipeline.push(cmd, &push, sizeof(push));
    m_pipeline.dispatch(cmd, strideGroups(map_words));
    vk::computeBarrier(cmd);
}

}  // namespace vktex
