// Seam levelling (seam_levelling.h has the method). The file follows the
// steps: chart vertices, seam edges and their paired sample points, the
// global least-squares offsets, then the local blend.
#include "colour/seam_levelling.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <unordered_map>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "core/error.h"
#include "core/log.h"
#include "texel_sample_shared.h"
#include "texturing/atlas_fill.h"

namespace vktex {
namespace {

constexpr uint32_t kNone = 0xFFFFFFFFu;

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
constexpr int kMaxPointsPerEdge = 64;
constexpr double kGauge = 1e-4;         // pulls offsets no seam constrains to zero
constexpr size_t kMedianReach = 2;      // local blend: median over a point and 2 neighbours each way

glm::vec3 rgbOf(uint32_t texel) {
    return {float(texel & 0xFFu), float((texel >> 8) & 0xFFu), float((texel >> 16) & 0xFFu)};
}

uint32_t withRgb(uint32_t texel, glm::vec3 rgb) {
    auto byte = [](float v) { return uint32_t(std::clamp(std::floor(v + 0.5f), 0.0f, 255.0f)); };
    return byte(rgb.x) | (byte(rgb.y) << 8) | (byte(rgb.z) << 16) | (texel & 0xFF000000u);
}

bool sampled(uint32_t texel) { return (texel >> 24) >= kAlphaSampled; }
// Strict samples only measure seams: a lenient one lies next to an occlusion edge.
bool strictSample(uint32_t texel) { return (texel >> 24) > shader::kTexelLenientBase; }

void checkInput(const Mesh& mesh, const FaceAdjacency& adjacency, const ChartSet& charts, const AtlasRaster& raster,
                const std::vector<std::vector<uint32_t>>& pages, const SeamLevellingOptions& o) {
    const size_t faces = mesh.faces.size();
    if (adjacency.offsets.size() != faces + 1 || adjacency.weld.size() != mesh.positions.size())
        throw Error(cat("seam levelling: the face adjacency is for ", adjacency.offsets.size() - 1, " faces and ",
                        adjacency.weld.size(), " vertices; the mesh has ", faces, " and ", mesh.positions.size()));
    if (charts.chart_of_face.size() != faces || raster.faces.size() != faces)
        throw Error(cat("seam levelling: charts cover ", charts.chart_of_face.size(), " faces and the atlas raster ",
                        raster.faces.size(), "; the mesh has ", faces));
    if (pages.size() != raster.pages.size())
        throw Error(cat("seam levelling: ", pages.size(), " texel pages for ", raster.pages.size(), " atlas pages"));
    for (size_t k = 0; k < pages.size(); ++k)
        if (pages[k].size() != raster.pages[k].owner.size())
            throw Error(cat("seam levelling: page ", k, " has ", pages[k].size(), " texels; its owner map has ",
                            raster.pages[k].owner.size()));
    if (!(o.smoothness > 0.0 && std::isfinite(o.smoothness)))
        throw Error(cat("seam levelling: smoothness is ", o.smoothness, "; expected a finite value > 0"));
    if (o.band < 0 || o.band > 1024) throw Error(cat("seam levelling: band is ", o.band, "; expected 0 .. 1024 texels"));
    if (!(o.max_crease_degrees >= 0.0 && o.max_crease_degrees <= 90.0))
        throw Error(cat("seam levelling: max_crease_degrees is ", o.max_crease_degrees, "; expected 0 .. 90"));
    if (!(o.max_difference > 0.0)) throw Error(cat("seam levelling: max_difference is ", o.max_difference, "; expected > 0"));
    for (size_t f = 0; f < faces; ++f) {
        const uint32_t c = charts.chart_of_face[f];
        if (c != ChartSet::kNoChart && c >= charts.charts.size())
            throw Error(cat("seam levelling: face ", f, " is in chart ", c, "; there are ", charts.charts.size()));
        const uint32_t p = raster.faces[f].page;
        if (p != FaceTexels::kNoPage && p >= raster.pages.size())
            throw Error(cat("seam levelling: face ", f, " is on page ", p, "; there are ", raster.pages.size()));
    }
}

// Chart vertices: node of face corner (f, k), kNone for faces not in the atlas.
struct ChartVertices {
    std::vector<uint32_t> corner_node;  // 3 per face
    size_t count = 0;
};

bool inAtlas(const ChartSet& charts, const AtlasRaster& raster, size_t f) {
    return charts.chart_of_face[f] != ChartSet::kNoChart && raster.faces[f].page != FaceTexels::kNoPage;
}

ChartVertices chartVertices(const Mesh& mesh, const FaceAdjacency& adjacency, const ChartSet& charts,
                            const AtlasRaster& raster) {
    auto key = [&](size_t f, int k) {
        return (uint64_t(charts.chart_of_face[f]) << 32) | adjacency.weld[mesh.faces[f][k]];
    };
    std::vector<uint64_t> keys;
    keys.reserve(mesh.faces.size() * 3);
    for (size_t f = 0; f < mesh.faces.size(); ++f)
        if (inAtlas(charts, raster, f))
            for (int k = 0; k < 3; ++k) keys.push_back(key(f, k));
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    ChartVertices out;
    out.count = keys.size();
    out.corner_node.assign(mesh.faces.size() * 3, kNone);
    for (size_t f = 0; f < mesh.faces.size(); ++f)
        if (inAtlas(charts, raster, f))
            for (int k = 0; k < 3; ++k)
                out.corner_node[f * 3 + k] =
                    uint32_t(std::lower_bound(keys.begin(), keys.end(), key(f, k)) - keys.begin());
    return out;
}

// One side of a seam edge: the face, and its corners at the edge's two ends
// and opposite.
struct Side {
    uint32_t face = 0;
    int corner_a = 0, corner_b = 0, corner_c = 0;
};

struct SeamEdge {
    Side side[2];
};

// Mesh edges whose two faces lie in different charts, in ascending (face,
// neighbour) order. Faces with repeated welded corners have no proper edges
// and are skipped.
std::vector<SeamEdge> seamEdges(const Mesh& mesh, const FaceAdjacency& adjacency, const ChartSet& charts,
                                const AtlasRaster& raster, double min_cos, SeamLevellingReport& report) {
    std::vector<glm::dvec3> normals(mesh.faces.size(), glm::dvec3(0.0));
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
        const glm::uvec3& v = mesh.faces[f];
        const glm::dvec3 n = glm::cross(mesh.positions[v[1]] - mesh.positions[v[0]], mesh.positions[v[2]] - mesh.positions[v[0]]);
        const double len = glm::length(n);
        if (len > 0) normals[f] = n / len;
    }
    std::vector<SeamEdge> out;
    for (uint32_t f = 0; f < mesh.faces.size(); ++f) {
        if (!inAtlas(charts, raster, f)) continue;
        for (uint32_t g : adjacency.of(f)) {
            if (g <= f || !inAtlas(charts, raster, g) || charts.chart_of_face[g] == charts.chart_of_face[f]) continue;
            int shared_f[2], shared_g[2];
            if (!sharedEdge(mesh, adjacency, f, g, shared_f, shared_g)) continue;
            // A crease (a window reveal, a pilaster's side) is where colour
            // really changes: another surface, other shading. Only seams
            // across a smooth surface are levelled. Either winding.
            if (std::abs(glm::dot(normals[f], normals[g])) < min_cos) {
                ++report.crease_edges;
                continue;
            }
            SeamEdge e;
            e.side[0] = {f, shared_f[0], shared_f[1], 3 - shared_f[0] - shared_f[1]};
            e.side[1] = {g, shared_g[0], shared_g[1], 3 - shared_g[0] - shared_g[1]};
            out.push_back(e);
        }
    }
    return out;
}

// A point on a seam edge where both sides have a strictly sampled texel
// facing it: on each side the texel 0.75 texels straight into its face
// (perpendicular to the edge, at most half the face's height), interior
// texels of the side's chart only (a gutter texel beyond a crease holds
// whatever the extended plane meets, not this surface).
struct SeamPoint {
    uint32_t edge = 0;
    double t = 0;  // from corner a (0) to corner b (1)
    uint32_t page[2]{};
    uint32_t texel[2]{};  // texel indices in the pages
    glm::vec3 colour(int side, const std::vector<std::vector<uint32_t>>& pages) const {
        return rgbOf(pages[page[side]][texel[side]]);
    }
    glm::vec3 difference(const std::vector<std::vector<uint32_t>>& pages) const {
        return colour(1, pages) - colour(0, pages);
    }
};

constexpr double kInwardTexels = 0.75;

// Side s's texel at parameter t; false where there is none.
bool sideTexel(const ChartSet& charts, const AtlasRaster& raster, const std::vector<std::vector<uint32_t>>& pages,
               const Side& s, double t, SeamPoint& p, int side) {
    const FaceTexels& ft = raster.faces[s.face];
    const glm::dvec2 a = ft.corners[s.corner_a], b = ft.corners[s.corner_b], c = ft.corners[s.corner_c];
    const glm::dvec2 edge = b - a;
    const double len = std::sqrt(edge.x * edge.x + edge.y * edge.y);
    if (!(len > 1e-9)) return false;
    glm::dvec2 normal(-edge.y / len, edge.x / len);
    double height = glm::dot(normal, c - a);
    if (height < 0) normal = -normal, height = -height;
    const glm::dvec2 q = a + edge * t + normal * std::min(kInwardTexels, 0.5 * height);
    const AtlasPageMap& map = raster.pages[ft.page];
    const double x = std::floor(q.x), y = std::floor(q.y);
    if (!(x >= 0 && y >= 0 && x < map.width && y < map.height)) return false;
    const uint32_t i = uint32_t(y) * uint32_t(map.width) + uint32_t(x);
    const uint32_t own = map.owner[i];
    if (own == AtlasPageMap::kFree || map.gutter[i] ||
        charts.chart_of_face[own - 1] != charts.chart_of_face[s.face] || !strictSample(pages[ft.page][i]))
        return false;
    p.page[side] = ft.page;
    p.texel[side] = i;
    return true;
}

std::vector<SeamPoint> seamPoints(const ChartSet& charts, const AtlasRaster& raster,
                                  const std::vector<std::vector<uint32_t>>& pages, const std::vector<SeamEdge>& edges,
                                  double max_difference, size_t& outliers) {
    std::vector<SeamPoint> out;
    for (uint32_t e = 0; e < edges.size(); ++e) {
        double longest = 0;
        for (const Side& s : edges[e].side) {
            const FaceTexels& ft = raster.faces[s.face];
            const glm::dvec2 d = ft.corners[s.corner_b] - ft.corners[s.corner_a];
            longest = std::max(longest, std::sqrt(d.x * d.x + d.y * d.y));
        }
        const int n = std::clamp(int(std::ceil(longest)), 1, kMaxPointsPerEdge);
        for (int k = 0; k < n; ++k) {
            SeamPoint p;
            p.edge = e;
            p.t = (k + 0.5) / n;
            if (!sideTexel(charts, raster, pages, edges[e].side[0], p.t, p, 0) ||
                !sideTexel(charts, raster, pages, edges[e].side[1], p.t, p, 1))
                continue;
            const glm::vec3 d = p.difference(pages);
            if (double(std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)})) > max_difference)
                ++outliers;
            else
                out.push_back(p);
        }
    }
    return out;
}

// RMS over the points of the difference across the seam, levels.
double seamRms(const std::vector<SeamPoint>& points, const std::vector<std::vector<uint32_t>>& pages) {
    if (points.empty()) return 0;
    double sum = 0;
    for (const SeamPoint& p : points) {
        const glm::dvec3 d = glm::dvec3(p.difference(pages));
        sum += glm::dot(d, d) / 3.0;
    }
    return std::sqrt(sum / double(points.size()));
}

// Per face, the map from a page position to the barycentric weights of corners
// 1 and 2 (corner 0 takes the rest): w = m * (p - corner 0).
struct Barycentric {
    glm::dvec2 origin{0.0};
    glm::dmat2 m{0.0};
    bool valid = false;
    glm::dvec3 at(glm::dvec2 p) const {
        if (!valid) return {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};
        const glm::dvec2 w = m * (p - origin);
        glm::dvec3 b(1.0 - w.x - w.y, w.x, w.y);
        b = glm::clamp(b, 0.0, 1.0);
        return b / (b.x + b.y + b.z);
    }
};

Barycentric barycentricOf(const FaceTexels& ft) {
    Barycentric out;
    const glm::dvec2 e1 = ft.corners[1] - ft.corners[0], e2 = ft.corners[2] - ft.corners[0];
    const double det = e1.x * e2.y - e1.y * e2.x;
    out.origin = ft.corners[0];
    if (std::abs(det) > 1e-12) {
        out.m = glm::inverse(glm::dmat2(e1, e2));
        out.valid = true;
    }
    return out;
}

struct WeightedDifference {
    double weight = 0;
    glm::dvec3 d{0.0};
};

// Per channel, the weighted median of the differences (reorders `samples`).
glm::dvec3 weightedMedian(std::vector<WeightedDifference>& samples) {
    glm::dvec3 out(0.0);
    double total = 0;
    for (const WeightedDifference& s : samples) total += s.weight;
    for (int c = 0; c < 3; ++c) {
        std::sort(samples.begin(), samples.end(),
                  [c](const WeightedDifference& a, const WeightedDifference& b) { return a.d[c] < b.d[c]; });
        double below = 0;
        for (const WeightedDifference& s : samples) {
            below += s.weight;
            if (below >= 0.5 * total) {
                out[c] = s.d[c];
                break;
            }
        }
    }
    return out;
}

// Step 1: per chart vertex an RGB offset (levels).
std::vector<glm::dvec3> globalOffsets(const Mesh& mesh, const ChartVertices& nodes, const std::vector<SeamEdge>& edges,
                                      const std::vector<SeamPoint>& points,
                                      const std::vector<std::vector<uint32_t>>& pages, const SeamLevellingOptions& o,
                                      SeamLevellingReport& report) {
    // (lower node, higher node) -> the weighted differences (higher - lower)
    // of the points around it.
    std::map<std::pair<uint32_t, uint32_t>, std::vector<WeightedDifference>> pairs;
    for (const SeamPoint& p : points) {
        const SeamEdge& e = edges[p.edge];
        const glm::dvec3 d = glm::dvec3(p.difference(pages));
        for (int end = 0; end < 2; ++end) {
            const double w = end == 0 ? 1.0 - p.t : p.t;
            uint32_t n[2];
            for (int s = 0; s < 2; ++s) {
                const Side& side = e.side[s];
                n[s] = nodes.corner_node[side.face * 3 + (end == 0 ? side.corner_a : side.corner_b)];
            }
            const bool flip = n[0] > n[1];
            pairs[flip ? std::make_pair(n[1], n[0]) : std::make_pair(n[0], n[1])].push_back({w, flip ? -d : d});
        }
    }

    using Triplet = Eigen::Triplet<double>;
    std::vector<Triplet> triplets;
    const Eigen::Index n = Eigen::Index(nodes.count);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) triplets.emplace_back(i, i, kGauge);
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
        if (nodes.corner_node[f * 3] == kNone) continue;
        for (int k = 0; k < 3; ++k) {
            const Eigen::Index i = nodes.corner_node[f * 3 + k], j = nodes.corner_node[f * 3 + (k + 1) % 3];
            if (i == j) continue;
            triplets.emplace_back(i, i, o.smoothness);
            triplets.emplace_back(j, j, o.smoothness);
            triplets.emplace_back(i, j, -o.smoothness);
            triplets.emplace_back(j, i, -o.smoothness);
        }
    }
    for (auto& [key, samples] : pairs) {
        ++report.seam_pairs;
        // Want c_i + g_i = c_j + g_j: g_i - g_j = c_j - c_i, robustly (a
        // point across an edge of the texture says nothing about offsets).
        const glm::dvec3 d = weightedMedian(samples);
        const Eigen::Index i = key.first, j = key.second;
        triplets.emplace_back(i, i, 1.0);
        triplets.emplace_back(j, j, 1.0);
        triplets.emplace_back(i, j, -1.0);
        triplets.emplace_back(j, i, -1.0);
        for (int c = 0; c < 3; ++c) {
            rhs(i, c) += d[c];
            rhs(j, c) -= d[c];
        }
    }
    Eigen::SparseMatrix<double> system(n, n);
    system.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
    if (solver.info() != Eigen::Success) throw Error("seam levelling: factorising the offset system failed");
    const Eigen::MatrixXd g = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !g.allFinite()) throw Error("seam levelling: solving for the offsets failed");
    std::vector<glm::dvec3> out(nodes.count);
    for (Eigen::Index i = 0; i < n; ++i) {
        out[size_t(i)] = {g(i, 0), g(i, 1), g(i, 2)};
        report.max_offset = std::max({report.max_offset, std::abs(g(i, 0)), std::abs(g(i, 1)), std::abs(g(i, 2))});
    }
    return out;
}

// Adds each face's interpolated offsets to its sampled texels.
size_t applyOffsets(const ChartVertices& nodes, const AtlasRaster& raster, const std::vector<glm::dvec3>& offsets,
                    std::vector<std::vector<uint32_t>>& pages) {
    std::vector<Barycentric> bary(raster.faces.size());
    for (size_t f = 0; f < raster.faces.size(); ++f)
        if (nodes.corner_node[f * 3] != kNone) bary[f] = barycentricOf(raster.faces[f]);
    size_t changed = 0;
    for (size_t k = 0; k < pages.size(); ++k) {
        const AtlasPageMap& map = raster.pages[k];
        std::vector<uint32_t>& texels = pages[k];
        for (int y = 0; y < map.height; ++y) {
            for (int x = 0; x < map.width; ++x) {
                const size_t i = size_t(y) * size_t(map.width) + size_t(x);
                const uint32_t own = map.owner[i];
                if (own == AtlasPageMap::kFree || !sampled(texels[i])) continue;
                const size_t f = own - 1;
                if (nodes.corner_node[f * 3] == kNone) continue;
                const glm::dvec3 b = bary[f].at({x + 0.5, y + 0.5});
                const glm::dvec3 g = b.x * offsets[nodes.corner_node[f * 3]] +
                                     b.y * offsets[nodes.corner_node[f * 3 + 1]] +
                                     b.z * offsets[nodes.corner_node[f * 3 + 2]];
                const uint32_t before = texels[i];
                texels[i] = withRgb(before, rgbOf(before) + glm::vec3(g));
                changed += texels[i] != before;
            }
        }
    }
    return changed;
}

// Step 2: corrections feathered from the seam points into their charts.
size_t localBlend(const ChartSet& charts, const AtlasRaster& raster, const std::vector<SeamPoint>& points, int band,
                  std::vector<std::vector<uint32_t>>& pages) {
    struct Seed {
        uint32_t texel;
        glm::vec3 correction;
    };
    std::vector<std::vector<Seed>> seeds(pages.size());
    // Per point, the median residual of it and its neighbours on the same
    // edge: an isolated jump (an edge of the texture between the two sides'
    // texels) is content, not a colour difference. The window is symmetric
    // (narrower near the edge's ends), so a steady gradient passes unchanged.
    std::vector<glm::vec3> residual(points.size());
    for (size_t i = 0; i < points.size(); ++i) residual[i] = points[i].difference(pages);
    for (size_t i = 0; i < points.size(); ++i) {
        size_t reach = 0;
        while (reach < kMedianReach && i > reach && i + reach + 1 < points.size() &&
               points[i - reach - 1].edge == points[i].edge && points[i + reach + 1].edge == points[i].edge)
            ++reach;
        std::vector<WeightedDifference> window;
        for (size_t j = i - reach; j <= i + reach; ++j) window.push_back({1.0, glm::dvec3(residual[j])});
        const glm::vec3 half = 0.5f * glm::vec3(weightedMedian(window));
        seeds[points[i].page[0]].push_back({points[i].texel[0], half});
        seeds[points[i].page[1]].push_back({points[i].texel[1], -half});
    }
    size_t changed = 0;
    for (size_t k = 0; k < pages.size(); ++k) {
        if (seeds[k].empty()) continue;
        const AtlasPageMap& map = raster.pages[k];
        std::vector<uint32_t>& texels = pages[k];
        const uint32_t w = uint32_t(map.width), h = uint32_t(map.height);
        auto chartOf = [&](uint32_t i) { return charts.chart_of_face[map.owner[i] - 1]; };
        struct Value {
            glm::vec3 sum{0.0f};
            int count = 0;
            int ring = 0;
        };
        std::unordered_map<uint32_t, Value> reached;
        std::vector<uint32_t> frontier;
        std::stable_sort(seeds[k].begin(), seeds[k].end(),
                         [](const Seed& a, const Seed& b) { return a.texel < b.texel; });
        for (const Seed& s : seeds[k]) {
            Value& v = reached[s.texel];
            v.sum += s.correction;
            if (v.count++ == 0) frontier.push_back(s.texel);
        }
        for (int ring = 1; ring <= band && !frontier.empty(); ++ring) {
            std::vector<uint32_t> next;
            for (uint32_t i : frontier) {
                const uint32_t x = i % w, y = i / w;
                const uint32_t chart = chartOf(i);
                auto consider = [&](uint32_t j) {
                    if (map.owner[j] == AtlasPageMap::kFree || !sampled(texels[j]) || chartOf(j) != chart) return;
                    if (reached.count(j) == 0) next.push_back(j);
                };
                if (x > 0) consider(i - 1);
                if (x + 1 < w) consider(i + 1);
                if (y > 0) consider(i - w);
                if (y + 1 < h) consider(i + w);
            }
            std::sort(next.begin(), next.end());
            next.erase(std::unique(next.begin(), next.end()), next.end());
            // Each new texel: the mean correction of its neighbours reached
            // before this ring (read before any of this ring is added).
            std::vector<Value> values(next.size());
            for (size_t n = 0; n < next.size(); ++n) {
                const uint32_t j = next[n], x = j % w, y = j / w;
                const uint32_t chart = chartOf(j);
                auto take = [&](uint32_t i) {
                    const auto it = reached.find(i);
                    if (it == reached.end() || chartOf(i) != chart) return;
                    values[n].sum += it->second.sum / float(it->second.count);
                    ++values[n].count;
                };
                if (x > 0) take(j - 1);
                if (x + 1 < w) take(j + 1);
                if (y > 0) take(j - w);
                if (y + 1 < h) take(j + w);
                values[n].ring = ring;
            }
            for (size_t n = 0; n < next.size(); ++n) reached[next[n]] = values[n];
            frontier = std::move(next);
        }
        // Apply in texel order (the map's iteration order is not fixed).
        std::vector<uint32_t> order;
        order.reserve(reached.size());
        for (const auto& entry : reached) order.push_back(entry.first);
        std::sort(order.begin(), order.end());
        for (uint32_t i : order) {
            const Value& v = reached[i];
            const float fade = 1.0f - float(v.ring) / float(band + 1);
            const uint32_t before = texels[i];
            texels[i] = withRgb(before, rgbOf(before) + v.sum / float(v.count) * fade);
            changed += texels[i] != before;
        }
    }
    return changed;
}

}  // namespace

void levelSeams(const Mesh& mesh, const FaceAdjacency& adjacency, const ChartSet& charts, const AtlasRaster& raster,
                std::vector<std::vector<uint32_t>>& page_texels, const SeamLevellingOptions& options,
                SeamLevellingReport* report_out) {
    checkInput(mesh, adjacency, charts, raster, page_texels, options);
    const auto t0 = std::chrono::steady_clock::now();
    SeamLevellingReport report;
    const ChartVertices nodes = chartVertices(mesh, adjacency, charts, raster);
    report.chart_vertices = nodes.count;
    const std::vector<SeamEdge> edges = seamEdges(mesh, adjacency, charts, raster,
                                                  std::cos(options.max_crease_degrees * 3.14159265358979323846 / 180.0),
                                                  report);
    report.seam_edges = edges.size();
    report.seam_length = seamLength(mesh, adjacency, charts.chart_of_face, ChartSet::kNoChart);
    const std::vector<SeamPoint> points =
        seamPoints(charts, raster, page_texels, edges, options.max_difference, report.outlier_points);
    report.seam_points = points.size();
    report.rms_before = seamRms(points, page_texels);
    report.rms_after_global = report.rms_before;
    log::debug(cat("seam levelling: ", edges.size(), " seam edges, ", points.size(), " points, ", msSince(t0), " ms"));
    if (options.global && !points.empty()) {
        const std::vector<glm::dvec3> offsets = globalOffsets(mesh, nodes, edges, points, page_texels, options, report);
        log::debug(cat("seam levelling: offsets of ", nodes.count, " chart vertices solved, ", msSince(t0), " ms"));
        report.texels_global = applyOffsets(nodes, raster, offsets, page_texels);
        report.rms_after_global = seamRms(points, page_texels);
        log::debug(cat("seam levelling: offsets applied, ", msSince(t0), " ms"));
    }
    report.rms_after_local = report.rms_after_global;
    if (options.local && !points.empty()) {
        report.texels_local = localBlend(charts, raster, points, options.band, page_texels);
        report.rms_after_local = seamRms(points, page_texels);
        log::debug(cat("seam levelling: local blend done, ", msSince(t0), " ms"));
    }
    if (report_out) *report_out = report;
}

}  // namespace vktex
