#include "vk/descriptor_set.h"

#include <algorithm>
#include <map>
#include <utility>

#include "core/error.h"
#include "vk/buffer.h"
#include "vk/buffer_view.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/image.h"
#include "vk/sampler.h"

namespace vktex::vk {
DescriptorSet::DescriptorSet(Context& context, const ComputePipeline& pipeline)
    : m_context(&context),
      m_pipeline_name(pipeline.name()),
      m_bindings(pipeline.bindings()),
      m_bound(pipeline.bindings().size(), false),
      m_set_layout(pipeline.setLayout()) {
    // A pool sized for exactly this set; a pool needs at least one size entry.
    std::map<VkDescriptorType, uint32_t> counts;
    for (BindingKind kind : m_bindings) ++counts[descriptorType(kind)];
    std::vector<VkDescriptorPoolSize> sizes;
    for (const auto& [type, count] : counts) sizes.push_back({type, count});
    if (sizes.empty()) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1});

    VkDescriptorPoolCreateInfo pool_info{};
    pool_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
    pool_info.maxSets = 1;
    pool_info.poolSizeCount = static_cast<uint32_t>(sizes.size());
    pool_info.pPoolSizes = sizes.data();
    VKTEX_VK_CHECK(vkCreateDescriptorPool(context.device(), &pool_info, nullptr, &m_pool));

    VkDescriptorSetAllocateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    info.descriptorPool = m_pool;
    info.descriptorSetCount = 1;
    info.pSetLayouts = &m_set_layout;
    try {
        VKTEX_VK_CHECK(vkAllocateDescriptorSets(context.device(), &info, &m_set));
    } catch (...) {
        release();
        throw;
    }
}

DescriptorSet::~DescriptorSet() { release(); }

void DescriptorSet::release() {
    if (m_pool) vkDestroyDescriptorPool(m_context->device(), m_pool, nullptr);
    m_pool = VK_NULL_HANDLE;
    m_set = VK_NULL_HANDLE;
}

DescriptorSet::DescriptorSet(DescriptorSet&& other) noexcept
    : m_context(std::exchange(other.m_context, nullptr)),
      m_pipeline_name(std::move(other.m_pipeline_name)),
      m_bindings(std::move(other.m_bindings)),
      m_bound(std::move(other.m_bound)),
      m_set_layout(std::exchange(other.m_set_layout, VK_NULL_HANDLE)),
      m_pool(std::exchange(other.m_pool, VK_NULL_HANDLE)),
      m_set(std::exchange(other.m_set, VK_NULL_HANDLE)) {}

DescriptorSet& DescriptorSet::operator=(DescriptorSet&& other) noexcept {
    if (this != &other) {
        release();
        m_context = std::exchange(other.m_context, nullptr);
        m_pipeline_name = std::move(other.m_pipeline_name);
        m_bindings = std::move(other.m_bindings);
        m_bound = std::move(other.m_bound);
        m_set_layout = std::exchange(other.m_set_layout, VK_NULL_HANDLE);
        m_pool = std::exchange(other.m_pool, VK_NULL_HANDLE);
        m_set = std::exchange(other.m_set, VK_NULL_HANDLE);
    }
    return *this;
}

void DescriptorSet::check(uint32_t binding, BindingKind kind) const {
    if (binding >= m_bindings.size())
        throw Error(cat("descriptor set of pipeline '", m_pipeline_name, "': expected a binding below ",
                        m_bindings.size(), ", got ", binding));
    if (m_bindings[binding] != kind)
        throw Error(cat("descriptor set of pipeline '", m_pipeline_name, "': binding ", binding, " is a ",
                        bindingKindName(m_bindings[binding]), ", not a ", bindingKindName(kind)));
}

void DescriptorSet::write(uint32_t binding, VkDescriptorType type, const VkDescriptorBufferInfo* buffer,
                          const VkDescriptorImageInfo* image, const VkBufferView* texel_view) {
    VkWriteDescriptorSet write{};
    write.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    write.dstSet = m_set;
    write.dstBinding = binding;
    write.descriptorCount = 1;
    write.descriptorType = type;
    write.pBufferInfo = buffer;
    write.pImageInfo = image;
    write.pTexelBufferView = texel_view;
    vkUpdateDescriptorSets(m_context->device(), 1, &write, 0, nullptr);
    m_bound[binding] = true;
}

void DescriptorSet::bindBuffer(uint32_t binding, const Buffer& buffer, VkDeviceSize offset, VkDeviceSize range) {
    check(binding, BindingKind::StorageBuffer);
    buffer.checkRange(offset, range == VK_WHOLE_SIZE ? buffer.size() - std::min(offset, buffer.size()) : range,
                      cat("binding ", binding, " of pipeline '", m_pipeline_name, "'").c_str());
    const VkDescriptorBufferInfo info{buffer.handle(), offset, range};
    write(binding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &info, nullptr);
}

void DescriptorSet::bindUniformBuffer(uint32_t binding, const Buffer& buffer) {
    check(binding, BindingKind::UniformBuffer);
    const VkDeviceSize limit = m_context->limits().maxUniformBufferRange;
    if (buffer.size() > limit)
        throw Error(cat("descriptor set of pipeline '", m_pipeline_name, "': binding ", binding, ": a uniform buffer of ",
                        buffer.size(), " bytes, more than this device's maxUniformBufferRange of ", limit));
    const VkDescriptorBufferInfo info{buffer.handle(), 0, VK_WHOLE_SIZE};
    write(binding, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, &info, nullptr);
}

void DescriptorSet::bindTexelBuffer(uint32_t binding, const BufferView& view) {
    check(binding, BindingKind::UniformTexelBuffer);
    if (!view.valid())
        throw Error(cat("descriptor set of pipeline '", m_pipeline_name, "': binding ", binding,
                        ": expected a buffer view, got an empty one"));
    const VkBufferView handle = view.handle();
    write(binding, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, nullptr, nullptr, &handle);
}

void DescriptorSet::bindStorageImage(uint32_t binding, const Image& image) {
    check(binding, BindingKind::StorageImage);
    const VkDescriptorImageInfo info{VK_NULL_HANDLE, image.view(), VK_IMAGE_LAYOUT_GENERAL};
    write(binding, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, nullptr, &info);
}

void DescriptorSet::bindSampledImage(uint32_t binding, const Image& image, const Sampler& sampler) {
    check(binding, BindingKind::CombinedImageSampler);
    const VkDescriptorImageInfo info{sampler.handle(), image.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    write(binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &info);
}

std::vector<std::string> DescriptorSet::unboundBindings() const {
    std::vector<std::string> unbound;
    for (uint32_t i = 0; i < m_bindings.size(); ++i)
        if (!m_bound[i]) unbound.push_back(cat("binding ", i, " (", bindingKindName(m_bindings[i]), ")"));
    return unbound;
}

}  // namespace vktex::vk
