// Feathering of photo switches inside charts (photo_switch_feather.h).
#include "colour/photo_switch_feather.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <future>
#include <map>
#include <tuple>
#include <utility>

#include "atlas/atlas_raster.h"
#include "core/error.h"
#include "texel_consistency_shared.h"
#include "texel_sample_shared.h"

namespace vktex {
namespace {

using Offset = std::array<float, 3>;

int channel(uint32_t texel, int c) { return int((texel >> (8 * c)) & 255u); }

float medianOf(std::vector<float>& v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2]);
}

// A switch pair's key: (chart, lower photo, higher photo).
using PairKey = std::tuple<uint32_t, uint32_t, uint32_t>;

}  // namespace

uint32_t texelPhoto(uint32_t owner, uint32_t texel, const TexelCandidates& sampled) {
    if (owner == AtlasPageMap::kFree) return ~0u;
    const uint32_t code = texel >> 24;
    if (code <= shader::kTexelUnsampled) return ~0u;
    const uint32_t rank = shader::texelCodeRank(code);
    const uint32_t face = owner - 1;
    if (face + 1 >= sampled.offsets.size()) return ~0u;
    const uint32_t first = sampled.offsets[face];
    if (first + rank >= sampled.offsets[face + 1]) return ~0u;
    return sampled.photos[first + rank];
}

void featherPhotoSwitches(const std::vector<uint32_t>& owner, int width, std::vector<uint32_t>& texels,
                          const TexelCandidates& sampled, const std::vector<uint32_t>& chart_of_face,
                          const FeatherArea& area, const PhotoFeatherOptions& options, PhotoFeatherReport& report) {
    if (options.band < 0 || options.band > 64)
        throw Error(cat("photo feathering: the band is ", options.band, " texels; expected 0 .. 64"));
    if (!(options.max_offset >= 0.0) || !(options.max_offset <= 255.0) || !(options.min_offset >= 0.0) ||
        !(options.min_offset <= options.max_offset))
        throw Error(cat("photo feathering: offsets ", options.min_offset, " .. ", options.max_offset,
                        " levels; expected 0 <= min_offset <= max_offset <= 255"));
    if (width <= 0 || owner.size() != texels.size() || owner.size() % size_t(width) != 0)
        throw Error("photo feathering: the owner map and the texels do not match the page width");
    if (sampled.offsets.size() != chart_of_face.size() + 1)
        throw Error("photo feathering: expected sampling candidates and a chart for every face");
    if (options.band == 0 || texels.empty()) return;
    const size_t w = size_t(width), h = owner.size() / w;
    constexpr size_t kSide = shader::kConsistencyBlockSide;
    if (!area.blocks.empty() && (size_t(area.blocks_x) != (w + kSide - 1) / kSide ||
                                 area.blocks.size() != size_t(area.blocks_x) * ((h + kSide - 1) / kSide)))
        throw Error("photo feathering: the feathered area's blocks do not match the page");
    const auto inArea = [&](size_t x, size_t y) {
        return area.blocks.empty() || area.blocks[(y / kSide) * area.blocks_x + x / kSide] != 0;
    };
    const auto photoAt = [&](size_t i) { return texelPhoto(owner[i], texels[i], sampled); };
    const auto chartAt = [&](size_t i) {
        const uint32_t f = owner[i] - 1;
        return f < chart_of_face.size() ? chart_of_face[f] : ~0u;
    };

    // 1. The switch pairs (one scan, each texel's photo worked out once: the
    //    row below is kept from one row to the next) and their differences,
    //    per (chart, photo pair), each as (higher photo) - (lower photo).
    struct SwitchPair {
        size_t a, b;
        uint32_t pa, pb, chart;
    };
    // Rows in two fixed halves side by side, their pairs concatenated in row
    // order (the result is one thread's).
    const auto scanRows = [&](size_t y0, size_t y1) {
        std::vector<SwitchPair> found;
        if (y0 >= y1) return found;
        // A texel's photo is needed where it or its left or upper neighbour
        // lies in the area; rows of blocks outside it are skipped whole.
        const auto needed = [&](size_t x, size_t y) {
            return inArea(x, y) || (x > 0 && inArea(x - 1, y)) || (y > 0 && inArea(x, y - 1));
        };
        const auto rowInArea = [&](size_t y) {
            if (area.blocks.empty()) return true;
            const size_t by = y / kSide;
            for (size_t bx = 0; bx < area.blocks_x; ++bx)
                if (area.blocks[by * area.blocks_x + bx] != 0 ||
                    (y % kSide == 0 && by > 0 && area.blocks[(by - 1) * area.blocks_x + bx] != 0))
                    return true;
            return false;
        };
        std::vector<uint32_t> row(w, ~0u), below(w, ~0u);
        const auto fill = [&](std::vector<uint32_t>& r, size_t y) {
            if (!rowInArea(y)) {
                std::fill(r.begin(), r.end(), ~0u);
                return;
            }
            // Neighbouring texels mostly share owner and code: the last
            // lookup is reused.
            uint32_t last_owner = ~0u, last_code = ~0u, last_photo = ~0u;
            for (size_t x = 0; x < w; ++x) {
                if (!needed(x, y)) {
                    r[x] = ~0u;
                    continue;
                }
                const size_t i = y * w + x;
                const uint32_t code = texels[i] >> 24;
                if (owner[i] != last_owner || code != last_code) {
                    last_owner = owner[i];
                    last_code = code;
                    last_photo = photoAt(i);
                }
                r[x] = last_photo;
            }
        };
        fill(row, y0);
        for (size_t y = y0; y < y1; ++y) {
            if (y + 1 < h) fill(below, y + 1);
            for (size_t x = 0; x < w; ++x) {
                const uint32_t pa = row[x];
                if (pa == ~0u || !inArea(x, y)) continue;
                const size_t a = y * w + x;
                if (x + 1 < w && row[x + 1] != ~0u && row[x + 1] != pa && chartAt(a) == chartAt(a + 1))
                    found.push_back({a, a + 1, pa, row[x + 1], chartAt(a)});
                if (y + 1 < h && below[x] != ~0u && below[x] != pa && chartAt(a) == chartAt(a + w))
                    found.push_back({a, a + w, pa, below[x], chartAt(a)});
            }
            std::swap(row, below);
        }
        return found;
    };
    auto lower = std::async(std::launch::async, [&] { return scanRows(h / 2, h); });
    std::vector<SwitchPair> pairs = scanRows(0, h / 2);
    {
        const std::vector<SwitchPair> rest = lower.get();
        pairs.insert(pairs.end(), rest.begin(), rest.end());
    }
    report.switch_pairs += pairs.size();
    if (pairs.empty()) return;
    // Each (chart, photo pair) gets an index, in the order first met.
    std::map<PairKey, uint32_t> key_index;
    std::vector<std::array<std::vector<float>, 3>> differences;
    std::vector<uint32_t> pair_key(pairs.size());
    for (size_t i = 0; i < pairs.size(); ++i) {
        const SwitchPair& s = pairs[i];
        const bool a_low = s.pa < s.pb;
        const auto [it, fresh] = key_index.emplace(PairKey{s.chart, std::min(s.pa, s.pb), std::max(s.pa, s.pb)},
                                                   uint32_t(differences.size()));
        if (fresh) differences.emplace_back();
        pair_key[i] = it->second;
        auto& d = differences[it->second];
        for (int c = 0; c < 3; ++c) {
            const int low = channel(a_low ? texels[s.a] : texels[s.b], c);
            const int high = channel(a_low ? texels[s.b] : texels[s.a], c);
            d[size_t(c)].push_back(float(high - low));
        }
    }

    // 2. The offsets.
    std::map<PairKey, uint32_t>().swap(key_index);
    std::vector<Offset> offsets(differences.size());
    std::vector<uint8_t> usable(differences.size(), 0);
    for (size_t k = 0; k < differences.size(); ++k) {
        auto& d = differences[k];
        Offset o{};
        bool ok = d[0].size() >= options.min_pairs, visible = false;
        for (int c = 0; c < 3 && ok; ++c) {
            o[size_t(c)] = medianOf(d[size_t(c)]);
            ok = double(std::abs(o[size_t(c)])) <= options.max_offset;
            visible = visible || double(std::abs(o[size_t(c)])) >= options.min_offset;
        }
        ok = ok && visible;
        if (!ok) {
            ++report.offsets_skipped;
            continue;
        }
        ++report.offsets_applied;
        offsets[k] = o;
        usable[k] = 1;
    }
    differences.clear();

    // 3. Seeds: each texel of a switch pair moves half the offset towards the
    //    other side (the mean over its switch pairs), then rings fade it.
    struct Ring {
        std::vector<size_t> texels;
        std::vector<Offset> values;
    };
    // A texel of several switch pairs takes the first one's (in scan order).
    std::vector<uint8_t> reached(texels.size(), 0);
    Ring seeded;
    for (size_t i = 0; i < pairs.size(); ++i) {
        const SwitchPair& s = pairs[i];
        if (!usable[pair_key[i]]) continue;
        const Offset& offset = offsets[pair_key[i]];
        const float sign_a = s.pa < s.pb ? 0.5f : -0.5f;  // the lower photo moves up by half the offset
        for (const auto& [t, sign] : {std::pair<size_t, float>{s.a, sign_a}, std::pair<size_t, float>{s.b, -sign_a}}) {
            if (reached[t]) continue;
            reached[t] = 1;
            Offset v{};
            for (int c = 0; c < 3; ++c) v[size_t(c)] = sign * offset[size_t(c)];
            seeded.texels.push_back(t);
            seeded.values.push_back(v);
        }
    }
    std::vector<SwitchPair>().swap(pairs);
    // Rings never leave a chart: the charts of even and of odd index are
    // worked on side by side (each thread reaches only its own charts'
    // texels, so neither sees the other's marks).
    const int band = options.band;
    const auto rings = [&](uint32_t parity) {
        Ring ring;
        for (size_t i = 0; i < seeded.texels.size(); ++i)
            if ((chartAt(seeded.texels[i]) & 1u) == parity) {
                ring.texels.push_back(seeded.texels[i]);
                ring.values.push_back(seeded.values[i]);
            }
        // Each ring is corrected as it is reached (its texels' codes, which
        // the next ring's photo test reads, are kept; the other thread's
        // charts are other texels).
        size_t changed = 0;
        for (int k = 0; k <= band && !ring.texels.empty(); ++k) {
            const float fade = 1.0f - float(k) / float(band + 1);
            for (size_t i = 0; i < ring.texels.size(); ++i) {
                const size_t t = ring.texels[i];
                uint32_t out = texels[t] & 0xFF000000u;
                bool moved = false;
                for (int c = 0; c < 3; ++c) {
                    const int old = channel(texels[t], c);
                    const int now = std::clamp(int(std::lround(float(old) + fade * ring.values[i][size_t(c)])), 0, 255);
                    moved = moved || now != old;
                    out |= uint32_t(now) << (8 * c);
                }
                changed += moved;
                texels[t] = out;
            }
            if (k == band) break;
            // The next ring: unreached 4-neighbours of the same chart and
            // photo, each taking the value of the first ring texel (in ring
            // order) that reaches it.
            Ring next;
            for (size_t i = 0; i < ring.texels.size(); ++i) {
                const size_t t = ring.texels[i], x = t % w, y = t / w;
                const uint32_t p = photoAt(t), chart = chartAt(t);
                const size_t around[4] = {x > 0 ? t - 1 : t, x + 1 < w ? t + 1 : t, y > 0 ? t - w : t,
                                          y + 1 < h ? t + w : t};
                for (size_t u : around) {
                    if (u == t || reached[u] || photoAt(u) != p || chartAt(u) != chart) continue;
                    reached[u] = 1;
                    next.texels.push_back(u);
                    next.values.push_back(ring.values[i]);
                }
            }
            ring = std::move(next);
        }
        return changed;
    };
    auto odd = std::async(std::launch::async, [&] { return rings(1u); });
    report.texels_changed += rings(0u);
    report.texels_changed += odd.get();
}

}  // namespace vktex
