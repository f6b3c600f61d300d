#include "atlas/mesh_adjacency.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>

#include "core/error.h"

namespace vktex {
namespace {

// One face's side, keyed by its welded end points (lo < hi); `lo` is implied
// by the bucket the record sits in.
struct Side {
    uint32_t hi = 0;
    uint32_t face = 0;
};

bool sideLess(const Side& a, const Side& b) { return a.hi != b.hi ? a.hi < b.hi : a.face < b.face; }

void validate(const Mesh& mesh) {
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
        const glm::dvec3& p = mesh.positions[v];
        if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
            throw Error(cat("face adjacency: vertex ", v, " has a non-finite coordinate (", p.x, ", ", p.y, ", ", p.z,
                            "); expected finite positions"));
    }
    for (size_t f = 0; f < mesh.faces.size(); ++f)
        for (int c = 0; c < 3; ++c)
            if (mesh.faces[f][c] >= mesh.positions.size())
                throw Error(cat("face adjacency: face ", f, " corner ", c, " is vertex ", mesh.faces[f][c],
                                "; expected < ", mesh.positions.size(), " (the vertex count)"));
}

// Per vertex, the id of its position: vertices at exactly the same position
// share one id (ids ascend with the lexicographic order of positions).
std::vector<uint32_t> weldPositions(const std::vector<glm::dvec3>& positions, uint32_t& id_count) {
    std::vector<uint32_t> order(positions.size());
    std::iota(order.begin(), order.end(), 0u);
    auto less = [&](uint32_t a, uint32_t b) {
        const glm::dvec3 &p = positions[a], &q = positions[b];
        if (p.x != q.x) return p.x < q.x;
        if (p.y != q.y) return p.y < q.y;
        return p.z < q.z;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<uint32_t> id(positions.size());
    uint32_t next = 0;
    for (size_t i = 0; i < order.size(); ++i) {
        if (i > 0 && positions[order[i]] != positions[order[i - 1]]) ++next;
        id[order[i]] = next;
    }
    id_count = positions.empty() ? 0 : next + 1;
    return id;
}

// All faces' sides, grouped by their low end (CSR over welded ids, counting
// sort) and within a group sorted by (high end, face): equal edges are then
// consecutive. A side whose two ends weld together has no edge and is left out.
void gatherSides(const Mesh& mesh, const std::vector<uint32_t>& weld, uint32_t id_count,
                 std::vector<uint32_t>& start, std::vector<Side>& sides) {
    auto forEachSide = [&](auto&& visit) {
        for (size_t f = 0; f < mesh.faces.size(); ++f) {
            const glm::uvec3& face = mesh.faces[f];
            for (int c = 0; c < 3; ++c) {
                const uint32_t a = weld[face[c]], b = weld[face[(c + 1) % 3]];
                if (a != b) visit(std::min(a, b), std::max(a, b), uint32_t(f));
            }
        }
    };
    start.assign(size_t(id_count) + 1, 0);
    forEachSide([&](uint32_t lo, uint32_t, uint32_t) { ++start[lo + 1]; });
    std::partial_sum(start.begin(), start.end(), start.begin());
    sides.resize(start.back());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    forEachSide([&](uint32_t lo, uint32_t hi, uint32_t f) { sides[fill[lo]++] = {hi, f}; });
    // Groups are small (a vertex's edges), so insertion sort beats std::sort's
    // set-up; the faces were appended in ascending order, which it keeps.
    for (uint32_t v = 0; v < id_count; ++v) {
        Side* first = sides.data() + start[v];
        Side* last = sides.data() + start[v + 1];
        for (Side* i = first + 1; i < last; ++i) {
            const Side s = *i;
            Side* j = i;
            for (; j > first && sideLess(s, j[-1]); --j) *j = j[-1];
            *j = s;
        }
    }
}

}  // namespace

FaceAdjacency buildFaceAdjacency(const Mesh& mesh) {
    validate(mesh);
    const size_t face_count = mesh.faces.size();
    uint32_t id_count = 0;
    std::vector<uint32_t> weld = weldPositions(mesh.positions, id_count);
    std::vector<uint32_t> start;
    std::vector<Side> sides;
    gatherSides(mesh, weld, id_count, start, sides);

    // Visits every welded edge with the distinct faces along it (ascending).
    // A face listing one edge twice (two sides welded onto the same pair of
    // positions) counts once.
    std::vector<uint32_t> edge_faces;
    auto forEachEdge = [&](auto&& visit) {
        for (uint32_t v = 0; v < id_count; ++v) {
            for (size_t i = start[v], end = start[v + 1]; i < end;) {
                edge_faces.clear();
                size_t j = i;
                for (; j < end && sides[j].hi == sides[i].hi; ++j)
                    if (edge_faces.empty() || edge_faces.back() != sides[j].face) edge_faces.push_back(sides[j].face);
                visit(edge_faces);
                i = j;
            }
        }
    };

    FaceAdjacency out;
    out.offsets.assign(face_count + 1, 0);
    forEachEdge([&](const std::vector<uint32_t>& faces) {
        if (faces.size() == 1) ++out.open_edges;
        if (faces.size() > 2) ++out.non_manifold_edges;
        for (uint32_t f : faces) out.offsets[f + 1] += uint32_t(faces.size() - 1);
    });
    std::partial_sum(out.offsets.begin(), out.offsets.end(), out.offsets.begin());
    out.neighbours.resize(out.offsets.back());
    std::vector<uint32_t> fill(out.offsets.begin(), out.offsets.end() - 1);
    forEachEdge([&](const std::vector<uint32_t>& faces) {
        for (uint32_t f : faces)
            for (uint32_t g : faces)
                if (g != f) out.neighbours[fill[f]++] = g;
    });

    // Two faces sharing two or three edges (duplicated or folded faces) were
    // listed once per edge: sort each face's list and drop repeats, compacting
    // in place.
    uint32_t write = 0;
    for (size_t f = 0; f < face_count; ++f) {
        uint32_t* first = out.neighbours.data() + out.offsets[f];
        uint32_t* last = out.neighbours.data() + out.offsets[f + 1];
        std::sort(first, last);
        last = std::unique(first, last);
        out.offsets[f] = write;
        for (uint32_t* p = first; p < last; ++p) out.neighbours[write++] = *p;
    }
    out.offsets[face_count] = write;
    out.neighbours.resize(write);
    out.neighbours.shrink_to_fit();
    out.weld = std::move(weld);
    out.weld_count = id_count;
    return out;
}

bool sharedEdge(const Mesh& mesh, const FaceAdjacency& adjacency, uint32_t f, uint32_t g, int f_corners[2],
                int g_corners[2]) {
    uint32_t wf[3], wg[3];
    for (int k = 0; k < 3; ++k) {
        wf[k] = adjacency.weld[mesh.faces[f][k]];
        wg[k] = adjacency.weld[mesh.faces[g][k]];
    }
    auto proper = [](const uint32_t* w) { return w[0] != w[1] && w[1] != w[2] && w[0] != w[2]; };
    if (!proper(wf) || !proper(wg)) return false;
    int n = 0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (wf[i] == wg[j]) {
                if (n == 2) return false;
                f_corners[n] = i;
                g_corners[n] = j;
                ++n;
            }
    return n == 2;
}

std::vector<uint8_t> facesNearOpenEdges(const Mesh& mesh, const FaceAdjacency& adjacency, int rings) {
    const size_t faces = mesh.faces.size();
    if (adjacency.offsets.size() != faces + 1 || adjacency.weld.size() != mesh.positions.size())
        throw Error(cat("faces near open edges: the adjacency is for ", adjacency.offsets.size() - 1,
                        " faces; the mesh has ", faces));
    std::vector<uint8_t> near(faces, 0);
    std::vector<uint32_t> frontier;
    for (uint32_t f = 0; f < faces; ++f) {
        // Which of f's sides (side c runs from corner c to c + 1) a neighbour shares.
        bool shared[3] = {false, false, false};
        for (uint32_t g : adjacency.of(f)) {
            int fc[2], gc[2];
            if (sharedEdge(mesh, adjacency, f, g, fc, gc)) shared[(fc[0] + 1) % 3 == fc[1] ? fc[0] : fc[1]] = true;
        }
        const glm::uvec3& v = mesh.faces[f];
        for (int c = 0; c < 3; ++c)
            if (!shared[c] && adjacency.weld[v[c]] != adjacency.weld[v[(c + 1) % 3]]) near[f] = 1;
        if (near[f]) frontier.push_back(f);
    }
    for (int r = 0; r < rings && !frontier.empty(); ++r) {
        std::vector<uint32_t> next;
        for (uint32_t f : frontier)
            for (uint32_t g : adjacency.of(f))
                if (!near[g]) {
                    near[g] = 1;
                    next.push_back(g);
                }
        frontier = std::move(next);
    }
    return near;
}

double seamLength(const Mesh& mesh, const FaceAdjacency& adjacency, const std::vector<uint32_t>& label, uint32_t none) {
    if (label.size() != mesh.faces.size() || adjacency.offsets.size() != mesh.faces.size() + 1 ||
        adjacency.weld.size() != mesh.positions.size())
        throw Error(cat("seam length: ", label.size(), " labels and an adjacency of ", adjacency.offsets.size() - 1,
                        " faces for a mesh of ", mesh.faces.size()));
    double length = 0;
    for (uint32_t f = 0; f < mesh.faces.size(); ++f) {
        if (label[f] == none) continue;
        const glm::uvec3& v = mesh.faces[f];
        for (uint32_t g : adjacency.of(f)) {
            if (g <= f || label[g] == none || label[g] == label[f]) continue;
            int fc[2], gc[2];
            if (sharedEdge(mesh, adjacency, f, g, fc, gc))
                length += glm::length(mesh.positions[v[fc[1]]] - mesh.positions[v[fc[0]]]);
        }
    }
    return length;
}

}  // namespace vktex
