// A compute pipeline built from embedded SPIR-V, with its descriptor-set
// layout (set 0, bindings 0..N-1 of the given kinds) and one push-constant
// range. Move-only. The binding list must match the shader's declarations;
// validation reports a mismatch when the pipeline is created.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace vktex::vk {

class Context;
class DescriptorSet;

enum class BindingKind {
    StorageBuffer,         // layout(std430, binding = i) buffer
    StorageImage,          // layout(binding = i, <format>) uniform image2D, used in GENERAL layout
    CombinedImageSampler,  // layout(binding = i) uniform sampler2D, used in SHADER_READ_ONLY_OPTIMAL
    UniformBuffer,         // layout(std140, binding = i) uniform Block: per-dispatch constants too large
                           // for push constants. On lavapipe a storage-buffer load is a loop over the
                           // SIMD lanes even at a uniform address; a uniform block at a uniform offset
                           // is read once and broadcast.
    UniformTexelBuffer,    // layout(binding = i) uniform usamplerBuffer (or samplerBuffer), read with
                           // texelFetch through a vk::BufferView: one gather on lavapipe where a
                           // storage-buffer load is a loop over the lanes (vk/buffer_view.h).
};

const char* bindingKindName(BindingKind kind);
VkDescriptorType descriptorType(BindingKind kind);

// Number of workgroups of `group_size` invocations covering `items` (rounds up).
// Throws vktex::Error if that exceeds what one dispatch dimension can hold.
uint32_t groupCount(uint64_t items, uint32_t group_size);

class ComputePipeline {
public:
    ComputePipeline() = default;
    // `spirv`: a whole SPIR-V module (checked for the magic number) with entry
    // point "main". `push_constant_size` in bytes, a multiple of 4 (0 = none),
    // at most maxPushConstantsSize. `name` labels errors and validation messages.
    // `specialization[i]` is the value of the shader's `layout(constant_id = i)`
    // constant (32 bits each: uint, int or bool as 0/1); shorter than the
    // shader's list leaves the rest at their defaults.
    ComputePipeline(Context& context, std::string name, std::span<const uint32_t> spirv,
                    std::vector<BindingKind> bindings, uint32_t push_constant_size,
                    std::span<const uint32_t> specialization = {});
    // Shorthand: `storage_buffers` storage buffers at bindings 0..n-1.
    ComputePipeline(Context& context, std::string name, std::span<const uint32_t> spirv,
                    uint32_t storage_buffers, uint32_t push_constant_size,
                    std::span<const uint32_t> specialization = {});
    ~ComputePipeline();
    ComputePipeline(ComputePipeline&& other) noexcept;
    ComputePipeline& operator=(ComputePipeline&& other) noexcept;
    ComputePipeline(const ComputePipeline&) = delete;
    ComputePipeline& operator=(const ComputePipeline&) = delete;

    VkPipeline handle() const { return m_pipeline; }
    VkPipelineLayout layout() const { return m_layout; }
    VkDescriptorSetLayout setLayout() const { return m_set_layout; }
    const std::vector<BindingKind>& bindings() const { return m_bindings; }
    uint32_t pushConstantSize() const { return m_push_constant_size; }
    const std::string& name() const { return m_name; }

    // Binds the pipeline and `set` (which must be made for this pipeline and have
    // every binding written; vktex::Error otherwise).
    void bind(VkCommandBuffer cmd, const DescriptorSet& set) const;
    // `size` must equal pushConstantSize() (vktex::Error otherwise).
    void push(VkCommandBuffer cmd, const void* data, uint32_t size) const;
    template <class T>
    void push(VkCommandBuffer cmd, const T& constants) const {
        push(cmd, &constants, static_cast<uint32_t>(sizeof(T)));
    }
    // vkCmdDispatch after checking the counts against maxComputeWorkGroupCount.
    void dispatch(VkCommandBuffer cmd, uint32_t groups_x, uint32_t groups_y = 1, uint32_t groups_z = 1) const;

private:
    void release();

    Context* m_context = nullptr;
    std::string m_name;
    std::vector<BindingKind> m_bindings;
    uint32_t m_push_constant_size = 0;
    VkDescriptorSetLayout m_set_layout = VK_NULL_HANDLE;
    VkPipelineLayout m_layout = VK_NULL_HANDLE;
    VkPipeline m_pipeline = VK_NULL_HANDLE;
};

}  // namespace vktex::vk
