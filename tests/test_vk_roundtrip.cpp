// End-to-end proof that the device does what the later stages rely on: buffer
// upload/dispatch/readback with exact float results, 64-bit buffer atomicMin
// of keys read through a uniform texel buffer,
// texture sampling into a storage image, image transfers and GPU timestamps.
// Every comparison is exact and names the first differing element.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.h"
#include "shared.h"
#include "spv/roundtrip_spv.h"
#include "support/vk_test.h"
#include "vk/barriers.h"
#include "vk/buffer.h"
#include "vk/buffer_view.h"
#include "vk/descriptor_set.h"
#include "vk/image.h"
#include "vk/pipeline.h"
#include "vk/sampler.h"
#include "vk/timer.h"
#include "vk/transfer.h"

namespace vktex::vk {
namespace {

using shader::kRoundTripGroupSize;
using shader::RoundTripPush;

constexpr uint64_t kAllOnes = ~uint64_t{0};  // atomicMin identity; fill value 0xFFFFFFFF per word

// Deterministic 64-bit generator (splitmix64), so failures reproduce.
uint64_t splitmix64(uint64_t& state) {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// Everything roundtrip.comp binds, sized per test (a part with count 0 still
// needs a valid binding, so every resource has at least one element).
struct RoundTripInputs {
    std::vector<float> values = {0.0f};
    std::vector<uint64_t> keys = {0};
    uint32_t bin_count = 1;
    uint32_t image_width = 1;
    uint32_t image_height = 1;
    std::vector<uint8_t> texels = {0, 0, 0, 0};  // rgba8
    float scale = 1.0f;
    float offset = 0.0f;
    bool use_values = false, use_keys = false, use_image = false;
};

struct RoundTripOutputs {
    std::vector<float> values;
    std::vector<uint64_t> bins;
    std::vector<uint8_t> texels;
};

// The pipeline, resources and descriptor set of one roundtrip.comp dispatch,
// with inputs uploaded at construction.
class RoundTripRig {
public:
    RoundTripRig(Context& ctx, const RoundTripInputs& in)
        : m_ctx(ctx),
          m_in(in),
          m_pipeline(ctx, "roundtrip", roundtrip_spv,
                     {BindingKind::StorageBuffer, BindingKind::StorageBuffer, BindingKind::UniformTexelBuffer,
                      BindingKind::StorageBuffer, BindingKind::CombinedImageSampler, BindingKind::StorageImage},
                     sizeof(RoundTripPush)),
          m_values_in(ctx, bytes(in.values), kStorage, MemoryKind::DeviceLocal, "values in"),
          m_values_out(ctx, bytes(in.values), kStorage, MemoryKind::DeviceLocal, "values out"),
          m_keys(ctx, bytes(in.keys), VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, MemoryKind::DeviceLocal, "keys"),
          m_keys_view(ctx, m_keys, VK_FORMAT_R32G32_UINT, 0, bytes(in.keys), "keys"),
          m_bins(ctx, in.bin_count * sizeof(uint64_t), kStorage, MemoryKind::DeviceLocal, "bins"),
          m_texture(ctx, in.image_width, in.image_height, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_SAMPLED_BIT,
                    "texture"),
          m_image_out(ctx, in.image_width, in.image_height, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_STORAGE_BIT,
                      "image out"),
          m_sampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE),
          m_set(ctx, m_pipeline) {
        uploadSpan<float>(ctx, m_values_in, in.values);
        uploadSpan<uint64_t>(ctx, m_keys, in.keys);
        fill(ctx, m_bins, 0xFFFFFFFFu);
        uploadImage(ctx, m_texture, in.texels.data(), in.texels.size(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        m_set.bindBuffer(shader::kRoundTripBindingIn, m_values_in);
        m_set.bindBuffer(shader::kRoundTripBindingOut, m_values_out);
        m_set.bindTexelBuffer(shader::kRoundTripBindingKeys, m_keys_view);
        m_set.bindBuffer(shader::kRoundTripBindingBins, m_bins);
        m_set.bindSampledImage(shader::kRoundTripBindingTexture, m_texture, m_sampler);
        m_set.bindStorageImage(shader::kRoundTripBindingImage, m_image_out);
    }

    // Reads this dispatch's values from `source` instead (chaining dispatches).
    void readValuesFrom(const Buffer& source) { m_set.bindBuffer(shader::kRoundTripBindingIn, source); }
    const Buffer& valuesOut() const { return m_values_out; }

    void record(VkCommandBuffer cmd, GpuTimer* timer = nullptr) {
        RoundTripPush push{};
        push.scale = m_in.scale;
        push.offset = m_in.offset;
        push.value_count = m_in.use_values ? static_cast<uint32_t>(m_in.values.size()) : 0;
        push.key_count = m_in.use_keys ? static_cast<uint32_t>(m_in.keys.size()) : 0;
        push.bin_count = m_in.bin_count;
        push.image_width = m_in.use_image ? m_in.image_width : 0;
        push.image_height = m_in.use_image ? m_in.image_height : 0;
        const uint64_t invocations = std::max({uint64_t{push.value_count}, uint64_t{push.key_count},
                                               uint64_t{push.image_width} * push.image_height});
        m_image_out.transition(cmd, VK_IMAGE_LAYOUT_GENERAL);
        if (timer) timer->begin(cmd, "roundtrip");
        m_pipeline.bind(cmd, m_set);
        m_pipeline.push(cmd, push);
        m_pipeline.dispatch(cmd, groupCount(invocations, kRoundTripGroupSize));
        if (timer) timer->end(cmd, "roundtrip");
    }

    RoundTripOutputs read() {
        RoundTripOutputs out;
        out.values = downloadVector<float>(m_ctx, m_values_out, m_in.values.size());
        out.bins = downloadVector<uint64_t>(m_ctx, m_bins, m_in.bin_count);
        out.texels.resize(m_image_out.byteSize());
        downloadImage(m_ctx, m_image_out, out.texels.data(), out.texels.size());
        return out;
    }

private:
    static constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    template <class T>
    static VkDeviceSize bytes(const std::vector<T>& v) {
        return v.size() * sizeof(T);
    }

    Context& m_ctx;
    RoundTripInputs m_in;
    ComputePipeline m_pipeline;
    Buffer m_values_in, m_values_out, m_keys;
    BufferView m_keys_view;
    Buffer m_bins;
    Image m_texture, m_image_out;
    Sampler m_sampler;
    DescriptorSet m_set;
};

RoundTripOutputs runRoundTrip(Context& ctx, const RoundTripInputs& in, GpuTimer* timer = nullptr) {
    RoundTripRig rig(ctx, in);
    ctx.submitAndWait([&](VkCommandBuffer cmd) { rig.record(cmd, timer); });
    return rig.read();
}

RoundTripInputs valueInputs(uint32_t count) {
    RoundTripInputs in;
    in.use_values = true;
    in.scale = 1.37f;
    in.offset = -3.25f;
    in.values.resize(count);
    for (uint32_t i = 0; i < count; ++i) in.values[i] = static_cast<float>(i) * 0.731f - 1000.5f;
    return in;
}

float cpuScaleOffset(float x, float scale, float offset) {
    const float scaled = x * scale;  // separately rounded, like the shader's `precise`
    return scaled + offset;
}

class RoundTrip : public test::VulkanTest {};

// Sizes around the workgroup size: one element, a partial group, exact groups,
// and a large count with a partial last group.
TEST_F(RoundTrip, BufferValuesAreExactForCountsAroundTheWorkgroupSize) {
    for (const uint32_t count : {1u, kRoundTripGroupSize - 1, kRoundTripGroupSize, kRoundTripGroupSize + 1,
                                 10'007u}) {
        SCOPED_TRACE(cat("count ", count));
        const RoundTripInputs in = valueInputs(count);
        const RoundTripOutputs out = runRoundTrip(ctx(), in);
        ASSERT_EQ(out.values.size(), count);
        for (uint32_t i = 0; i < count; ++i) {
            const float expected = cpuScaleOffset(in.values[i], in.scale, in.offset);
            ASSERT_EQ(std::memcmp(&out.values[i], &expected, sizeof(float)), 0)
                << "first difference at element " << i << ": GPU " << out.values[i] << ", CPU " << expected;
        }
    }
}

// Keys whose high and low 32-bit words both vary, with near-misses of the
// minimum in each bin: a smaller low word under a larger high word, the same
// high word with a larger low word, so comparing only one half gets it wrong.
TEST_F(RoundTrip, Atomic64MinMatchesCpuMinimum) {
    constexpr uint32_t kKeys = 20'011;  // not a multiple of the workgroup size
    constexpr uint32_t kBins = 13;
    RoundTripInputs in;
    in.use_keys = true;
    in.bin_count = kBins;
    in.keys.resize(kKeys);
    uint64_t state = 12345;
    for (uint32_t i = 0; i < kKeys; ++i) {
        // High word in a narrow range so many keys share the minimum's high word.
        const uint64_t high = 0x40000000u + (splitmix64(state) % 64);
        const uint64_t low = splitmix64(state) & 0xFFFFFFFFu;
        in.keys[i] = (high << 32) | low;
    }
    // Bin 5: the minimum sits late in the list, behind a key with a smaller low word.
    in.keys[5 + kBins * 1000] = (uint64_t{0x3FFFFFFF} << 32) | 0x00000010u;  // minimum of bin 5
    in.keys[5 + kBins * 1001] = (uint64_t{0x40000000} << 32) | 0x00000001u;  // smaller low, larger high
    in.keys[5 + kBins * 1002] = (uint64_t{0x3FFFFFFF} << 32) | 0x00000011u;  // same high, larger low
    in.keys[5 + kBins * 1003] = (uint64_t{0x3FFFFFFE} << 32) | 0xFFFFFFFFu;  // smaller high, max low: new min
    std::vector<uint64_t> expected(kBins, kAllOnes);
    for (uint32_t i = 0; i < kKeys; ++i) expected[i % kBins] = std::min(expected[i % kBins], in.keys[i]);
    ASSERT_EQ(expected[5], (uint64_t{0x3FFFFFFE} << 32) | 0xFFFFFFFFu);

    const RoundTripOutputs out = runRoundTrip(ctx(), in);
    ASSERT_EQ(out.bins.size(), kBins);
    for (uint32_t b = 0; b < kBins; ++b)
        EXPECT_EQ(out.bins[b], expected[b]) << "bin " << b << std::hex << ": GPU 0x" << out.bins[b] << ", CPU 0x"
                                            << expected[b];
}

TEST_F(RoundTrip, SampledTextureIsWrittenToStorageImageExactly) {
    RoundTripInputs in;
    in.use_image = true;
    in.image_width = 37;  // odd sizes: no accidental power-of-two alignment
    in.image_height = 23;
    in.texels.resize(std::size_t{in.image_width} * in.image_height * 4);
    for (std::size_t i = 0; i < in.texels.size(); ++i) in.texels[i] = static_cast<uint8_t>((i * 7 + i / 5) & 0xFF);
    const RoundTripOutputs out = runRoundTrip(ctx(), in);
    ASSERT_EQ(out.texels.size(), in.texels.size());
    for (std::size_t i = 0; i < in.texels.size(); ++i)
        ASSERT_EQ(out.texels[i], in.texels[i]) << "first difference at texel " << i / 4 << " (x " << (i / 4) % in.image_width
                                               << ", y " << (i / 4) / in.image_width << ") channel " << i % 4;
}

TEST_F(RoundTrip, ImageUploadDownloadRoundTrip) {
    constexpr uint32_t kWidth = 19, kHeight = 7;
    Image image(ctx(), kWidth, kHeight, VK_FORMAT_R32_UINT, VK_IMAGE_USAGE_STORAGE_BIT, "r32ui");
    std::vector<uint32_t> data(kWidth * kHeight);
    uint64_t state = 99;
    for (uint32_t& v : data) v = static_cast<uint32_t>(splitmix64(state));
    uploadImage(ctx(), image, data.data(), data.size() * sizeof(uint32_t), VK_IMAGE_LAYOUT_GENERAL);
    EXPECT_EQ(image.layout(), VK_IMAGE_LAYOUT_GENERAL);
    std::vector<uint32_t> back(data.size(), 0);
    downloadImage(ctx(), image, back.data(), back.size() * sizeof(uint32_t));
    EXPECT_EQ(image.layout(), VK_IMAGE_LAYOUT_GENERAL);  // restored
    for (std::size_t i = 0; i < data.size(); ++i)
        ASSERT_EQ(back[i], data[i]) << "first difference at texel " << i;
}

// Dispatch B reads what dispatch A wrote; computeBarrier() orders them.
TEST_F(RoundTrip, ChainedDispatchesWithComputeBarrier) {
    const RoundTripInputs in = valueInputs(1000);
    RoundTripRig first(ctx(), in);
    RoundTripRig second(ctx(), in);
    second.readValuesFrom(first.valuesOut());
    ctx().submitAndWait([&](VkCommandBuffer cmd) {
        first.record(cmd);
        computeBarrier(cmd);
        second.record(cmd);
    });
    const std::vector<float> out = second.read().values;
    for (uint32_t i = 0; i < in.values.size(); ++i) {
        const float expected =
            cpuScaleOffset(cpuScaleOffset(in.values[i], in.scale, in.offset), in.scale, in.offset);
        ASSERT_EQ(std::memcmp(&out[i], &expected, sizeof(float)), 0)
            << "first difference at element " << i << ": GPU " << out[i] << ", CPU " << expected;
    }
}

// Without the barrier, synchronization validation must flag the read-after-write
// hazard: proof that the guard watches barriers, not just API parameters.
TEST(RoundTripGuard, MissingBarrierIsReportedBySyncValidation) {
    test::keepVulkanLibrariesLoaded();
    ContextOptions options;
    options.validate = true;
    Context context(options);
    const RoundTripInputs in = valueInputs(100);
    {
        RoundTripRig first(context, in);
        RoundTripRig second(context, in);
        second.readValuesFrom(first.valuesOut());
        context.submitAndWait([&](VkCommandBuffer cmd) {
            first.record(cmd);
            second.record(cmd);  // no computeBarrier()
        });
    }
    const std::vector<std::string> messages = context.validationMessages();
    ASSERT_EQ(messages.size(), 1u);
    EXPECT_NE(messages[0].find("SYNC-HAZARD-READ-AFTER-WRITE"), std::string::npos) << messages[0];
    EXPECT_NE(messages[0].find("values out"), std::string::npos) << messages[0];  // the object name we set
}

TEST_F(RoundTrip, GpuTimerGivesNonNegativeTimes) {
    GpuTimer timer(ctx());
    RoundTripInputs in;
    in.use_values = true;
    in.values.assign(4096, 1.0f);
    runRoundTrip(ctx(), in, &timer);
    runRoundTrip(ctx(), in, nullptr);  // timer results stay valid after unrelated work
    if (!timer.available()) {
        EXPECT_NE(timer.summary().find("unavailable"), std::string::npos);
        EXPECT_TRUE(timer.millis().empty());
        GTEST_SKIP() << "queue family has no timestamps";
    }
    const auto times = timer.millis();
    ASSERT_EQ(times.size(), 1u);
    EXPECT_EQ(times[0].first, "roundtrip");
    EXPECT_GE(times[0].second, 0.0);
    EXPECT_NE(timer.summary().find("roundtrip: "), std::string::npos) << timer.summary();
}

}  // namespace
}  // namespace vktex::vk
