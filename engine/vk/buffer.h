// A VkBuffer with its own memory. Move-only; destroying it frees both, so it
// must not be in use by pending GPU work then (submitAndWait guarantees that).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <vulkan/vulkan.h>

#include "vk/memory.h"

namespace vktex::vk {

class Context;

class Buffer {
public:
    Buffer() = default;
    // `size` in bytes, > 0 (throws vktex::Error otherwise). TRANSFER_SRC and
    // TRANSFER_DST are always added to `usage` so any buffer can be uploaded,
    // downloaded or filled. HostVisible buffers stay mapped for their lifetime.
    // `name` (may be null) labels the buffer in validation messages.
    Buffer(Context& context, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind,
           const char* name = nullptr);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    VkBuffer handle() const { return m_buffer; }
    VkDeviceSize size() const { return m_size; }
    MemoryKind kind() const { return m_kind; }
    bool valid() const { return m_buffer != VK_NULL_HANDLE; }
    // Unique per buffer made in this process (0: none). Tells a buffer apart
    // from a later one that happens to get the same handle (BufferViewCache).
    uint64_t id() const { return m_id; }

    // HostVisible only (throws vktex::Error otherwise): the persistent mapping of
    // all size() bytes.
    std::byte* mapped() const;
    // Makes host writes to [offset, offset+size) visible to the device / device
    // writes visible to the host. No-ops on coherent memory; on non-coherent
    // memory the range is widened to nonCoherentAtomSize as Vulkan requires.
    // Device writes additionally need deviceToHostBarrier() before the fence.
    void flush(VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE) const;
    void invalidate(VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE) const;

    // Throws vktex::Error unless [offset, offset+size) lies inside the buffer;
    // `what` names the operation in the message.
    void checkRange(VkDeviceSize offset, VkDeviceSize size, const char* what) const;

private:
    void release();
    VkMappedMemoryRange atomRange(VkDeviceSize offset, VkDeviceSize size) const;

    Context* m_context = nullptr;
    VkBuffer m_buffer = VK_NULL_HANDLE;
    VkDeviceMemory m_memory = VK_NULL_HANDLE;
    VkDeviceSize m_size = 0;
    VkDeviceSize m_allocation_size = 0;
    MemoryKind m_kind = MemoryKind::DeviceLocal;
    bool m_coherent = false;
    std::byte* m_mapped = nullptr;
    uint64_t m_id = 0;
};

}  // namespace vktex::vk
