#include "vk/buffer_view.h"

#include <utility>

#include "core/error.h"
#include "vk/buffer.h"
#include "vk/check.h"
#include "vk/context.h"

namespace vktex::vk {
namespace {

bool readsAsTexelBuffer(const Context& context, VkFormat format) {
    VkFormatProperties properties{};
    vkGetPhysicalDeviceFormatProperties(context.physicalDevice(), format, &properties);
    return (properties.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT) != 0;
}

// Bytes per texel of the formats the engine reads; 0 for any other.
uint32_t texelBytes(VkFormat format) {
    switch (format) {
        case VK_FORMAT_R32_UINT:
        case VK_FORMAT_R32_SFLOAT: return 4;
        case VK_FORMAT_R32G32_UINT: return 8;
        case VK_FORMAT_R32G32B32A32_UINT:
        case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
        default: return 0;
    }
}

}  // namespace

BufferView::BufferView(Context& context, const Buffer& buffer, VkFormat format, VkDeviceSize offset,
                       VkDeviceSize range, const char* name)
    : m_context(&context) {
    const uint32_t texel = texelBytes(format);
    if (texel == 0)
        throw Error(cat("texel buffer '", name, "': format ", static_cast<int>(format), " is not one the engine reads"));
    if (!readsAsTexelBuffer(context, format))
        throw Error(cat("texel buffer '", name, "': this device cannot read format ", static_cast<int>(format),
                        " as a uniform texel buffer"));
    if (range == 0 || range % texel != 0)
        throw Error(cat("texel buffer '", name, "': expected a range of whole ", texel, "-byte texels, got ", range,
                        " bytes"));
    const VkDeviceSize limit = context.limits().maxTexelBufferElements;
    if (range / texel > limit)
        throw Error(cat("texel buffer '", name, "': ", range / texel, " texels, more than this device's ",
                        "maxTexelBufferElements of ", limit));
    const VkDeviceSize alignment = context.limits().minTexelBufferOffsetAlignment;
    if (alignment != 0 && offset % alignment != 0)
        throw Error(cat("texel buffer '", name, "': offset ", offset, " is not a multiple of this device's ",
                        "minTexelBufferOffsetAlignment of ", alignment));
    buffer.checkRange(offset, range, cat("texel buffer '", name, "'").c_str());

    VkBufferViewCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO;
    info.buffer = buffer.handle();
    info.format = format;
    info.offset = offset;
    info.range = range;
    VKTEX_VK_CHECK(vkCreateBufferView(context.device(), &info, nullptr, &m_view));
    context.setObjectName(VK_OBJECT_TYPE_BUFFER_VIEW, reinterpret_cast<uint64_t>(m_view), name);
}

BufferView::~BufferView() {
    if (m_view) vkDestroyBufferView(m_context->device(), m_view, nullptr);
}

BufferView::BufferView(BufferView&& other) noexcept
    : m_context(std::exchange(other.m_context, nullptr)), m_view(std::exchange(other.m_view, VK_NULL_HANDLE)) {}

BufferView& BufferView::operator=(BufferView&& other) noexcept {
    if (this != &other) {
        BufferView old(std::move(*this));
        m_context = std::exchange(other.m_context, nullptr);
        m_view = std::exchange(other.m_view, VK_NULL_HANDLE);
    }
    return *this;
}

const BufferView& BufferViewCache::view(Context& context, const Buffer& buffer, VkFormat format, VkDeviceSize range,
                                        const char* name) {
    if (!m_view.valid() || m_buffer_id != buffer.id() || m_format != format || m_range != range) {
        m_view = BufferView();  // the old view goes first: it may name a buffer already destroyed
        m_view = BufferView(context, buffer, format, 0, range, name);
        m_buffer_id = buffer.id();
        m_format = format;
        m_range = range;
    }
    return m_view;
}

}  // namespace vktex::vk
