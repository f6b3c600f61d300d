// Skyline packing of chart rectangles, tallest first.
//
// Sorted by decreasing height, rectangles first line up along the top of the
// page like shelves; each later one goes to the lowest row where it fits on
// the first page with room (bottom-left rule, the page's top being its
// "bottom"), so shorter rectangles stack into the room beside taller ones.
// A rectangle that fits no open page opens a new one.
#include "atlas/chart_packing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace vktex {
namespace {

constexpr int kMinPageSide = 64;
// Fill the packer reaches on typical chart mixes; used to size the page width
// when everything fits one page, so a small model's page comes out roughly
// square instead of a page_side-wide strip.
constexpr double kExpectedFill = 0.8;
// Marks the flat region among the items (after every chart index).
constexpr uint32_t kFlatItem = std::numeric_limits<uint32_t>::max();

struct Item {
    int w = 0, h = 0;
    uint32_t index = 0;  // chart index, or kFlatItem
};

// One page's skyline: for every column, the first row not yet taken, kept as
// runs of columns at equal height, left to right. A rectangle goes where its
// top edge would be highest (lowest row), leftmost among equals: short
// rectangles fill the room beside taller ones instead of leaving it empty.
class Page {
public:
    Page(int width, int side) : side_(side) { runs_.push_back({0, width, 0}); }

    // The rectangle's top-left texel, or false when it fits nowhere on the page.
    bool place(int w, int h, glm::ivec2& at) {
        if (lowest_ + h > side_) return false;  // no room anywhere for this height
        const int width = runs_.back().x + runs_.back().w;
        int best_y = side_ - h + 1;  // first row that no longer fits
        size_t best = runs_.size();
        for (size_t i = 0; i < runs_.size() && runs_[i].x + w <= width; ++i) {
            if (runs_[i].y >= best_y) continue;
            // The rectangle rests on the highest run it spans.
            int y = 0;
            for (size_t j = i; j < runs_.size() && runs_[j].x < runs_[i].x + w && y < best_y; ++j)
                y = std::max(y, runs_[j].y);
            if (y < best_y) {
                best_y = y;
                best = i;
            }
        }
        if (best == runs_.size()) return false;
        at = {runs_[best].x, best_y};
        cover(best, w, best_y + h);
        return true;
    }

private:
    struct Run {
        int x, w, y;
    };

    // Raises columns [runs_[first].x, + w) to row `top`.
    void cover(size_t first, int w, int top) {
        const int begin = runs_[first].x, end = begin + w;
        size_t last = first;  // one past the runs fully covered
        while (last < runs_.size() && runs_[last].x + runs_[last].w <= end) ++last;
        if (last < runs_.size() && runs_[last].x < end) {  // partly covered: keep its right part
            runs_[last].w -= end - runs_[last].x;
            runs_[last].x = end;
        }
        const auto at = runs_.begin() + static_cast<std::ptrdiff_t>(first);
        runs_.erase(at, runs_.begin() + static_cast<std::ptrdiff_t>(last));
        runs_.insert(at, Run{begin, w, top});
        // Neighbours at the same height become one run.
        if (first + 1 < runs_.size() && runs_[first + 1].y == top) {
            runs_[first].w += runs_[first + 1].w;
            runs_.erase(runs_.begin() + static_cast<std::ptrdiff_t>(first + 1));
        }
        if (first > 0 && runs_[first - 1].y == top) {
            runs_[first - 1].w += runs_[first].w;
            runs_.erase(runs_.begin() + static_cast<std::ptrdiff_t>(first));
        }
        lowest_ = side_;
        for (const Run& r : runs_) lowest_ = std::min(lowest_, r.y);
    }

    int side_;
    int lowest_ = 0;  // the lowest row of the skyline
    std::vector<Run> runs_;
};

int roundUp(int v, int a) { return (v + a - 1) / a * a; }

void checkOptions(const PackOptions& o) {
    if (o.page_side < kMinPageSide || o.page_side > kMaxPageSide)
        throw Error(cat("atlas packing: page_side: expected ", kMinPageSide, " .. ", kMaxPageSide, " texels, got ",
                        o.page_side));
    if (o.gutter < 1 || o.gutter > o.page_side / 4)
        throw Error(cat("atlas packing: gutter: expected 1 .. ", o.page_side / 4, " texels (page_side / 4), got ",
                        o.gutter));
}

// The chart's rectangle (gutter included) and scale; counts a downscale.
Item chartItem(const Chart& chart, uint32_t index, int side, int gutter, double& scale, size_t& downscaled) {
    const glm::dvec2 extent = chart.uv_max - chart.uv_min;
    if (!std::isfinite(chart.uv_min.x) || !std::isfinite(chart.uv_min.y) || !std::isfinite(chart.uv_max.x) ||
        !std::isfinite(chart.uv_max.y) || extent.x < 0 || extent.y < 0)
        throw Error(cat("atlas packing: chart ", index, ": expected finite UV bounds with uv_min <= uv_max, got (",
                        chart.uv_min.x, ", ", chart.uv_min.y, ") .. (", chart.uv_max.x, ", ", chart.uv_max.y, ")"));
    const int room = side - 2 * gutter;  // interior texels a page can hold
    scale = 1.0;
    if (extent.x > room || extent.y > room) {
        scale = room / std::max(extent.x, extent.y);
        ++downscaled;
    }
    // Whole texels covering [0, extent * scale]; at least one, so a chart of a
    // single degenerate face still has the texel its centroid falls in.
    auto texels = [&](double e) { return std::clamp(static_cast<int>(std::ceil(e * scale)), 1, room); };
    return {texels(extent.x) + 2 * gutter, texels(extent.y) + 2 * gutter, index};
}

// Width the skyline may use: the whole page, unless everything fits one page
// with room to spare (then about the side of a square holding it).
int packWidth(const std::vector<Item>& items, int side) {
    double area = 0;
    int widest = 0;
    for (const Item& it : items) {
        area += static_cast<double>(it.w) * it.h;
        widest = std::max(widest, it.w);
    }
    const double square = std::ceil(std::sqrt(area / kExpectedFill));
    if (square >= side) return side;
    return std::min(side, std::max(widest, roundUp(static_cast<int>(square), kPageAlign)));
}

struct Spot {
    uint32_t page = 0;
    glm::ivec2 at{0};
};

// Per item, where it goes: the first page with room, else a new page.
std::vector<Spot> packItems(const std::vector<Item>& items, int width, int side, size_t& page_count) {
    std::vector<Page> pages;
    std::vector<Spot> spots(items.size());
    for (size_t k = 0; k < items.size(); ++k) {
        Spot& s = spots[k];
        while (s.page < pages.size() && !pages[s.page].place(items[k].w, items[k].h, s.at)) ++s.page;
        if (s.page == pages.size()) {
            pages.emplace_back(width, side);
            pages.back().place(items[k].w, items[k].h, s.at);  // a rectangle always fits an empty page
        }
    }
    page_count = pages.size();
    return spots;
}

}  // namespace

AtlasLayout packCharts(const ChartSet& charts, const PackOptions& options) {
    checkOptions(options);
    const int side = options.page_side / kPageAlign * kPageAlign;
    const int g = options.gutter;
    if (charts.charts.size() >= kFlatItem)
        throw Error(cat("atlas packing: expected fewer than ", kFlatItem, " charts, got ", charts.charts.size()));
    AtlasLayout layout;
    layout.gutter = g;
    layout.placements.resize(charts.charts.size());

    std::vector<Item> items;
    items.reserve(charts.charts.size() + 1);
    for (uint32_t c = 0; c < charts.charts.size(); ++c)
        items.push_back(chartItem(charts.charts[c], c, side, g, layout.placements[c].scale, layout.downscaled_charts));

    if (options.flat_blocks > 0) {
        const size_t room_blocks = static_cast<size_t>((side - 2 * g) / kFlatBlockSide);
        // kFlatColumns when the page is that wide; more columns only when
        // that many rows would not fit.
        size_t columns = std::min<size_t>(kFlatColumns, room_blocks);
        if ((options.flat_blocks + columns - 1) / columns > room_blocks)
            columns = (options.flat_blocks + room_blocks - 1) / room_blocks;
        if (columns > room_blocks)
            throw Error(cat("atlas packing: flat region of ", options.flat_blocks, " blocks (faces no photo sees): ",
                            "expected at most ", room_blocks * room_blocks, " to fit a page of side ", side,
                            "; raise page_side"));
        const size_t rows = (options.flat_blocks + columns - 1) / columns;
        const size_t used_columns = std::min(columns, options.flat_blocks);
        layout.flat_columns = columns;
        items.push_back({static_cast<int>(used_columns) * kFlatBlockSide + 2 * g,
                         static_cast<int>(rows) * kFlatBlockSide + 2 * g, kFlatItem});
    }

    // Order (height desc, width desc, index asc) as one 64-bit key: sides are
    // at most kMaxPageSide < 2^16, indices 32 bits.
    constexpr uint64_t kSideMax = 0xFFFF;
    std::vector<uint64_t> keys(items.size());
    for (size_t k = 0; k < items.size(); ++k)
        keys[k] = (kSideMax - static_cast<uint64_t>(items[k].h)) << 48 |
                  (kSideMax - static_cast<uint64_t>(items[k].w)) << 32 | items[k].index;
    std::sort(keys.begin(), keys.end());
    for (size_t k = 0; k < items.size(); ++k)
        items[k] = {static_cast<int>(kSideMax - (keys[k] >> 32 & kSideMax)),
                    static_cast<int>(kSideMax - (keys[k] >> 48)), static_cast<uint32_t>(keys[k])};

    int width = packWidth(items, side);
    size_t page_count = 0;
    std::vector<Spot> spots = packItems(items, width, side, page_count);
    if (page_count > 1 && width < side) {
        // The narrow width was a guess for a single page; more pages get all of it.
        width = side;
        spots = packItems(items, width, side, page_count);
    }
    std::vector<glm::ivec2> used(page_count, glm::ivec2(0));  // per page, extent of its rectangles
    double rect_area = 0;
    for (size_t k = 0; k < items.size(); ++k) {
        const Item& it = items[k];
        const Spot& s = spots[k];
        used[s.page] = glm::max(used[s.page], s.at + glm::ivec2(it.w, it.h));
        rect_area += static_cast<double>(it.w) * it.h;
        if (it.index == kFlatItem) {
            layout.flat_page = s.page;
            layout.flat_min = s.at + g;
            continue;
        }
        ChartPlacement& pl = layout.placements[it.index];
        pl.page = s.page;
        pl.rect_min = s.at;
        pl.rect_size = {it.w, it.h};
        pl.origin = glm::dvec2(s.at + g) - charts.charts[it.index].uv_min * pl.scale;
    }

    double page_area = 0;
    for (const glm::ivec2& u : used) {
        layout.page_sizes.emplace_back(roundUp(u.x, kPageAlign), roundUp(u.y, kPageAlign));
        page_area += static_cast<double>(layout.page_sizes.back().x) * layout.page_sizes.back().y;
    }
    layout.fill_ratio = page_area > 0 ? rect_area / page_area : 0.0;
    return layout;
}

}  // namespace vktex
