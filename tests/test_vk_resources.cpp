// The resource classes on good and bad input: partial and host-visible
// transfers, memory-type choice, move semantics, and the specific errors for
// misuse (sizes, ranges, formats, bindings, push constants, timer scopes).
#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "spv/roundtrip_spv.h"
#include "shared.h"
#include "support/vk_test.h"
#include "vk/buffer.h"
#include "vk/buffer_view.h"
#include "vk/commands.h"
#include "vk/descriptor_set.h"
#include "vk/image.h"
#include "vk/memory.h"
#include "vk/pipeline.h"
#include "vk/sampler.h"
#include "vk/timer.h"
#include "vk/transfer.h"

namespace vktex::vk {
namespace {

template <class F>
std::string errorOf(F f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a vktex::Error";
    return {};
}

#define EXPECT_ERROR_CONTAINS(statement, fragment)                                 \
    do {                                                                          \
        const std::string vktex_message_ = errorOf([&] { statement; });           \
        EXPECT_NE(vktex_message_.find(fragment), std::string::npos) << vktex_message_; \
    } while (false)

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;

std::vector<BindingKind> roundTripBindings() {
    using enum BindingKind;
    return {StorageBuffer, StorageBuffer, UniformTexelBuffer, StorageBuffer, CombinedImageSampler, StorageImage};
}

TEST(MemoryType, PrefersExtraFlagsInOrderAndHonoursTypeBits) {
    VkPhysicalDeviceMemoryProperties props{};
    props.memoryTypeCount = 4;
    props.memoryTypes[0].propertyFlags = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    props.memoryTypes[1].propertyFlags = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    props.memoryTypes[2].propertyFlags = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
    props.memoryTypes[3].propertyFlags = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT |
                                         VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    const VkMemoryPropertyFlags visible = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
    const VkMemoryPropertyFlags cached = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
    const VkMemoryPropertyFlags coherent = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    EXPECT_EQ(findMemoryType(props, 0xF, visible, {cached | coherent, cached}), 3u);
    EXPECT_EQ(findMemoryType(props, 0x7, visible, {cached | coherent, cached}), 2u);
    EXPECT_EQ(findMemoryType(props, 0x3, visible, {cached | coherent, cached}), 1u);
    EXPECT_EQ(findMemoryType(props, 0x1, visible, {cached}), std::nullopt);
    EXPECT_EQ(findMemoryType(props, 0xF, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, {}), 0u);
}

TEST(GroupCount, RoundsUpAndRejectsZeroSize) {
    EXPECT_EQ(groupCount(0, 64), 0u);
    EXPECT_EQ(groupCount(1, 64), 1u);
    EXPECT_EQ(groupCount(64, 64), 1u);
    EXPECT_EQ(groupCount(65, 64), 2u);
    EXPECT_ERROR_CONTAINS(groupCount(10, 0), "expected a workgroup size > 0");
    EXPECT_ERROR_CONTAINS(groupCount(uint64_t{1} << 40, 1), "need more workgroups");
}

class Resources : public test::VulkanTest {};

TEST_F(Resources, BufferRejectsZeroSizeAndMappingDeviceLocal) {
    EXPECT_ERROR_CONTAINS(Buffer(ctx(), 0, kStorage, MemoryKind::DeviceLocal, "depth"),
                          "Vulkan depth: expected a size > 0 bytes, got 0");
    const Buffer device(ctx(), 16, kStorage, MemoryKind::DeviceLocal);
    EXPECT_ERROR_CONTAINS(device.mapped(), "is device-local, expected host-visible");
    const Buffer host(ctx(), 16, kStorage, MemoryKind::HostVisible);
    EXPECT_NE(host.mapped(), nullptr);
}

TEST_F(Resources, PartialUploadAndDownloadAtOffsetsBothMemoryKinds) {
    for (const MemoryKind kind : {MemoryKind::DeviceLocal, MemoryKind::HostVisible}) {
        SCOPED_TRACE(memoryKindName(kind));
        Buffer buffer(ctx(), 64 * sizeof(uint32_t), kStorage, kind);
        fill(ctx(), buffer, 0xABCDEF01u);
        std::vector<uint32_t> middle(10);
        std::iota(middle.begin(), middle.end(), 100u);
        uploadSpan<uint32_t>(ctx(), buffer, middle, 20 * sizeof(uint32_t));
        fill(ctx(), buffer, 7u, 40 * sizeof(uint32_t), 4 * sizeof(uint32_t));
        const std::vector<uint32_t> all = downloadVector<uint32_t>(ctx(), buffer, 64);
        for (uint32_t i = 0; i < 64; ++i) {
            const uint32_t expected = i >= 20 && i < 30 ? 100 + (i - 20) : i >= 40 && i < 44 ? 7u : 0xABCDEF01u;
            ASSERT_EQ(all[i], expected) << "element " << i;
        }
        const std::vector<uint32_t> part = downloadVector<uint32_t>(ctx(), buffer, 3, 21 * sizeof(uint32_t));
        EXPECT_EQ(part, (std::vector<uint32_t>{101, 102, 103}));
        ctx().submitAndWait([&](VkCommandBuffer cmd) { recordFill(cmd, buffer, 5u); });
        EXPECT_EQ(downloadVector<uint32_t>(ctx(), buffer, 64), std::vector<uint32_t>(64, 5u));
    }
}

TEST_F(Resources, TransfersRejectOutOfRangeAndMisalignedRequests) {
    Buffer buffer(ctx(), 64, kStorage, MemoryKind::DeviceLocal);
    std::vector<uint8_t> data(64);
    EXPECT_ERROR_CONTAINS(upload(ctx(), buffer, data.data(), 64, 1),
                          "upload to Vulkan buffer: expected a range inside the 64-byte buffer, got 64 bytes at "
                          "offset 1");
    EXPECT_ERROR_CONTAINS(download(ctx(), buffer, data.data(), 8, 60), "got 8 bytes at offset 60");
    EXPECT_ERROR_CONTAINS(fill(ctx(), buffer, 0, 2, 4), "expected offset and size to be multiples of 4");
    EXPECT_ERROR_CONTAINS(fill(ctx(), buffer, 0, 0, 68), "got 68 bytes at offset 0");
}

TEST_F(Resources, MovedFromBufferIsEmptyAndMovedToOwnsIt) {
    Buffer a(ctx(), 32, kStorage, MemoryKind::HostVisible);
    const VkBuffer handle = a.handle();
    const uint64_t id = a.id();
    EXPECT_NE(id, 0u);
    Buffer b(std::move(a));
    EXPECT_FALSE(a.valid());
    EXPECT_EQ(a.id(), 0u);
    EXPECT_EQ(b.handle(), handle);
    Buffer c(ctx(), 8, kStorage, MemoryKind::DeviceLocal);
    EXPECT_NE(c.id(), id);  // ids are unique even where a handle is reused
    c = std::move(b);  // destroys c's old buffer
    EXPECT_EQ(c.handle(), handle);
    EXPECT_EQ(c.id(), id);
    EXPECT_EQ(c.size(), 32u);
    // Validation (TearDown) reports any double destroy or leak.
}

TEST_F(Resources, ImageRejectsBadSizesFormatsAndUnwrittenDownload) {
    EXPECT_ERROR_CONTAINS(Image(ctx(), 0, 4, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_SAMPLED_BIT, "atlas"),
                          "Vulkan atlas: expected width and height in 1..");
    const uint32_t too_big = ctx().limits().maxImageDimension2D + 1;
    EXPECT_ERROR_CONTAINS(Image(ctx(), too_big, 4, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_SAMPLED_BIT),
                          cat("got ", too_big, "x4"));
    // A format this device cannot use as a storage image (the candidates are
    // ones implementations rarely or never support for storage).
    bool tested_format = false;
    for (const VkFormat format : {VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_D16_UNORM}) {
        VkFormatProperties props{};
        vkGetPhysicalDeviceFormatProperties(ctx().physicalDevice(), format, &props);
        if (props.optimalTilingFeatures & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT) continue;
        EXPECT_ERROR_CONTAINS(Image(ctx(), 4, 4, format, VK_IMAGE_USAGE_STORAGE_BIT, "storage"),
                              cat("Vulkan storage: format ", static_cast<int>(format), " does not support usage"));
        tested_format = true;
        break;
    }
    EXPECT_TRUE(tested_format) << "every candidate format supports storage on this device";
    Image image(ctx(), 5, 3, VK_FORMAT_R16G16B16A16_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT);
    EXPECT_EQ(image.byteSize(), 5u * 3u * 8u);
    std::vector<uint8_t> data(image.byteSize());
    EXPECT_ERROR_CONTAINS(downloadImage(ctx(), image, data.data(), data.size()), "was never written");
    EXPECT_ERROR_CONTAINS(uploadImage(ctx(), image, data.data(), data.size() - 1,
                                      VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL),
                          "expected 120 bytes for a 5x3 image of 8-byte texels, got 119");
    EXPECT_ERROR_CONTAINS(formatTexelSize(VK_FORMAT_BC1_RGB_UNORM_BLOCK), "is not one of the uncompressed");
}

TEST_F(Resources, PipelineRejectsBadSpirvAndPushConstantSize) {
    const std::vector<uint32_t> garbage = {1, 2, 3, 4, 5, 6};
    EXPECT_ERROR_CONTAINS(ComputePipeline(ctx(), "bad", garbage, 1, 0),
                          "compute pipeline 'bad': expected a SPIR-V module (magic 0x07230203), got 6 words "
                          "starting 0x1");
    EXPECT_ERROR_CONTAINS(ComputePipeline(ctx(), "odd", roundtrip_spv, roundTripBindings(), 6),
                          "compute pipeline 'odd': expected a push-constant size that is a multiple of 4");
    const ComputePipeline pipeline(ctx(), "roundtrip", roundtrip_spv, roundTripBindings(),
                                   sizeof(shader::RoundTripPush));
    EXPECT_EQ(pipeline.pushConstantSize(), 32u);
    const uint32_t wrong = 0;
    EXPECT_ERROR_CONTAINS(ctx().submitAndWait([&](VkCommandBuffer cmd) { pipeline.push(cmd, wrong); }),
                          "compute pipeline 'roundtrip': expected 32 bytes of push constants, got 4");
}

TEST_F(Resources, DescriptorSetChecksBindingsAndCompleteness) {
    const ComputePipeline pipeline(ctx(), "roundtrip", roundtrip_spv, roundTripBindings(),
                                   sizeof(shader::RoundTripPush));
    const ComputePipeline other(ctx(), "other", roundtrip_spv, roundTripBindings(), sizeof(shader::RoundTripPush));
    DescriptorSet set(ctx(), pipeline);
    const Buffer buffer(ctx(), 64, kStorage, MemoryKind::DeviceLocal);
    const Image image(ctx(), 2, 2, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_STORAGE_BIT);
    const Sampler sampler(ctx(), VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);

    EXPECT_ERROR_CONTAINS(set.bindBuffer(6, buffer), "pipeline 'roundtrip': expected a binding below 6, got 6");
    EXPECT_ERROR_CONTAINS(set.bindBuffer(5, buffer), "binding 5 is a storage image, not a storage buffer");
    EXPECT_ERROR_CONTAINS(set.bindStorageImage(4, image), "binding 4 is a combined image sampler, not a storage image");
    EXPECT_ERROR_CONTAINS(set.bindSampledImage(0, image, sampler), "binding 0 is a storage buffer");
    EXPECT_ERROR_CONTAINS(set.bindUniformBuffer(1, buffer), "binding 1 is a storage buffer, not a uniform buffer");
    EXPECT_ERROR_CONTAINS(set.bindBuffer(0, buffer, 32, 64), "got 64 bytes at offset 32");
    EXPECT_ERROR_CONTAINS(set.bindBuffer(2, buffer), "binding 2 is a uniform texel buffer, not a storage buffer");
    const Buffer texels(ctx(), 64, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, MemoryKind::DeviceLocal);
    const BufferView view(ctx(), texels, VK_FORMAT_R32G32_UINT, 0, 64, "keys");
    EXPECT_ERROR_CONTAINS(set.bindTexelBuffer(3, view), "binding 3 is a storage buffer, not a uniform texel buffer");
    EXPECT_ERROR_CONTAINS(set.bindTexelBuffer(2, BufferView()), "binding 2: expected a buffer view, got an empty one");

    set.bindBuffer(0, buffer);
    set.bindBuffer(1, buffer, 16, 32);
    EXPECT_EQ(set.unboundBindings(),
              (std::vector<std::string>{"binding 2 (uniform texel buffer)", "binding 3 (storage buffer)",
                                        "binding 4 (combined image sampler)", "binding 5 (storage image)"}));
    EXPECT_ERROR_CONTAINS(ctx().submitAndWait([&](VkCommandBuffer cmd) { pipeline.bind(cmd, set); }),
                          "descriptor set has unbound binding 2 (uniform texel buffer), binding 3");
    set.bindTexelBuffer(2, view);
    EXPECT_EQ(set.unboundBindings().front(), "binding 3 (storage buffer)");
    EXPECT_ERROR_CONTAINS(ctx().submitAndWait([&](VkCommandBuffer cmd) { other.bind(cmd, set); }),
                          "compute pipeline 'other': the descriptor set was made for pipeline 'roundtrip'");
}

TEST_F(Resources, BufferViewRejectsRangesFormatsAndOffsetsItCannotRead) {
    const Buffer buffer(ctx(), 256, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, MemoryKind::DeviceLocal);
    EXPECT_ERROR_CONTAINS(BufferView(ctx(), buffer, VK_FORMAT_R16_UNORM, 0, 64, "photo"),
                          "texel buffer 'photo': format 70 is not one the engine reads");
    EXPECT_ERROR_CONTAINS(BufferView(ctx(), buffer, VK_FORMAT_R32G32_UINT, 0, 60, "keys"),
                          "texel buffer 'keys': expected a range of whole 8-byte texels, got 60 bytes");
    EXPECT_ERROR_CONTAINS(BufferView(ctx(), buffer, VK_FORMAT_R32_UINT, 0, 0, "keys"),
                          "expected a range of whole 4-byte texels, got 0 bytes");
    EXPECT_ERROR_CONTAINS(BufferView(ctx(), buffer, VK_FORMAT_R32_UINT, 0, 512, "keys"),
                          "texel buffer 'keys': expected a range inside the 256-byte buffer, got 512 bytes at offset 0");
    const VkDeviceSize alignment = ctx().limits().minTexelBufferOffsetAlignment;
    if (alignment > 4)
        EXPECT_ERROR_CONTAINS(BufferView(ctx(), buffer, VK_FORMAT_R32_UINT, 4, 64, "keys"),
                              cat("offset 4 is not a multiple of this device's minTexelBufferOffsetAlignment of ",
                                  alignment));
    BufferView moved(ctx(), buffer, VK_FORMAT_R32_UINT, 0, 256, "keys");
    EXPECT_TRUE(moved.valid());
    const BufferView to(std::move(moved));
    EXPECT_FALSE(moved.valid());  // NOLINT(bugprone-use-after-move): moved-from state is specified
    EXPECT_TRUE(to.valid());
}

TEST_F(Resources, TimerScopesMustNestAndBeClosed) {
    GpuTimer timer(ctx(), 2);
    if (!timer.available()) GTEST_SKIP() << "queue family has no timestamps";
    EXPECT_ERROR_CONTAINS(ctx().submitAndWait([&](VkCommandBuffer cmd) {
                              timer.begin(cmd, "outer");
                              timer.end(cmd, "inner");
                          }),
                          "end('inner') does not match the innermost open scope 'outer'");
    EXPECT_ERROR_CONTAINS(timer.millis(), "scope 'outer' was never ended");
    timer.clear();
    ctx().submitAndWait([&](VkCommandBuffer cmd) {
        timer.begin(cmd, "outer");
        timer.begin(cmd, "inner");
        timer.end(cmd, "inner");
        timer.end(cmd, "outer");
    });
    const auto times = timer.millis();
    ASSERT_EQ(times.size(), 2u);
    EXPECT_EQ(times[0].first, "outer");
    EXPECT_EQ(times[1].first, "inner");
    EXPECT_GE(times[0].second, times[1].second);
    EXPECT_ERROR_CONTAINS(ctx().submitAndWait([&](VkCommandBuffer cmd) { timer.begin(cmd, "third"); }),
                          "scope 'third' exceeds the 2 scopes");
    EXPECT_ERROR_CONTAINS(GpuTimer(ctx(), 0), "expected max_scopes > 0");
}

TEST_F(Resources, FenceAndCommandBufferByHand) {
    Fence fence(ctx());
    EXPECT_FALSE(fence.signaled());
    CommandBuffer cmd(ctx());
    cmd.begin();
    cmd.end();
    cmd.submit(fence);
    fence.wait();
    EXPECT_TRUE(fence.signaled());
    fence.reset();
    EXPECT_FALSE(fence.signaled());
    const Fence already(ctx(), true);
    EXPECT_TRUE(already.signaled());
}

TEST_F(Resources, SubmitAndWaitSubmitsNothingWhenRecordingThrows) {
    Buffer buffer(ctx(), 16, kStorage, MemoryKind::HostVisible);
    upload(ctx(), buffer, std::vector<uint32_t>{1, 2, 3, 4}.data(), 16);
    EXPECT_THROW(ctx().submitAndWait([&](VkCommandBuffer cmd) {
        vkCmdFillBuffer(cmd, buffer.handle(), 0, VK_WHOLE_SIZE, 0);
        throw Error("stop");
    }),
                 Error);
    EXPECT_EQ(downloadVector<uint32_t>(ctx(), buffer, 4), (std::vector<uint32_t>{1, 2, 3, 4}));
}

// Validation messages also reach vktex::log at error level (the CLI prints them).
TEST(ValidationLogging, MessagesGoToTheLogSink) {
    test::keepVulkanLibrariesLoaded();
    std::vector<std::pair<log::Level, std::string>> logged;
    log::setSink([&](log::Level level, std::string_view message) { logged.emplace_back(level, message); });
    {
        ContextOptions options;
        options.validate = true;
        Context context(options);
        VkBufferCreateInfo info{};
        info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
        info.size = 16;
        info.usage = 0;  // VUID-VkBufferCreateInfo-usage-requiredbitmask
        VkBuffer buffer = VK_NULL_HANDLE;
        if (vkCreateBuffer(context.device(), &info, nullptr, &buffer) == VK_SUCCESS)
            vkDestroyBuffer(context.device(), buffer, nullptr);
        EXPECT_EQ(context.validationMessageCount(), 1u);
    }
    log::setSink({});
    ASSERT_EQ(logged.size(), 1u);
    EXPECT_EQ(logged[0].first, log::Level::Error);
    EXPECT_NE(logged[0].second.find("Vulkan validation: "), std::string::npos) << logged[0].second;
    EXPECT_NE(logged[0].second.find("VUID-VkBufferCreateInfo-usage"), std::string::npos) << logged[0].second;
}

}  // namespace
}  // namespace vktex::vk
