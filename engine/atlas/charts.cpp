#include "atlas/charts.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "atlas/uv_overlap.h"
#include "core/error.h"
#include "core/log.h"

namespace vktex {
namespace {

// The spatial grid of a photo covers its ideal frame widened by this many
// frame sizes on every side: faces projecting farther out (a corner just in
// front of the camera) go to the border cells instead of stretching the grid.
constexpr double kGridFrameMargin = 1.0;

void validate(const Mesh& mesh, const FaceAdjacency& adjacency, const ViewSelection& selection,
              const std::vector<ViewProjection>& views, const ChartOptions& options) {
    const size_t faces = mesh.faces.size();
    if (!(options.texel_scale > 0.0 && std::isfinite(options.texel_scale)))
        throw Error(cat("charts: texel_scale is ", options.texel_scale, "; expected a finite value > 0"));
    if (selection.faceCount() != faces)
        throw Error(cat("charts: the view selection has ", selection.faceCount(), " faces, the mesh ", faces,
                        "; expected the same"));
    if (selection.offsets.empty() ? faces != 0 : selection.offsets.back() != selection.photos.size())
        throw Error(cat("charts: the view selection's offsets end at ",
                        selection.offsets.empty() ? 0 : selection.offsets.back(), " but it lists ",
                        selection.photos.size(), " candidates; expected the same"));
    if (adjacency.offsets.size() != faces + 1 || adjacency.offsets.back() != adjacency.neighbours.size())
        throw Error(cat("charts: the face adjacency has ", adjacency.offsets.size(), " offsets and ",
                        adjacency.neighbours.size(), " neighbours for a mesh of ", faces,
                        " faces; expected face count + 1 offsets ending at the neighbour count"));
    for (size_t f = 0; f < faces; ++f) {
        if (selection.offsets[f] > selection.offsets[f + 1])
            throw Error(cat("charts: the view selection's offsets decrease at face ", f, " (", selection.offsets[f],
                            " then ", selection.offsets[f + 1], "); expected non-decreasing offsets"));
        if (adjacency.offsets[f] > adjacency.offsets[f + 1])
            throw Error(cat("charts: the face adjacency's offsets decrease at face ", f, " (", adjacency.offsets[f],
                            " then ", adjacency.offsets[f + 1], "); expected non-decreasing offsets"));
    }
    for (size_t i = 0; i < adjacency.neighbours.size(); ++i)
        if (adjacency.neighbours[i] >= faces)
            throw Error(cat("charts: face adjacency entry ", i, " is face ", adjacency.neighbours[i], "; expected < ",
                            faces, " (the face count)"));
    for (size_t f = 0; f < faces; ++f) {
        for (uint32_t p : selection.candidates(f))
            if (p >= views.size())
                throw Error(cat("charts: face ", f, " has candidate photo ", p, "; expected < ", views.size(),
                                " (the number of views)"));
        for (int c = 0; c < 3; ++c)
            if (mesh.faces[f][c] >= mesh.positions.size())
                throw Error(cat("charts: face ", f, " corner ", c, " is vertex ", mesh.faces[f][c], "; expected < ",
                                mesh.positions.size(), " (the vertex count)"));
    }
}

// The face's corners in the view's texel frame; false if a corner is not in
// front of the camera (z <= 0) or lands at a non-finite position.
bool project(const Mesh& mesh, size_t face, const ViewProjection& view, double scale,
             std::array<glm::dvec2, 3>& uv) {
    for (int c = 0; c < 3; ++c) {
        const glm::dvec3 p = view.pose.toCamera(mesh.positions[mesh.faces[face][c]]);
        if (!(p.z > 0.0)) return false;
        uv[c] = view.frame.toPixel({p.x / p.z, p.y / p.z}) * scale;
        if (!(std::isfinite(uv[c].x) && std::isfinite(uv[c].y))) return false;
    }
    return true;
}

// Per photo, a grid fitted to the boxes of the faces charted in it.
std::vector<UvGridGeometry> fitGrids(const ChartSet& set, const std::vector<UvBox>& boxes,
                                     const std::vector<ViewProjection>& views, double scale) {
    // Faces grouped by photo (counting sort).
    std::vector<uint32_t> start(views.size() + 1, 0);
    for (uint32_t p : set.chart_photo)
        if (p != ViewSelection::kNoPhoto) ++start[p + 1];
    for (size_t p = 0; p < views.size(); ++p) start[p + 1] += start[p];
    std::vector<UvBox> grouped(start.back());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t f = 0; f < set.chart_photo.size(); ++f)
        if (set.chart_photo[f] != ViewSelection::kNoPhoto) grouped[fill[set.chart_photo[f]]++] = boxes[f];

    std::vector<UvGridGeometry> grids(views.size());
    for (size_t p = 0; p < views.size(); ++p) {
        const std::span<const UvBox> mine(grouped.data() + start[p], start[p + 1] - start[p]);
        if (mine.empty()) continue;
        const IdealFrame& frame = views[p].frame;
        const bool has_frame = frame.width > 0 && frame.height > 0;
        const glm::dvec2 size = glm::dvec2(frame.width, frame.height) * scale;
        const UvBox limit{-kGridFrameMargin * size, (1.0 + kGridFrameMargin) * size};
        grids[p] = fitUvGrid(mine, has_frame ? &limit : nullptr);
    }
    return grids;
}

}  // namespace

ChartSet buildCharts(const Mesh& mesh, const FaceAdjacency& adjacency, const ViewSelection& selection,
                     const std::vector<ViewProjection>& views, const ChartOptions& options) {
    validate(mesh, adjacency, selection, views, options);
    const size_t face_count = mesh.faces.size();
    ChartSet set;
    set.chart_of_face.assign(face_count, ChartSet::kNoChart);
    set.chart_photo.assign(face_count, ViewSelection::kNoPhoto);
    set.face_uv.assign(face_count, {glm::dvec2(0.0), glm::dvec2(0.0), glm::dvec2(0.0)});

    // Which photo charts each face: the first candidate that has the whole
    // face in front of its camera.
    size_t behind_every_camera = 0;
    for (size_t f = 0; f < face_count; ++f) {
        const std::span<const uint32_t> candidates = selection.candidates(f);
        for (size_t k = 0; k < candidates.size(); ++k)
            if (project(mesh, f, views[candidates[k]], options.texel_scale, set.face_uv[f])) {
                set.chart_photo[f] = candidates[k];
                if (k > 0) ++set.recharted_faces;
                break;
            }
        if (set.chart_photo[f] == ViewSelection::kNoPhoto) {
            set.face_uv[f] = {glm::dvec2(0.0), glm::dvec2(0.0), glm::dvec2(0.0)};
            ++set.unseen_faces;
            if (!candidates.empty()) ++behind_every_camera;
        }
    }
    if (behind_every_camera > 0)
        log::warn(cat(behind_every_camera, " faces are seen only by photos that have one of their corners behind "
                      "the camera; they are left untextured"));

    std::vector<UvBox> boxes(face_count);
    for (size_t f = 0; f < face_count; ++f) boxes[f] = boxOf(set.face_uv[f]);
    const std::vector<UvGridGeometry> grids = fitGrids(set, boxes, views, options.texel_scale);

    UvGrid grid(boxes);
    // Per face, the last chart that refused it (it overlaps that chart, which
    // only grows: no need to test it again), and whether it was ever refused.
    std::vector<uint32_t> refused_by(face_count, ChartSet::kNoChart);
    std::vector<bool> ever_refused(face_count, false);

    for (size_t seed = 0; seed < face_count; ++seed) {
        if (set.chart_photo[seed] == ViewSelection::kNoPhoto || set.chart_of_face[seed] != ChartSet::kNoChart)
            continue;
        const uint32_t id = uint32_t(set.charts.size());
        Chart& chart = set.charts.emplace_back();
        chart.photo = set.chart_photo[seed];
        chart.uv_min = boxes[seed].min;
        chart.uv_max = boxes[seed].max;
        grid.reset(grids[chart.photo]);
        auto add = [&](uint32_t f) {
            set.chart_of_face[f] = id;
            chart.faces.push_back(f);
            chart.uv_min = glm::min(chart.uv_min, boxes[f].min);
            chart.uv_max = glm::max(chart.uv_max, boxes[f].max);
            grid.insert(f);
        };
        add(uint32_t(seed));
        // Breadth-first: chart.faces doubles as the queue.
        for (size_t head = 0; head < chart.faces.size(); ++head) {
            for (uint32_t n : adjacency.of(chart.faces[head])) {
                if (set.chart_photo[n] != chart.photo || set.chart_of_face[n] != ChartSet::kNoChart ||
                    refused_by[n] == id)
                    continue;
                const bool overlaps = grid.findAny(boxes[n], [&](uint32_t g) {
                    return trianglesOverlap(set.face_uv[n], set.face_uv[g], kChartOverlapTolerance);
                });
                if (overlaps) {
                    refused_by[n] = id;
                    if (!ever_refused[n]) {
                        ever_refused[n] = true;
                        ++set.overlap_splits;
                    }
                    continue;
                }
                add(n);
            }
        }
    }
    return set;
}

}  // namespace vktex
