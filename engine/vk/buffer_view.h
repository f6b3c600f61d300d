// A VkBufferView: a buffer range read as a uniform texel buffer (GLSL
// `usamplerBuffer`, texelFetch). Move-only. It must not be used (bound or
// dispatched with) once its Buffer is destroyed, and the Buffer must have been
// made with UNIFORM_TEXEL_BUFFER usage.
//
// Why: on lavapipe a storage-buffer load at per-lane addresses is a loop over
// the SIMD lanes with a branch and a bounds test per component (Mesa gallivm,
// emit_load_mem); a texel fetch is one gather. The hot read-only arrays
// (visibility keys, photos, per-face tables, work lists) are read through
// views; docs/bench-texture.md has the figures.
#pragma once

#include <cstdint>

#include <vulkan/vulkan.h>

namespace vktex::vk {

class Buffer;
class Context;

class BufferView {
public:
    BufferView() = default;
    // [offset, offset + range) of `buffer` as texels of `format`. Throws
    // vktex::Error naming `name` when the device cannot read `format` as a
    // uniform texel buffer, the range holds more than maxTexelBufferElements
    // texels or is not a whole number of them, the offset breaks
    // minTexelBufferOffsetAlignment, or the range leaves the buffer.
    BufferView(Context& context, const Buffer& buffer, VkFormat format, VkDeviceSize offset, VkDeviceSize range,
               const char* name);
    ~BufferView();
    BufferView(BufferView&& other) noexcept;
    BufferView& operator=(BufferView&& other) noexcept;
    BufferView(const BufferView&) = delete;
    BufferView& operator=(const BufferView&) = delete;

    VkBufferView handle() const { return m_view; }
    bool valid() const { return m_view != VK_NULL_HANDLE; }

private:
    Context* m_context = nullptr;
    VkBufferView m_view = VK_NULL_HANDLE;
};

// The view of whichever buffer range was asked for last, made again only when
// the buffer (by Buffer::id, not handle) or the range changes: the bands of a
// photo, and photos of one size, reuse one view. A view made here must not be
// in use by pending GPU work when the next call replaces it.
class BufferViewCache {
public:
    const BufferView& view(Context& context, const Buffer& buffer, VkFormat format, VkDeviceSize range,
                           const char* name);

private:
    BufferView m_view;
    uint64_t m_buffer_id = 0;
    VkFormat m_format = VK_FORMAT_UNDEFINED;
    VkDeviceSize m_range = 0;
};

}  // namespace vktex::vk
