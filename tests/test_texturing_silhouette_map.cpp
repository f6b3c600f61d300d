// GpuSilhouetteMap (texturing/silhouette_map.h): the map of random bands of
// keys, holes and all, against the guard's definition evaluated pixel by
// pixel (shaders/silhouette_map_shared.h), for several band shapes and
// reaches, origins outside the band included.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "silhouette_map_shared.h"
#include "support/vk_test.h"
#include "texturing/silhouette_map.h"
#include "visibility_shared.h"
#include "vk/transfer.h"

namespace vktex {
namespace {

// Keys of a band: surface keys, `empty_share` of the pixels empty.
std::vector<uint64_t> randomBand(int width, int rows, double empty_share, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<uint64_t> keys(size_t(width) * rows);
    for (uint64_t& key : keys) key = u(rng) < empty_share ? shader::kEmptyKey : (uint64_t(rng()) << 20 | (rng() & 0xFFFFF));
    return keys;
}

// The guard's question for origin (sx, sy), asked of every pixel of its window.
bool windowHasEmpty(const std::vector<uint64_t>& keys, int width, int rows, int reach, int sx, int sy) {
    const int side = int(shader::kSilhouetteStrictSide);
    for (int y = sy - reach; y < sy + side + reach; ++y)
        for (int x = sx - reach; x < sx + side + reach; ++x)
            if (x >= 0 && y >= 0 && x < width && y < rows && keys[size_t(y) * width + x] == shader::kEmptyKey)
                return true;
    return false;
}

class SilhouetteMapTest : public test::VulkanTest {};

TEST_F(SilhouetteMapTest, EveryOriginMatchesItsWindow) {
    struct Case {
        int width, rows, reach;
        double empty_share;
    };
    GpuSilhouetteMap map(ctx());
    // Widths around word boundaries, a band of one row, reach 0, the maximum,
    // and the spans around 33 bits (14: 32, 15: 34, where a third mask word
    // joins), half the pixels empty.
    for (const Case& c : {Case{37, 23, 2, 0.02}, Case{64, 40, 0, 0.05}, Case{129, 1, 3, 0.1}, Case{5, 70, 16, 0.01},
                          Case{301, 97, 2, 0.001}, Case{16, 16, 1, 0.0}, Case{200, 20, 14, 0.004},
                          Case{97, 33, 15, 0.003}, Case{70, 50, 2, 0.5}}) {
        SCOPED_TRACE(testing::Message() << c.width << "x" << c.rows << " reach " << c.reach);
        const std::vector<uint64_t> keys = randomBand(c.width, c.rows, c.empty_share, uint32_t(c.width * 131 + c.rows));
        const VkDeviceSize bytes = keys.size() * sizeof(uint64_t);
        // A fresh buffer per case: the map's cached key view must follow it.
        vk::Buffer key_buffer(ctx(), bytes, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              vk::MemoryKind::DeviceLocal, "test keys");
        vk::upload(ctx(), key_buffer, keys.data(), bytes);
        map.prepare(uint32_t(c.width), uint32_t(c.rows), uint32_t(c.reach));
        ctx().submitAndWait([&](VkCommandBuffer cmd) { map.record(cmd, key_buffer); });

        const uint32_t words = shader::silhouetteMapWords(uint32_t(c.width), uint32_t(c.reach));
        const uint32_t map_rows = shader::silhouetteMapRows(uint32_t(c.rows), uint32_t(c.reach));
        // The map buffer may be larger than this band needs (it only grows).
        const std::vector<uint32_t> got = vk::downloadVector<uint32_t>(ctx(), map.map(), size_t(words) * map_rows);
        const int lead = int(shader::silhouetteMapLead(uint32_t(c.reach)));
        size_t wrong = 0, near = 0;
        for (uint32_t m = 0; m < map_rows; ++m)
            for (uint32_t e = 0; e < 32 * words; ++e) {
                const bool expected = windowHasEmpty(keys, c.width, c.rows, c.reach, int(e) - lead, int(m) - lead);
                const uint32_t bit = (got[m * words + e / 32] >> (e % 32)) & 1u;
                wrong += bit != (expected ? 1u : 0u);
                near += expected;
            }
        EXPECT_EQ(wrong, 0u);
        if (c.empty_share > 0.0) {
            EXPECT_GT(near, 0u);
        }
        // Origins just outside the map's range have windows that miss the band.
        EXPECT_FALSE(windowHasEmpty(keys, c.width, c.rows, c.reach, -lead - 1, 0));
        EXPECT_FALSE(windowHasEmpty(keys, c.width, c.rows, c.reach, int(32 * words) - lead, 0));
        EXPECT_FALSE(windowHasEmpty(keys, c.width, c.rows, c.reach, 0, int(map_rows) - lead));
    }
}

TEST_F(SilhouetteMapTest, RefusesAReachBeyondItsLimit) {
    GpuSilhouetteMap map(ctx());
    try {
        map.prepare(64, 8, shader::kSilhouetteMaxReach + 1);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("a reach of 17 pixels; expected at most 16"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace vktex
