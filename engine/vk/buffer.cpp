#include "vk/buffer.h"

#include <algorithm>
#include <atomic>
#include <utility>

#include "core/error.h"
#include "vk/check.h"
#include "vk/context.h"

namespace vktex::vk {
namespace {

std::atomic<uint64_t> g_next_buffer_id{1};

}  // namespace

Buffer::Buffer(Context& context, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind, const char* name)
    : m_context(&context), m_size(size), m_kind(kind), m_id(g_next_buffer_id.fetch_add(1)) {
    const char* label = name ? name : "buffer";
    if (size == 0) throw Error(cat("Vulkan ", label, ": expected a size > 0 bytes, got 0"));

    VkBufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    info.size = size;
    info.usage = usage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VKTEX_VK_CHECK(vkCreateBuffer(context.device(), &info, nullptr, &m_buffer));

    try {
        VkMemoryRequirements requirements{};
        vkGetBufferMemoryRequirements(context.device(), m_buffer, &requirements);
        const Allocation allocation =
            allocateMemory(context, requirements, kind, cat(label, " of ", size, " bytes").c_str());
        m_memory = allocation.memory;
        m_allocation_size = requirements.size;
        m_coherent = allocation.flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
        VKTEX_VK_CHECK(vkBindBufferMemory(context.device(), m_buffer, m_memory, 0));
        if (kind == MemoryKind::HostVisible) {
            void* pointer = nullptr;
            VKTEX_VK_CHECK(vkMapMemory(context.device(), m_memory, 0, VK_WHOLE_SIZE, 0, &pointer));
            m_mapped = static_cast<std::byte*>(pointer);
        }
    } catch (...) {
        release();
        throw;
    }
    if (name) context.setObjectName(VK_OBJECT_TYPE_BUFFER, reinterpret_cast<uint64_t>(m_buffer), name);
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
    if (!m_context) return;
    const VkDevice device = m_context->device();
    // Freeing mapped memory unmaps it implicitly.
    if (m_buffer) vkDestroyBuffer(device, m_buffer, nullptr);
    if (m_memory) vkFreeMemory(device, m_memory, nullptr);
    m_buffer = VK_NULL_HANDLE;
    m_memory = VK_NULL_HANDLE;
    m_mapped = nullptr;
}

Buffer::Buffer(Buffer&& other) noexcept
    : m_context(std::exchange(other.m_context, nullptr)),
      m_buffer(std::exchange(other.m_buffer, VK_NULL_HANDLE)),
      m_memory(std::exchange(other.m_memory, VK_NULL_HANDLE)),
      m_size(std::exchange(other.m_size, 0)),
      m_allocation_size(std::exchange(other.m_allocation_size, 0)),
      m_kind(other.m_kind),
      m_coherent(other.m_coherent),
      m_mapped(std::exchange(other.m_mapped, nullptr)),
      m_id(std::exchange(other.m_id, 0)) {}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
    if (this != &other) {
        release();
        m_context = std::exchange(other.m_context, nullptr);
        m_buffer = std::exchange(other.m_buffer, VK_NULL_HANDLE);
        m_memory = std::exchange(other.m_memory, VK_NULL_HANDLE);
        m_size = std::exchange(other.m_size, 0);
        m_allocation_size = std::exchange(other.m_allocation_size, 0);
        m_kind = other.m_kind;
        m_coherent = other.m_coherent;
        m_mapped = std::exchange(other.m_mapped, nullptr);
        m_id = std::exchange(other.m_id, 0);
    }
    return *this;
}

std::byte* Buffer::mapped() const {
    if (!m_mapped)
        throw Error(cat("Vulkan buffer of ", m_size, " bytes is ", memoryKindName(m_kind),
                        ", expected host-visible to map it"));
    return m_mapped;
}

void Buffer::checkRange(VkDeviceSize offset, VkDeviceSize size, const char* what) const {
    if (offset > m_size || size > m_size - offset)
        throw Error(cat(what, ": expected a range inside the ", m_size, "-byte buffer, got ", size,
                        " bytes at offset ", offset));
}

VkMappedMemoryRange Buffer::atomRange(VkDeviceSize offset, VkDeviceSize size) const {
    const VkDeviceSize atom = m_context->limits().nonCoherentAtomSize;
    VkMappedMemoryRange range{};
    range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
    range.memory = m_memory;
    range.offset = offset / atom * atom;
    if (size == VK_WHOLE_SIZE) {
        range.size = VK_WHOLE_SIZE;
    } else {
        const VkDeviceSize end = std::min(m_allocation_size, (offset + size + atom - 1) / atom * atom);
        // The end of the allocation is valid even when not atom-aligned; VK_WHOLE_SIZE says so.
        range.size = end == m_allocation_size ? VK_WHOLE_SIZE : end - range.offset;
    }
    return range;
}

void Buffer::flush(VkDeviceSize offset, VkDeviceSize size) const {
    mapped();
    if (m_coherent) return;
    const VkMappedMemoryRange range = atomRange(offset, size);
    VKTEX_VK_CHECK(vkFlushMappedMemoryRanges(m_context->device(), 1, &range));
}

void Buffer::invalidate(VkDeviceSize offset, VkDeviceSize size) const {
    mapped();
    if (m_coherent) return;
    const VkMappedMemoryRange range = atomRange(offset, size);
    VKTEX_VK_CHECK(vkInvalidateMappedMemoryRanges(m_context->device(), 1, &range));
}

}  // namespace vktex::vk
