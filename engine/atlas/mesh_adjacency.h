// Which faces touch which, for chart growing and for diffusing colours over
// faces no photo sees. Two faces are adjacent when they share an edge: two
// corners at the same positions (compared exactly, so duplicate vertices at one
// position weld; this is how photogrammetric and CAD exports split vertices).
// Nothing assumes a manifold: an edge shared by three or more faces makes them
// all pairwise adjacent; faces meeting at a point only are not adjacent; a face
// is never its own neighbour; each neighbour is listed once.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "scene/mesh.h"

namespace vktex {

struct FaceAdjacency {
    // CSR: the neighbours of face f are neighbours[offsets[f] .. offsets[f + 1]),
    // sorted ascending.
    std::vector<uint32_t> offsets;  // face count + 1
    std::vector<uint32_t> neighbours;
    std::span<const uint32_t> of(size_t face) const {
        return {neighbours.data() + offsets[face], neighbours.data() + offsets[face + 1]};
    }
    // Per mesh vertex, the id of its position (vertices at exactly the same
    // position share one; ids ascend with the lexicographic order of the
    // positions), and the number of ids.
    std::vector<uint32_t> weld;
    uint32_t weld_count = 0;
    // Diagnostics for the report.
    size_t non_manifold_edges = 0;  // edges (welded) shared by more than two faces
    size_t open_edges = 0;          // edges of only one face
};

// Throws vktex::Error naming the face or vertex if a corner index is out of
// range or a position is not finite (never for a mesh from loadMesh).
FaceAdjacency buildFaceAdjacency(const Mesh& mesh);

// The edge faces f and g share: its two ends as corner indices (0..2) of f
// (f_corners) and of g (g_corners), in matching order. False unless exactly
// two distinct welded positions are shared and both faces have three
// distinct ones (a duplicate face shares three; a face with two corners
// welded together has no proper edges).
bool sharedEdge(const Mesh& mesh, const FaceAdjacency& adjacency, uint32_t f, uint32_t g, int f_corners[2],
                int g_corners[2]);

// Per face, 1 for faces with an open edge (an edge no other face shares: a
// border of the mesh) and for the faces within `rings` steps of one over the
// adjacency, else 0. `adjacency` must come from buildFaceAdjacency(mesh).
std::vector<uint8_t> facesNearOpenEdges(const Mesh& mesh, const FaceAdjacency& adjacency, int rings);

// Total length (mesh units) of the edges between adjacent faces with
// different labels (a chart seam), over each pair of faces sharing an edge
// once; faces labelled `none` are left out. `label` has one entry per face.
double seamLength(const Mesh& mesh, const FaceAdjacency& adjacency, const std::vector<uint32_t>& label, uint32_t none);

}  // namespace vktex
