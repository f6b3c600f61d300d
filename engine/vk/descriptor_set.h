// One descriptor set (set 0) for a ComputePipeline, from its own small pool.
// Move-only. Writes take effect immediately (vkUpdateDescriptorSets), so do not
// rebind while a submitted command buffer still uses the set. The resources
// bound must outlive every use of the set.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "vk/pipeline.h"

namespace vktex::vk {

class Buffer;
class BufferView;
class Context;
class Image;
class Sampler;

class DescriptorSet {
public:
    DescriptorSet() = default;
    DescriptorSet(Context& context, const ComputePipeline& pipeline);
    ~DescriptorSet();
    DescriptorSet(DescriptorSet&& other) noexcept;
    DescriptorSet& operator=(DescriptorSet&& other) noexcept;
    DescriptorSet(const DescriptorSet&) = delete;
    DescriptorSet& operator=(const DescriptorSet&) = delete;

    VkDescriptorSet handle() const { return m_set; }
    // The set layout it was made for (ComputePipeline::bind checks it).
    VkDescriptorSetLayout setLayout() const { return m_set_layout; }

    // Each throws vktex::Error naming the pipeline when `binding` is out of range
    // or of another kind. Range in bytes; VK_WHOLE_SIZE = to the end.
    void bindBuffer(uint32_t binding, const Buffer& buffer, VkDeviceSize offset = 0,
                    VkDeviceSize range = VK_WHOLE_SIZE);
    // A uniform buffer (BindingKind::UniformBuffer), the whole of `buffer`
    // (at most maxUniformBufferRange bytes, else vktex::Error).
    void bindUniformBuffer(uint32_t binding, const Buffer& buffer);
    // A uniform texel buffer (BindingKind::UniformTexelBuffer).
    void bindTexelBuffer(uint32_t binding, const BufferView& view);
    void bindStorageImage(uint32_t binding, const Image& image);                          // GENERAL
    void bindSampledImage(uint32_t binding, const Image& image, const Sampler& sampler);  // SHADER_READ_ONLY_OPTIMAL

    // Empty when every binding has been written, else e.g. "binding 2 (storage buffer)".
    std::vector<std::string> unboundBindings() const;
    const std::string& pipelineName() const { return m_pipeline_name; }

private:
    void check(uint32_t binding, BindingKind kind) const;
    void write(uint32_t binding, VkDescriptorType type, const VkDescriptorBufferInfo* buffer,
               const VkDescriptorImageInfo* image, const VkBufferView* texel_view = nullptr);
    void release();

    Context* m_context = nullptr;
    std::string m_pipeline_name;
    std::vector<BindingKind> m_bindings;
    std::vector<bool> m_bound;
    VkDescriptorSetLayout m_set_layout = VK_NULL_HANDLE;  // not owned
    VkDescriptorPool m_pool = VK_NULL_HANDLE;
    VkDescriptorSet m_set = VK_NULL_HANDLE;  // freed with the pool
};

}  // namespace vktex::vk
