// CPU rasterization of the charts into owner maps.
//
// Corners are snapped to a 1/kSubSteps texel grid and edge functions are
// evaluated in 64-bit integers: exact, so two faces sharing an edge evaluate
// exactly opposite values on it, and a texel centre on that edge is inside
// both (the first face in chart order takes it) and never in a crack between
// them. Each face walks the rows of its bounding box (clipped to its chart's
// rectangle) with incrementally updated edge functions, each row's span of
// inside texels solved from them directly.
#include "atlas/atlas_raster.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <map>
#include <queue>
#include <thread>
#include <utility>

#include "core/error.h"
#include "core/huge_pages.h"

namespace vktex {
namespace {

static_assert(AtlasPageMap::kFree == 0, "owner maps start zeroed");
constexpr int64_t kSubSteps = 256;  // sub-texel grid: 1/256 texel moves a corner by < 0.002 texel
constexpr int64_t kHalfTexel = kSubSteps / 2;
// Corners must lie within this many texels of a page: keeps every product
// of the edge functions far below 2^63 (coordinates < 2^25 sub-steps).
constexpr double kMaxCorner = 4.0 * kMaxPageSide;

// Neighbour order of the gutter rule: left, right, up, down, then the
// diagonals in row-major order (up-left, up-right, down-left, down-right).
constexpr int kNeighbourDx[8] = {-1, 1, 0, 0, -1, 1, -1, 1};
constexpr int kNeighbourDy[8] = {0, 0, -1, 1, -1, -1, 1, 1};

// Owner value of a free texel queued for the current gutter ring (never a
// face: face indices stay below 2^32 - 1).
constexpr uint32_t kQueued = 0xFFFFFFFFu;
// Charts a thread must have before the raster is split in two.
constexpr size_t kParallelMinCharts = 64;

struct Fixed {
    int64_t x = 0, y = 0;
};

int64_t floorDiv(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// The clipped rectangle a chart may write: [x0, x1) x [y0, y1) of its page.
struct Clip {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

struct ChartContext {
    AtlasPageMap* map = nullptr;
    Clip clip;
    uint32_t chart = 0;
};

// Marks the texels whose centres lie in the triangle (or on its edges) that
// are still free; returns whether the face took any.
bool coverFace(const ChartContext& ctx, uint32_t face, const std::array<glm::dvec2, 3>& corners) {
    std::array<Fixed, 3> v;
    for (int k = 0; k < 3; ++k)
        v[k] = {std::llround(corners[k].x * kSubSteps), std::llround(corners[k].y * kSubSteps)};
    const int64_t area2 = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
    if (area2 == 0) return false;  // degenerate after snapping: left to the centroid rule
    if (area2 < 0) std::swap(v[1], v[2]);  // either winding: make the interior positive

    const int64_t min_x = std::min({v[0].x, v[1].x, v[2].x}), max_x = std::max({v[0].x, v[1].x, v[2].x});
    const int64_t min_y = std::min({v[0].y, v[1].y, v[2].y}), max_y = std::max({v[0].y, v[1].y, v[2].y});
    // Texels whose centre i * kSubSteps + kHalfTexel lies in [min, max].
    const int i0 = static_cast<int>(std::max<int64_t>(ctx.clip.x0, -floorDiv(kHalfTexel - min_x, kSubSteps)));
    const int i1 = static_cast<int>(std::min<int64_t>(ctx.clip.x1 - 1, floorDiv(max_x - kHalfTexel, kSubSteps)));
    const int j0 = static_cast<int>(std::max<int64_t>(ctx.clip.y0, -floorDiv(kHalfTexel - min_y, kSubSteps)));
    const int j1 = static_cast<int>(std::min<int64_t>(ctx.clip.y1 - 1, floorDiv(max_y - kHalfTexel, kSubSteps)));
    if (i0 > i1 || j0 > j1) return false;

    // Edge k runs from v[k] to v[k+1]; E_k(p) = cross(v[k+1] - v[k], p - v[k]) >= 0 inside.
    int64_t step_x[3], step_y[3], row_start[3];  // per texel step in x, in y; value at (i0, j0)
    const int64_t px = i0 * kSubSteps + kHalfTexel, py = j0 * kSubSteps + kHalfTexel;
    for (int k = 0; k < 3; ++k) {
        const Fixed& a = v[k];
        const Fixed& b = v[(k + 1) % 3];
        step_x[k] = -(b.y - a.y) * kSubSteps;
        step_y[k] = (b.x - a.x) * kSubSteps;
        row_start[k] = (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
    }
    const uint32_t code = face + 1;
    const int w = ctx.map->width;
    const int64_t last = i1 - i0;
    bool took = false;
    for (int j = j0; j <= j1; ++j) {
        // Along the row E_k(i0 + t) = row_start[k] + t * step_x[k]: each edge
        // bounds t from one side; exact integer division gives the span.
        int64_t t_min = 0, t_max = last;
        for (int k = 0; k < 3; ++k) {
            const int64_t r = row_start[k], s = step_x[k];
            if (s > 0) {
                if (r < 0) t_min = std::max(t_min, (-r + s - 1) / s);
            } else if (s < 0) {
                t_max = r < 0 ? -1 : std::min(t_max, r / -s);
            } else if (r < 0) {
                t_max = -1;
            }
            row_start[k] += step_y[k];
        }
        uint32_t* row = ctx.map->owner.data() + static_cast<size_t>(j) * w + i0;
        for (int64_t t = t_min; t <= t_max; ++t) {
            if (row[t] == AtlasPageMap::kFree) {
                row[t] = code;
                took = true;
            }
        }
    }
    return took;
}

// The owner a free texel takes as gutter: that of its first neighbour (in the
// fixed order) owned by a face of this chart; kFree if none.
uint32_t gutterOwner(const ChartContext& ctx, const std::vector<uint32_t>& chart_of_face, int x, int y) {
    for (int n = 0; n < 8; ++n) {
        const int nx = x + kNeighbourDx[n], ny = y + kNeighbourDy[n];
        if (!ctx.clip.contains(nx, ny)) continue;
        const uint32_t o = ctx.map->owner[static_cast<size_t>(ny) * ctx.map->width + nx];
        if (o != AtlasPageMap::kFree && o != kQueued && chart_of_face[o - 1] == ctx.chart) return o;
    }
    return AtlasPageMap::kFree;
}

// Gutter rings: each reads the owners as the previous ring left them. The
// texels given as gutter are appended to `gutter` (their page's bits are set
// by the caller: a bit vector's words are shared with neighbouring charts).
void growGutter(const ChartContext& ctx, const std::vector<uint32_t>& chart_of_face, int rings,
                std::vector<size_t>& gutter) {
    // A texel is marked kQueued when it is queued for its ring; its owner is
    // set once the whole ring is found (each ring reads the owners as the last
    // one left them, and gutterOwner skips queued texels). So a texel already
    // marked is not queued twice.
    AtlasPageMap& m = *ctx.map;
    std::vector<std::pair<size_t, uint32_t>> ring, next;
    for (int r = 0; r < rings; ++r) {
        next.clear();
        auto consider = [&](int x, int y) {
            const size_t idx = static_cast<size_t>(y) * m.width + x;
            if (m.owner[idx] != AtlasPageMap::kFree) return;
            const uint32_t o = gutterOwner(ctx, chart_of_face, x, y);
            if (o == AtlasPageMap::kFree) return;
            m.owner[idx] = kQueued;
            next.emplace_back(idx, o);
        };
        if (r == 0) {
            for (int y = ctx.clip.y0; y < ctx.clip.y1; ++y)
                for (int x = ctx.clip.x0; x < ctx.clip.x1; ++x) consider(x, y);
        } else {
            // Only neighbours of the last ring can have become adjacent to an owner.
            for (const auto& [idx, o] : ring) {
                const int x = static_cast<int>(idx % m.width), y = static_cast<int>(idx / m.width);
                for (int n = 0; n < 8; ++n) {
                    const int nx = x + kNeighbourDx[n], ny = y + kNeighbourDy[n];
                    if (ctx.clip.contains(nx, ny)) consider(nx, ny);
                }
            }
        }
        for (const auto& [idx, o] : next) {
            m.owner[idx] = o;
            gutter.push_back(idx);
        }
        if (next.empty()) break;
        std::swap(ring, next);
    }
}

void checkInput(const ChartSet& charts, const AtlasLayout& layout, int gutter) {
    if (gutter < 0 || gutter > layout.gutter)
        throw Error(cat("atlas raster: gutter: expected 0 .. ", layout.gutter, " rings (the layout's gutter), got ",
                        gutter));
    if (layout.placements.size() != charts.charts.size())
        throw Error(cat("atlas raster: expected one placement per chart (", charts.charts.size(), "), got ",
                        layout.placements.size()));
    if (charts.face_uv.size() != charts.chart_of_face.size())
        throw Error(cat("atlas raster: expected face UVs for every face (", charts.chart_of_face.size(), "), got ",
                        charts.face_uv.size()));
    for (size_t p = 0; p < layout.page_sizes.size(); ++p) {
        const glm::ivec2 s = layout.page_sizes[p];
        if (s.x < 0 || s.y < 0 || s.x > kMaxPageSide || s.y > kMaxPageSide)
            throw Error(cat("atlas raster: page ", p, ": expected a size within 0 .. ", kMaxPageSide, ", got ", s.x,
                            " x ", s.y));
    }
    for (size_t c = 0; c < charts.charts.size(); ++c) {
        const ChartPlacement& pl = layout.placements[c];
        if (pl.page >= layout.page_sizes.size())
            throw Error(cat("atlas raster: chart ", c, ": expected a page below ", layout.page_sizes.size(), ", got ",
                            pl.page));
        if (!std::isfinite(pl.scale) || !std::isfinite(pl.origin.x) || !std::isfinite(pl.origin.y))
            throw Error(cat("atlas raster: chart ", c, ": expected a finite scale and origin"));
        for (uint32_t f : charts.charts[c].faces) {
            if (f >= charts.chart_of_face.size() || charts.chart_of_face[f] != c)
                throw Error(cat("atlas raster: chart ", c, ": face ", f, " is not a face of this chart (",
                                charts.chart_of_face.size(), " faces)"));
        }
    }
}

// Whether the clipped rectangles of the charts on each page are pairwise
// disjoint (the packer places them so; the parallel raster relies on it). A
// sweep down the page: the rectangles met so far that reach below the new
// one's top are the active ones, disjoint in x, kept ordered by x0.
bool clipsDisjoint(const std::vector<Clip>& clips, const std::vector<uint32_t>& page_of, size_t pages) {
    std::vector<std::vector<uint32_t>> on_page(pages);
    for (uint32_t c = 0; c < clips.size(); ++c)
        if (clips[c].x0 < clips[c].x1 && clips[c].y0 < clips[c].y1) on_page[page_of[c]].push_back(c);
    for (std::vector<uint32_t>& list : on_page) {
        std::sort(list.begin(), list.end(), [&](uint32_t a, uint32_t b) { return clips[a].y0 < clips[b].y0; });
        std::map<int, int> active;  // x0 -> x1
        using Bottom = std::pair<int, int>;  // (y1, x0)
        std::priority_queue<Bottom, std::vector<Bottom>, std::greater<Bottom>> bottoms;
        for (uint32_t c : list) {
            const Clip& r = clips[c];
            while (!bottoms.empty() && bottoms.top().first <= r.y0) {
                active.erase(bottoms.top().second);
                bottoms.pop();
            }
            auto next = active.lower_bound(r.x0);
            if (next != active.end() && next->first < r.x1) return false;
            if (next != active.begin() && std::prev(next)->second > r.x0) return false;
            active.emplace(r.x0, r.x1);
            bottoms.emplace(r.y1, r.x0);
        }
    }
    return true;
}

// What one thread's charts leave for the caller to combine.
struct ChartsDone {
    std::vector<std::vector<size_t>> gutter;  // per page, texels given as gutter
    size_t faces_without_texel = 0;
};

}  // namespace

AtlasRaster rasterizeAtlas(const ChartSet& charts, const AtlasLayout& layout, int gutter) {
    checkInput(charts, layout, gutter);
    AtlasRaster out;
    out.pages.resize(layout.page_sizes.size());
    for (size_t p = 0; p < out.pages.size(); ++p) {
        AtlasPageMap& m = out.pages[p];
        m.width = layout.page_sizes[p].x;
        m.height = layout.page_sizes[p].y;
        assignZerosHugePages(m.owner, static_cast<size_t>(m.width) * m.height);  // kFree == 0
        m.gutter.assign(m.owner.size(), false);
    }
    out.faces.resize(charts.chart_of_face.size());

    const size_t chart_count = charts.charts.size();
    std::vector<Clip> clips(chart_count);
    std::vector<uint32_t> page_of(chart_count);
    for (size_t c = 0; c < chart_count; ++c) {
        const ChartPlacement& pl = layout.placements[c];
        const AtlasPageMap& m = out.pages[pl.page];
        clips[c] = {std::max(pl.rect_min.x, 0), std::max(pl.rect_min.y, 0),
                    std::min(pl.rect_min.x + pl.rect_size.x, m.width), std::min(pl.rect_min.y + pl.rect_size.y, m.height)};
        page_of[c] = pl.page;
    }

    // One chart: its faces, the centroid rule for those that took no texel,
    // its gutter rings. It writes only inside its own rectangle.
    auto rasterChart = [&](uint32_t c, ChartsDone& done, std::vector<uint32_t>& orphans) {
        const Chart& chart = charts.charts[c];
        const ChartPlacement& pl = layout.placements[c];
        ChartContext ctx;
        ctx.map = &out.pages[pl.page];
        ctx.chart = c;
        ctx.clip = clips[c];
        orphans.clear();
        for (uint32_t f : chart.faces) {
            FaceTexels& ft = out.faces[f];
            ft.page = pl.page;
            for (int k = 0; k < 3; ++k) {
                ft.corners[k] = layout.pageTexel(pl, charts.face_uv[f][k]);
                const glm::dvec2 q = ft.corners[k];
                if (!(std::abs(q.x) <= kMaxCorner && std::abs(q.y) <= kMaxCorner))
                    throw Error(cat("atlas raster: face ", f, " corner ", k,
                                    ": expected a finite page position within ", kMaxCorner, " texels, got (", q.x,
                                    ", ", q.y, ")"));
            }
            if (!coverFace(ctx, f, ft.corners)) orphans.push_back(f);
        }
        // Centroid rule, after the whole chart so no face loses a covered texel to it.
        for (uint32_t f : orphans) {
            const auto& q = out.faces[f].corners;
            const glm::dvec2 centroid = (q[0] + q[1] + q[2]) / 3.0;
            const int x = static_cast<int>(std::floor(centroid.x)), y = static_cast<int>(std::floor(centroid.y));
            uint32_t* texel = ctx.clip.contains(x, y) ? &ctx.map->owner[static_cast<size_t>(y) * ctx.map->width + x]
                                                      : nullptr;
            if (texel && *texel == AtlasPageMap::kFree)
                *texel = f + 1;
            else
                ++done.faces_without_texel;
        }
        if (gutter > 0) growGutter(ctx, charts.chart_of_face, gutter, done.gutter[pl.page]);
    };
    auto rasterCharts = [&](uint32_t first, uint32_t last, ChartsDone& done) {
        done.gutter.resize(out.pages.size());
        std::vector<uint32_t> orphans;  // faces of the current chart that took no texel
        for (uint32_t c = first; c < last; ++c) rasterChart(c, done, orphans);
    };

    // Charts write only inside their rectangles, so where those are disjoint
    // two threads can take half the charts each (split by rectangle area) and
    // the owners are the same as one thread's; the gutter bits, whose words
    // neighbouring charts share, are set afterwards.
    std::array<ChartsDone, 2> done;
    const bool parallel = std::thread::hardware_concurrency() > 1 && chart_count >= 2 * kParallelMinCharts &&
                          clipsDisjoint(clips, page_of, out.pages.size());
    if (parallel) {
        double total = 0;
        for (const Clip& r : clips) total += double(r.x1 - r.x0) * double(r.y1 - r.y0);
        uint32_t split = 0;
        for (double area = 0; split < chart_count && area < total / 2; ++split)
            area += double(clips[split].x1 - clips[split].x0) * double(clips[split].y1 - clips[split].y0);
        split = static_cast<uint32_t>(std::clamp<size_t>(split, kParallelMinCharts, chart_count - kParallelMinCharts));
        std::future<void> second = std::async(std::launch::async, [&] {
            rasterCharts(split, static_cast<uint32_t>(chart_count), done[1]);
        });
        rasterCharts(0, split, done[0]);
        second.get();
    } else {
        rasterCharts(0, static_cast<uint32_t>(chart_count), done[0]);
    }
    for (const ChartsDone& d : done) {
        out.faces_without_texel += d.faces_without_texel;
        for (size_t p = 0; p < d.gutter.size(); ++p)
            for (size_t idx : d.gutter[p]) out.pages[p].gutter[idx] = true;
    }
    return out;
}

}  // namespace vktex
