// Charts: connected faces (sharing an edge, mesh_adjacency.h) textured from the
// same photo, laid out as that photo's view of them. A chart's texture
// coordinates are the projections of its faces' corners into the photo's ideal
// (undistorted) image plane (visibility/ideal_frame.h), times the texel scale:
// at texel_scale 1 one texel is one ideal-plane pixel. Texel sampling later
// maps every texel back to its 3D point and through the full camera model, so
// the chart layout only needs to be a good parameterization, not the exact
// image.
//
// Growing is breadth-first from the lowest-index unassigned face, adding
// neighbours with the same photo, in ascending face order (deterministic). A
// face is NOT added to a chart when its projected triangle would overlap the
// interior of one already in it (a wall partly hidden behind a column of the
// same chart, a fold seen edge-on): overlapping UVs would make two faces share
// texels. Such a face starts or joins another chart. Touching at edges or
// corners is not overlap.
//
// A face can only be charted in a photo where all three corners lie in front
// of the camera (camera-space z > 0); otherwise the next candidate photo is
// used (chart_photo says which), and a face with no such candidate is unseen.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/mesh_adjacency.h"
#include "scene/mesh.h"
#include "scene/pose.h"
#include "selection/view_selection.h"
#include "visibility/ideal_frame.h"

namespace vktex {

// Where a photo projects world points: ideal pixel = frame.toPixel(xy / z) of
// pose.toCamera(world).
struct ViewProjection {
    Pose pose;
    IdealFrame frame;
};

struct ChartOptions {
    double texel_scale = 1.0;  // texels per ideal-plane pixel (> 0)
};

struct Chart {
    uint32_t photo = 0;            // the photo whose view it is
    std::vector<uint32_t> faces;   // ascending growth order (first = seed)
    glm::dvec2 uv_min{0.0}, uv_max{0.0};  // bounding box of its faces' UVs, texels
};

struct ChartSet {
    static constexpr uint32_t kNoChart = 0xFFFFFFFFu;
    std::vector<Chart> charts;
    std::vector<uint32_t> chart_of_face;  // per face, kNoChart when unseen
    std::vector<uint32_t> chart_photo;    // per face, ViewSelection::kNoPhoto when unseen
    // Per face, corner UVs in texels (same corner order as the mesh face), in
    // the chart's own frame (photo ideal pixels * texel_scale; not shifted).
    std::vector<std::array<glm::dvec2, 3>> face_uv;
    size_t unseen_faces = 0;
    size_t overlap_splits = 0;  // faces kept out of a chart because they would overlap
    size_t recharted_faces = 0; // faces charted in a later candidate (corner behind the chosen camera)
};

// `views` has one entry per photo index used in `selection`.
// Throws vktex::Error if sizes disagree (faces vs selection or adjacency,
// photo index out of range of views, offsets that decrease, a corner or
// neighbour index out of range) or texel_scale is not > 0. A corner whose
// projection is not finite counts like one behind the camera.
ChartSet buildCharts(const Mesh& mesh, const FaceAdjacency& adjacency, const ViewSelection& selection,
                     const std::vector<ViewProjection>& views, const ChartOptions& options = {});

// Whether the interiors of two triangles intersect (strictly: shared edges,
// shared corners and touching do not count; tolerance `eps` in the same units,
// an overlap thinner than eps does not count). Exposed for tests.
bool trianglesOverlap(const std::array<glm::dvec2, 3>& a, const std::array<glm::dvec2, 3>& b, double eps = 1e-9);

// The eps buildCharts passes (texels): far below what texel sampling can
// resolve, well above the rounding of UVs of up to some 10^5 texels, so faces
// sharing an edge or a corner never count as overlapping.
inline constexpr double kChartOverlapTolerance = 1e-6;

}  // namespace vktex
