// Global memory barriers for the buffer traffic between dispatches, transfers
// and the host. Buffers need no layout transitions, so one VkMemoryBarrier per
// hazard is all that is required; image layout transitions live on Image.
//
// Within one queue a barrier orders everything recorded before it (in this and
// earlier submissions) against everything after it, so "dispatch A; barrier;
// dispatch B" is correct even when A and B are in different command buffers.
#pragma once

#include <vulkan/vulkan.h>

namespace vktex::vk {

void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                   VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);

// Shader writes of earlier dispatches -> shader reads/writes of later ones.
void computeBarrier(VkCommandBuffer cmd);
// Transfer writes (copy, fill) -> shader reads/writes.
void transferToComputeBarrier(VkCommandBuffer cmd);
// Shader writes -> transfer reads/writes (copy out, fill).
void computeToTransferBarrier(VkCommandBuffer cmd);
// Any device write -> host reads (after the fence wait), for mapped readback.
void deviceToHostBarrier(VkCommandBuffer cmd);
// Everything this queue ran before (dispatches, fills, copies, in this and
// earlier submissions) -> the compute and transfer work recorded after it.
// Fence waits alone make no memory dependency between submissions.
void allBeforeBarrier(VkCommandBuffer cmd);

}  // namespace vktex::vk
