// Finishing an atlas page on the CPU: hole filling, dilation, background.
//
// Both the hole fill and the dilation are breadth-first: sweep k only touches
// the texels at 4-distance k from what was known before, so each sweep keeps a
// frontier list instead of visiting the whole page. Values of a sweep are all
// computed from the state the previous sweep left, then committed together, so
// the result does not depend on the order within a sweep.
#include "texturing/atlas_fill.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/huge_pages.h"

namespace vktex {
namespace {

// Per-texel state while finishing a page.
enum State : uint8_t {
    kFree = 0,      // no face, not (yet) dilated
    kHole = 1,      // owned, no colour yet
    kDone = 2,      // has its final colour
    kQueued = 3,    // in the next sweep's frontier (still without colour)
    kFreeEdge = 4,  // free, next to an owned texel: the first dilation ring
};

uint8_t alphaOf(uint32_t texel) { return static_cast<uint8_t>(texel >> 24); }

uint8_t toByte(float v) {
    // NaN compares false everywhere and becomes 0.
    if (!(v > 0.0f)) return 0;
    if (!(v < 1.0f)) return 255;
    return static_cast<uint8_t>(v * 255.0f + 0.5f);
}

// A texel position (kept as x, y so neighbours need no division).
struct Texel {
    uint32_t x = 0, y = 0;
};

class PageFill {
public:
    PageFill(int width, int height, std::vector<uint8_t>& rgb, std::vector<uint8_t>& state)
        : w_(static_cast<uint32_t>(width)), h_(static_cast<uint32_t>(height)), rgb_(rgb), state_(state) {}

    size_t index(Texel t) const { return static_cast<size_t>(t.y) * w_ + t.x; }

    // Calls f(neighbour, its index) for each 4-neighbour inside the page.
    template <class F>
    void forNeighbours(Texel t, F&& f) const {
        const size_t i = index(t);
        if (t.x > 0) f(Texel{t.x - 1, t.y}, i - 1);
        if (t.x + 1 < w_) f(Texel{t.x + 1, t.y}, i + 1);
        if (t.y > 0) f(Texel{t.x, t.y - 1}, i - w_);
        if (t.y + 1 < h_) f(Texel{t.x, t.y + 1}, i + w_);
    }

    // Breadth-first sweeps from `frontier` (texels marked kQueued), at most
    // `max_sweeps`: each texel takes the rounded mean of its kDone neighbours,
    // then texels in state `spread` next to it join the next sweep. Returns the
    // number of texels given a colour.
    size_t sweep(std::vector<Texel> frontier, State spread, size_t max_sweeps) {
        size_t coloured = 0;
        std::vector<Texel> next;
        for (size_t s = 0; s < max_sweeps && !frontier.empty(); ++s) {
            // Colours first, all read from kDone texels only: a frontier texel
            // stays kQueued until the next loop, so writing its colour now
            // changes nothing this sweep reads.
            for (Texel t : frontier) {
                unsigned sum[3] = {0, 0, 0}, n = 0;
                forNeighbours(t, [&](Texel, size_t j) {
                    if (state_[j] != kDone) return;
                    for (int c = 0; c < 3; ++c) sum[c] += rgb_[3 * j + c];
                    ++n;
                });
                // n >= 1: a texel is queued only next to a coloured one.
                uint8_t* out = &rgb_[3 * index(t)];
                for (int c = 0; c < 3; ++c) out[c] = static_cast<uint8_t>((sum[c] + n / 2) / n);
            }
            coloured += frontier.size();
            next.clear();
            for (Texel t : frontier) {
                state_[index(t)] = kDone;
                forNeighbours(t, [&](Texel n, size_t j) {
                    if (state_[j] != spread) return;
                    state_[j] = kQueued;
                    next.push_back(n);
                });
            }
            std::swap(frontier, next);
        }
        return coloured;
    }

    // The first `count` texels in state `code`, in row-major order, now in
    // state `becomes`. (Found by a scan once their number is known, so the
    // list is allocated once: growing it while scanning costs more.)
    std::vector<Texel> collect(State code, size_t count, State becomes) {
        std::vector<Texel> found;
        found.reserve(count);
        for (uint32_t y = 0; y < h_ && found.size() < count; ++y)
            for (uint32_t x = 0; x < w_; ++x) {
                uint8_t& st = state_[static_cast<size_t>(y) * w_ + x];
                if (st != code) continue;
                st = becomes;
                found.push_back({x, y});
            }
        return found;
    }

private:
    uint32_t w_, h_;
    std::vector<uint8_t>& rgb_;
    std::vector<uint8_t>& state_;
};

}  // namespace

RgbImage finishAtlasPage(const std::vector<uint32_t>& texels, const AtlasPageMap& page,
                         const std::vector<glm::vec3>& face_colours, const AtlasFillOptions& options,
                         AtlasFillReport& report) {
    report = {};
    const size_t count = static_cast<size_t>(std::max(page.width, 0)) * static_cast<size_t>(std::max(page.height, 0));
    if (page.width < 0 || page.height < 0 || page.owner.size() != count)
        throw Error(cat("atlas fill: expected an owner map of ", page.width, " x ", page.height, " texels, got ",
                        page.owner.size()));
    if (texels.size() != count)
        throw Error(cat("atlas fill: expected ", count, " texels (", page.width, " x ", page.height, "), got ",
                        texels.size()));
    if (options.dilate_rings < 0)
        throw Error(cat("atlas fill: dilate_rings: expected >= 0, got ", options.dilate_rings));

    RgbImage image;
    image.width = page.width;
    image.height = page.height;
    std::vector<uint8_t> state;
    // Written row by row (appended from a row buffer), so neither is zeroed first.
    reserveHugePages(image.rgb, 3 * count);
    reserveHugePages(state, count);
    std::vector<uint8_t> row_rgb(3 * static_cast<size_t>(page.width)), row_state(static_cast<size_t>(page.width));
    size_t holes = 0, hole_frontier = 0, free_edge = 0;
    const int w = page.width, h = page.height;
    // One pass: colours of sampled texels, background elsewhere, and the first
    // frontier of both sweeps (holes next to a sample; free texels next to an
    // owned texel, which are exactly those next to a filled one after step 1).
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const size_t i = static_cast<size_t>(y) * w + x;
            const uint32_t t = texels[i];
            const uint8_t a = alphaOf(t);
            uint8_t* out = &row_rgb[3 * static_cast<size_t>(x)];
            uint8_t& st = row_state[static_cast<size_t>(x)];
            auto anyNeighbour = [&](auto pred) {
                return (x > 0 && pred(texels[i - 1])) || (x + 1 < w && pred(texels[i + 1])) ||
                       (y > 0 && pred(texels[i - w])) || (y + 1 < h && pred(texels[i + w]));
            };
            if (a >= kAlphaSampled) {
                out[0] = static_cast<uint8_t>(t);
                out[1] = static_cast<uint8_t>(t >> 8);
                out[2] = static_cast<uint8_t>(t >> 16);
                st = kDone;
                ++report.sampled_texels;
            } else if (a == kAlphaUnsampled) {
                out[0] = out[1] = out[2] = 0;  // until filled
                ++holes;
                const bool next_to_sample = anyNeighbour([](uint32_t n) { return alphaOf(n) >= kAlphaSampled; });
                st = next_to_sample ? kQueued : kHole;
                hole_frontier += next_to_sample;
            } else {
                out[0] = options.background.x;
                out[1] = options.background.y;
                out[2] = options.background.z;
                const bool edge = options.dilate_rings > 0 && anyNeighbour([](uint32_t n) { return alphaOf(n) != 0; });
                st = edge ? kFreeEdge : kFree;
                free_edge += edge;
            }
        }
        image.rgb.insert(image.rgb.end(), row_rgb.begin(), row_rgb.end());
        state.insert(state.end(), row_state.begin(), row_state.end());
    }

    PageFill fill(w, h, image.rgb, state);
    // Step 1: diffusion until no hole is reachable from a sample.
    report.hole_texels = fill.sweep(fill.collect(kQueued, hole_frontier, kQueued), kHole, holes);
    // What no sample reaches takes its face's colour.
    for (const Texel t : fill.collect(kHole, holes - report.hole_texels, kDone)) {
        const size_t i = fill.index(t);
        const uint32_t owner = page.owner[i];
        if (owner == AtlasPageMap::kFree || owner - 1 >= face_colours.size())
            throw Error(cat("atlas fill: texel (", t.x, ", ", t.y, ") is unsampled but its owner ", owner,
                            " is not a face (expected 1 .. ", face_colours.size(), ")"));
        const glm::vec3 c = face_colours[owner - 1];
        image.rgb[3 * i] = toByte(c.x);
        image.rgb[3 * i + 1] = toByte(c.y);
        image.rgb[3 * i + 2] = toByte(c.z);
        ++report.face_colour_texels;
    }
    report.hole_texels += report.face_colour_texels;
    // Step 2: dilation rings (step 3, the background, was written in the first pass).
    report.dilated_texels =
        fill.sweep(fill.collect(kFreeEdge, free_edge, kQueued), kFree, static_cast<size_t>(options.dilate_rings));
    return image;
}

std::vector<glm::vec3> diffuseFaceColours(const FaceAdjacency& adjacency, const std::vector<glm::vec3>& colours,
                                          const std::vector<uint8_t>& known, glm::vec3 fallback) {
    const size_t n = colours.size();
    if (known.size() != n)
        throw Error(cat("face colours: expected a known flag per face (", n, "), got ", known.size()));
    if (adjacency.offsets.size() != n + 1 || adjacency.offsets.back() != adjacency.neighbours.size())
        throw Error(cat("face colours: expected an adjacency of ", n, " faces (", n + 1,
                        " offsets ending at the neighbour count), got ", adjacency.offsets.size(), " offsets"));
    for (size_t f = 0; f < n; ++f) {
        if (adjacency.offsets[f] > adjacency.offsets[f + 1])
            throw Error(cat("face colours: adjacency offsets decrease at face ", f));
        for (uint32_t g : adjacency.of(f))
            if (g >= n) throw Error(cat("face colours: face ", f, ": neighbour ", g, " out of range (", n, " faces)"));
    }

    enum : uint8_t { kUnknown, kAssigned, kWaiting };
    std::vector<glm::vec3> out = colours;
    std::vector<uint8_t> state(n);
    for (size_t f = 0; f < n; ++f) state[f] = known[f] ? kAssigned : kUnknown;
    std::vector<uint32_t> ring, next;
    for (uint32_t f = 0; f < n; ++f) {
        if (state[f] != kUnknown) continue;
        const auto nb = adjacency.of(f);
        if (std::any_of(nb.begin(), nb.end(), [&](uint32_t g) { return state[g] == kAssigned; })) ring.push_back(f);
    }
    for (uint32_t f : ring) state[f] = kWaiting;
    std::vector<glm::vec3> values;
    while (!ring.empty()) {
        // A ring reads only the rings before it (kAssigned), never itself.
        values.assign(ring.size(), glm::vec3(0.0f));
        for (size_t k = 0; k < ring.size(); ++k) {
            int count = 0;
            for (uint32_t g : adjacency.of(ring[k]))
                if (state[g] == kAssigned) {
                    values[k] += out[g];
                    ++count;
                }
            values[k] /= static_cast<float>(count);
        }
        for (size_t k = 0; k < ring.size(); ++k) {
            out[ring[k]] = values[k];
            state[ring[k]] = kAssigned;
        }
        next.clear();
        for (uint32_t f : ring)
            for (uint32_t g : adjacency.of(f))
                if (state[g] == kUnknown) {
                    state[g] = kWaiting;
                    next.push_back(g);
                }
        std::sort(next.begin(), next.end());
        std::swap(ring, next);
    }
    for (size_t f = 0; f < n; ++f)
        if (state[f] == kUnknown) out[f] = fallback;
    return out;
}

}  // namespace vktex
