#include "vk/pipeline.h"

#include <limits>
#include <utility>

#include "core/error.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/descriptor_set.h"

namespace vktex::vk {
namespace {

constexpr uint32_t kSpirvMagic = 0x07230203;
constexpr std::size_t kSpirvHeaderWords = 5;  // magic, version, generator, bound, schema

}  // namespace

VkDescriptorType descriptorType(BindingKind kind) {
    switch (kind) {
        case BindingKind::StorageBuffer: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        case BindingKind::StorageImage: return VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
        case BindingKind::CombinedImageSampler: return VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        case BindingKind::UniformBuffer: return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
        case BindingKind::UniformTexelBuffer: return VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    }
    return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

const char* bindingKindName(BindingKind kind) {
    switch (kind) {
        case BindingKind::StorageBuffer: return "storage buffer";
        case BindingKind::StorageImage: return "storage image";
        case BindingKind::CombinedImageSampler: return "combined image sampler";
        case BindingKind::UniformBuffer: return "uniform buffer";
        case BindingKind::UniformTexelBuffer: return "uniform texel buffer";
    }
    return "?";
}

uint32_t groupCount(uint64_t items, uint32_t group_size) {
    if (group_size == 0) throw Error("groupCount: expected a workgroup size > 0, got 0");
    const uint64_t groups = items / group_size + (items % group_size != 0);
    if (groups > std::numeric_limits<uint32_t>::max())
        throw Error(cat("groupCount: ", items, " items in groups of ", group_size,
                        " need more workgroups than one dispatch dimension holds"));
    return static_cast<uint32_t>(groups);
}

ComputePipeline::ComputePipeline(Context& context, std::string name, std::span<const uint32_t> spirv,
                                 uint32_t storage_buffers, uint32_t push_constant_size,
                                 std::span<const uint32_t> specialization)
    : ComputePipeline(context, std::move(name), spirv,
                      std::vector<BindingKind>(storage_buffers, BindingKind::StorageBuffer), push_constant_size,
                      specialization) {}

ComputePipeline::ComputePipeline(Context& context, std::string name, std::span<const uint32_t> spirv,
                                 std::vector<BindingKind> bindings, uint32_t push_constant_size,
                                 std::span<const uint32_t> specialization)
    : m_context(&context),
      m_name(std::move(name)),
      m_bindings(std::move(bindings)),
      m_push_constant_size(push_constant_size) {
    if (spirv.size() < kSpirvHeaderWords || spirv[0] != kSpirvMagic)
        throw Error(cat("compute pipeline '", m_name, "': expected a SPIR-V module (magic 0x07230203), got ",
                        spirv.size(), " words", spirv.empty() ? "" : cat(" starting 0x", std::hex, spirv[0])));
    const uint32_t max_push = context.limits().maxPushConstantsSize;
    if (push_constant_size % 4 != 0 || push_constant_size > max_push)
        throw Error(cat("compute pipeline '", m_name, "': expected a push-constant size that is a multiple of 4 "
                        "and at most ", max_push, " bytes, got ", push_constant_size));
    const VkDevice device = context.device();

    VkShaderModuleCreateInfo module_info{};
    module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    module_info.codeSize = spirv.size_bytes();
    module_info.pCode = spirv.data();
    VkShaderModule module = VK_NULL_HANDLE;
    VKTEX_VK_CHECK(vkCreateShaderModule(device, &module_info, nullptr, &module));

    try {
        std::vector<VkDescriptorSetLayoutBinding> layout_bindings(m_bindings.size());
        for (uint32_t i = 0; i < layout_bindings.size(); ++i) {
            layout_bindings[i].binding = i;
            layout_bindings[i].descriptorType = descriptorType(m_bindings[i]);
            layout_bindings[i].descriptorCount = 1;
            layout_bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
        }
        VkDescriptorSetLayoutCreateInfo set_info{};
        set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
        set_info.bindingCount = static_cast<uint32_t>(layout_bindings.size());
        set_info.pBindings = layout_bindings.data();
        VKTEX_VK_CHECK(vkCreateDescriptorSetLayout(device, &set_info, nullptr, &m_set_layout));

        const VkPushConstantRange push_range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_size};
        VkPipelineLayoutCreateInfo layout_info{};
        layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
        layout_info.setLayoutCount = 1;
        layout_info.pSetLayouts = &m_set_layout;
        layout_info.pushConstantRangeCount = push_constant_size > 0 ? 1 : 0;
        layout_info.pPushConstantRanges = &push_range;
        VKTEX_VK_CHECK(vkCreatePipelineLayout(device, &layout_info, nullptr, &m_layout));

        VkComputePipelineCreateInfo info{};
        info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
        info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
        info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
        info.stage.module = module;
        info.stage.pName = "main";
        std::vector<VkSpecializationMapEntry> entries(specialization.size());
        for (uint32_t i = 0; i < entries.size(); ++i)
            entries[i] = VkSpecializationMapEntry{i, i * uint32_t{sizeof(uint32_t)}, sizeof(uint32_t)};
        VkSpecializationInfo specialization_info{};
        specialization_info.mapEntryCount = static_cast<uint32_t>(entries.size());
        specialization_info.pMapEntries = entries.data();
        specialization_info.dataSize = specialization.size_bytes();
        specialization_info.pData = specialization.data();
        if (!specialization.empty()) info.stage.pSpecializationInfo = &specialization_info;
        info.layout = m_layout;
        VKTEX_VK_CHECK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &m_pipeline));
    } catch (...) {
        vkDestroyShaderModule(device, module, nullptr);
        release();
        throw;
    }
    // The pipeline keeps what it needs; the module can go.
    vkDestroyShaderModule(device, module, nullptr);
    context.setObjectName(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(m_pipeline), m_name.c_str());
}

ComputePipeline::~ComputePipeline() { release(); }

void ComputePipeline::release() {
    if (!m_context) return;
    const VkDevice device = m_context->device();
    if (m_pipeline) vkDestroyPipeline(device, m_pipeline, nullptr);
    if (m_layout) vkDestroyPipelineLayout(device, m_layout, nullptr);
    if (m_set_layout) vkDestroyDescriptorSetLayout(device, m_set_layout, nullptr);
    m_pipeline = VK_NULL_HANDLE;
    m_layout = VK_NULL_HANDLE;
    m_set_layout = VK_NULL_HANDLE;
}

ComputePipeline::ComputePipeline(ComputePipeline&& other) noexcept
    : m_context(std::exchange(other.m_context, nullptr)),
      m_name(std::move(other.m_name)),
      m_bindings(std::move(other.m_bindings)),
      m_push_constant_size(std::exchange(other.m_push_constant_size, 0)),
      m_set_layout(std::exchange(other.m_set_layout, VK_NULL_HANDLE)),
      m_layout(std::exchange(other.m_layout, VK_NULL_HANDLE)),
      m_pipeline(std::exchange(other.m_pipeline, VK_NULL_HANDLE)) {}

ComputePipeline& ComputePipeline::operator=(ComputePipeline&& other) noexcept {
    if (this != &other) {
        release();
        m_context = std::exchange(other.m_context, nullptr);
        m_name = std::move(other.m_name);
        m_bindings = std::move(other.m_bindings);
        m_push_constant_size = std::exchange(other.m_push_constant_size, 0);
        m_set_layout = std::exchange(other.m_set_layout, VK_NULL_HANDLE);
        m_layout = std::exchange(other.m_layout, VK_NULL_HANDLE);
        m_pipeline = std::exchange(other.m_pipeline, VK_NULL_HANDLE);
    }
    return *this;
}

void ComputePipeline::bind(VkCommandBuffer cmd, const DescriptorSet& set) const {
    if (set.setLayout() != m_set_layout)
        throw Error(cat("compute pipeline '", m_name, "': the descriptor set was made for pipeline '",
                        set.pipelineName(), "'"));
    const std::vector<std::string> unbound = set.unboundBindings();
    if (!unbound.empty()) {
        std::string list;
        for (const std::string& u : unbound) list += (list.empty() ? "" : ", ") + u;
        throw Error(cat("compute pipeline '", m_name, "': descriptor set has unbound ", list));
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, m_pipeline);
    const VkDescriptorSet handle = set.handle();
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, m_layout, 0, 1, &handle, 0, nullptr);
}

void ComputePipeline::push(VkCommandBuffer cmd, const void* data, uint32_t size) const {
    if (size != m_push_constant_size)
        throw Error(cat("compute pipeline '", m_name, "': expected ", m_push_constant_size,
                        " bytes of push constants, got ", size));
    if (size > 0) vkCmdPushConstants(cmd, m_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, size, data);
}

void ComputePipeline::dispatch(VkCommandBuffer cmd, uint32_t groups_x, uint32_t groups_y, uint32_t groups_z) const {
    const uint32_t groups[3] = {groups_x, groups_y, groups_z};
    for (int i = 0; i < 3; ++i) {
        const uint32_t max = m_context->limits().maxComputeWorkGroupCount[i];
        if (groups[i] > max)
            throw Error(cat("compute pipeline '", m_name, "': dispatch of ", groups_x, "x", groups_y, "x",
                            groups_z, " workgroups exceeds this device's maximum of ", max, " in dimension ",
                            "xyz"[i]));
    }
    if (groups_x == 0 || groups_y == 0 || groups_z == 0) return;  // nothing to do; Vulkan allows it too
    vkCmdDispatch(cmd, groups_x, groups_y, groups_z);
}

}  // namespace vktex::vk
