// The silhouette guard's map of a visibility band on the GPU
// (shaders/silhouette_map_shared.h has the layout): built once per band, then
// read by texel sampling with one load per texel instead of scanning the
// guard's window of keys for every texel and candidate photo.
#pragma once

#include <cstdint>

#include "vk/buffer.h"
#include "vk/buffer_view.h"
#include "vk/context.h"
#include "vk/descriptor_set.h"
#include "vk/pipeline.h"

namespace vktex {

class GpuSilhouetteMap {
public:
    explicit GpuSilhouetteMap(vk::Context& context);

    // Sizes the buffers for a band of `band_rows` x `frame_width` keys and the
    // guard's `reach` (they only grow). Call before recording; map() may be a
    // new buffer afterwards. `reach` at most kSilhouetteMaxReach (vktex::Error).
    void prepare(uint32_t frame_width, uint32_t band_rows, uint32_t reach);
    // Records both passes over `keys` (the band, written by earlier commands;
    // the caller orders them before) and a barrier after which compute
    // shaders may read map(). Uses the sizes of the last prepare().
    void record(VkCommandBuffer cmd, const vk::Buffer& keys);
    const vk::Buffer& map() const { return m_map; }
    // The map as R32_UINT texels (how texel sampling reads it); remade with map().
    const vk::BufferView& mapTexels() const { return m_map_texels; }

private:
    vk::Context& m_ctx;
    vk::ComputePipeline m_pipeline;
    vk::DescriptorSet m_set;
    vk::Buffer m_mask, m_map;
    vk::BufferView m_mask_texels, m_map_texels;
    vk::BufferViewCache m_keys_view;
    uint32_t m_width = 0, m_rows_count = 0, m_reach = 0;
};

}  // namespace vktex
