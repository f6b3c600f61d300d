// Seam levelling: after texel sampling, before the hole fill, colour jumps
// where two charts meet (a seam: a mesh edge whose two faces are textured
// from different charts) are levelled out of the sampled atlas texels.
// Exposure gains (selection/exposure_gains.h) remove each photo's global
// colour cast; what is left at seams is local (vignetting, view-dependent
// reflectance, a shadow that moved): that is what this removes. Two steps,
// after Waechter et al. 2014 (section 5):
//
// Only seams across a smooth surface are levelled: at a crease sharper than
// max_crease_degrees (a window reveal, a pilaster's side, a roof edge) the
// colour really changes (another surface, other shading).
//  1. Global levelling. Every chart vertex (a welded mesh vertex as it occurs
//     in one chart) gets an RGB offset g, the least-squares solution of
//        sum over seam vertex pairs   (c_A + g_A - c_B - g_B)^2
//      + smoothness * sum over chart edges (g_i - g_j)^2  +  1e-4 * sum g^2
//     (sparse, Eigen's LDLT, one factorisation for the three channels).
//     c_A is chart A's colour at the vertex: the weighted mean of its colour
//     at points along the seam edges through the vertex (weights linear in
//     the position along the edge); at a point, a side's colour is the
//     bilinear mix of the four texels of its chart around it (interior or
//     gutter, all strictly sampled), so both sides see the same surface point. A point whose two sides differ
//     by more than `max_difference` in a channel sees different content
//     there, not a colour offset (an edge of the texture between the two
//     sides' texels, misregistration, an occluder): it is left out of both
//     steps.
//     Each sampled texel then gets its face's offsets interpolated
//     barycentrically at its centre (clamped to the face for gutter texels).
//  2. Local blend. What the per-vertex offsets cannot level (a difference
//     that varies along an edge) is measured again at the same points, split
//     half to each side, and feathered into the chart: each sampled texel
//     within `band` 4-steps of a seam point (through texels of the same
//     chart) takes the mean correction of its nearer neighbours, fading
//     linearly to zero at band + 1 steps.
// Everything is deterministic: fixed loop orders, sweeps that read the
// previous sweep's state only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "atlas/atlas_raster.h"
#include "atlas/charts.h"
#include "atlas/mesh_adjacency.h"
#include "scene/mesh.h"

namespace vktex {

struct SeamLevellingOptions {
    bool global = true;          // step 1
    bool local = true;           // step 2
    double smoothness = 1.0;     // weight of the chart-edge term against a seam pair's
    int band = 8;                // step 2's reach, texels (>= 0)
    double max_difference = 40;  // 8-bit levels; a point with a larger difference is left out
    // Seams across a crease sharper than this (angle between the two faces'
    // normals, either winding) are not levelled: colour really changes there.
    double max_crease_degrees = 20;
};

struct SeamLevellingReport {
    size_t seam_edges = 0;        // mesh edges between two charts (face pairs), smooth enough to level
    size_t crease_edges = 0;      // seam edges left alone: creases (max_crease_degrees)
    double seam_length = 0;       // length of all seams between charts (creases too), mesh units
    size_t seam_points = 0;       // paired sample points along them (used)
    size_t outlier_points = 0;    // paired points left out (max_difference)
    size_t seam_pairs = 0;        // (vertex, chart, chart) constraints of step 1
    size_t chart_vertices = 0;    // unknowns of step 1
    // RMS over the paired points of the colour difference across seams, 8-bit
    // levels (mean of the three channels' squares), before and after each step.
    double rms_before = 0;
    double rms_after_global = 0;
    double rms_after_local = 0;
    double max_offset = 0;        // largest |g| of step 1, levels
    size_t texels_global = 0;     // texels step 1 changed
    size_t texels_local = 0;      // texels step 2 changed
};

// `page_texels`: per atlas page, packed RGBA8 with the sampler's alpha codes
// (texturing/atlas_fill.h), changed in place (only sampled texels; codes
// kept). `adjacency` must come from buildFaceAdjacency(mesh), `raster` from
// the charts' layout. Throws vktex::Error if sizes disagree or an option is
// out of range (naming it).
void levelSeams(const Mesh& mesh, const FaceAdjacency& adjacency, const ChartSet& charts, const AtlasRaster& raster,
                std::vector<std::vector<uint32_t>>& page_texels, const SeamLevellingOptions& options,
                SeamLevellingReport* report = nullptr);

}  // namespace vktex
