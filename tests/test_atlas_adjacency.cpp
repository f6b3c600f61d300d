// Face adjacency on hand-built meshes, one messy case each (duplicate
// vertices, flipped winding, an edge of three faces, point contacts, open
// edges, duplicated faces), then the real CAD-like facade scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "atlas/mesh_adjacency.h"
#include "core/error.h"
#include "scene/mesh.h"

using vktex::buildFaceAdjacency;
using vktex::Error;
using vktex::FaceAdjacency;
using vktex::Mesh;

namespace {

using List = std::vector<uint32_t>;

List of(const FaceAdjacency& a, size_t face) {
    auto n = a.of(face);
    return {n.begin(), n.end()};
}

// The unit square as two triangles sharing the diagonal (0,0)-(1,1).
Mesh square() {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.faces = {{0, 1, 2}, {0, 2, 3}};
    return m;
}

std::string errorOf(const Mesh& mesh) {
    try {
        buildFaceAdjacency(mesh);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST(FaceAdjacency, TwoTrianglesSharingAnEdge) {
    const FaceAdjacency a = buildFaceAdjacency(square());
    ASSERT_EQ(a.offsets.size(), 3u);
    EXPECT_EQ(of(a, 0), List{1});
    EXPECT_EQ(of(a, 1), List{0});
    EXPECT_EQ(a.open_edges, 4u);
    EXPECT_EQ(a.non_manifold_edges, 0u);
}

TEST(FaceAdjacency, SingleTriangleHasThreeOpenEdges) {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.faces = {{0, 1, 2}};
    const FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_TRUE(a.of(0).empty());
    EXPECT_EQ(a.open_edges, 3u);
    EXPECT_EQ(a.non_manifold_edges, 0u);
}

TEST(FaceAdjacency, DuplicateVerticesWeldByExactPosition) {
    Mesh m = square();
    // The second triangle gets its own copies of the diagonal's vertices.
    m.positions.push_back(m.positions[0]);
    m.positions.push_back(m.positions[2]);
    m.faces[1] = {4, 5, 3};
    FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_EQ(of(a, 0), List{1});
    EXPECT_EQ(of(a, 1), List{0});
    EXPECT_EQ(a.open_edges, 4u);

    // -0.0 and +0.0 are the same position.
    m.positions[4] = {-0.0, -0.0, -0.0};
    a = buildFaceAdjacency(m);
    EXPECT_EQ(of(a, 0), List{1});

    // One ulp apart is not the same position: the diagonal is open twice.
    m.positions[5].x = std::nextafter(1.0, 2.0);
    a = buildFaceAdjacency(m);
    EXPECT_TRUE(a.of(0).empty());
    EXPECT_TRUE(a.of(1).empty());
    EXPECT_EQ(a.open_edges, 6u);
    // Per vertex its welded id: the two origins (+0.0 and -0.0) share one,
    // the vertex one ulp away has its own; ids follow the positions' order.
    EXPECT_EQ(a.weld_count, 5u);
    EXPECT_EQ(a.weld, (std::vector<uint32_t>{0, 2, 3, 1, 0, 4}));
}

TEST(FaceAdjacency, InconsistentWindingStillAdjacent) {
    Mesh m = square();
    m.faces[1] = {0, 3, 2};  // reversed: the diagonal runs the same way in both faces
    const FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_EQ(of(a, 0), List{1});
    EXPECT_EQ(of(a, 1), List{0});
    EXPECT_EQ(a.open_edges, 4u);
    EXPECT_EQ(a.non_manifold_edges, 0u);
}

TEST(FaceAdjacency, EdgeSharedByThreeFacesMakesThemPairwiseAdjacent) {
    // Three fins on the edge (0,0,0)-(0,0,1), plus a fourth face hanging off
    // fin 2's outer edge.
    Mesh m;
    m.positions = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}, {2, 0, 1}};
    m.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {2, 1, 5}};
    const FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_EQ(of(a, 0), (List{1, 2, 3}));
    EXPECT_EQ(of(a, 1), (List{0, 2}));
    EXPECT_EQ(of(a, 2), (List{0, 1}));
    EXPECT_EQ(of(a, 3), (List{0}));
    EXPECT_EQ(a.non_manifold_edges, 1u);
    // Fins 1 and 2: two outer edges each; fin 0: one (the other is shared with
    // face 3); face 3: two.
    EXPECT_EQ(a.open_edges, 7u);
}

TEST(FaceAdjacency, PointContactIsNotAdjacency) {
    // A bow tie: two triangles meeting only at the origin, which is a
    // different vertex in each (welded).
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {-1, 0, 0}, {-1, -1, 0}};
    m.faces = {{0, 1, 2}, {3, 4, 5}};
    const FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_TRUE(a.of(0).empty());
    EXPECT_TRUE(a.of(1).empty());
    EXPECT_EQ(a.open_edges, 6u);
}

TEST(FaceAdjacency, DuplicatedFaceIsListedOnce) {
    // The same triangle twice (once flipped): they share all three edges.
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.faces = {{0, 1, 2}, {0, 2, 1}};
    const FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_EQ(of(a, 0), List{1});
    EXPECT_EQ(of(a, 1), List{0});
    EXPECT_EQ(a.open_edges, 0u);
    EXPECT_EQ(a.non_manifold_edges, 0u);
}

TEST(FaceAdjacency, FaceWithTwoCornersWeldedIsNeverItsOwnNeighbour) {
    // Face 0's corners 1 and 2 are distinct vertices at one position: its
    // sides 0-1 and 2-0 weld onto the same edge.
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.faces = {{0, 1, 2}, {0, 3, 1}};
    const FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_EQ(of(a, 0), List{1});
    EXPECT_EQ(of(a, 1), List{0});
    // Edges: (0,1) of faces 0 and 1; (0,3) and (3,1) of face 1 only.
    EXPECT_EQ(a.open_edges, 2u);
    EXPECT_EQ(a.non_manifold_edges, 0u);
}

TEST(FaceAdjacency, ClosedTetrahedron) {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
    const FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_EQ(of(a, 0), (List{1, 2, 3}));
    EXPECT_EQ(of(a, 1), (List{0, 2, 3}));
    EXPECT_EQ(of(a, 2), (List{0, 1, 3}));
    EXPECT_EQ(of(a, 3), (List{0, 1, 2}));
    EXPECT_EQ(a.open_edges, 0u);
    EXPECT_EQ(a.non_manifold_edges, 0u);
}

TEST(FaceAdjacency, GridCountsAreExact) {
    // n x n quads, two triangles each, vertices not shared between quads at
    // all (every quad has its own four): welding must reconnect the grid.
    constexpr int n = 7;
    Mesh m;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const uint32_t b = uint32_t(m.positions.size());
            m.positions.push_back({i, j, 0});
            m.positions.push_back({i + 1, j, 0});
            m.positions.push_back({i + 1, j + 1, 0});
            m.positions.push_back({i, j + 1, 0});
            m.faces.push_back({b, b + 1, b + 2});  // lower right: bottom and right sides
            m.faces.push_back({b, b + 2, b + 3});  // upper left: top and left sides
        }
    const FaceAdjacency a = buildFaceAdjacency(m);
    EXPECT_EQ(a.open_edges, size_t(4 * n));
    EXPECT_EQ(a.non_manifold_edges, 0u);
    auto face = [](int i, int j, int half) { return uint32_t(2 * (j * n + i) + half); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            List lower{face(i, j, 1)}, upper{face(i, j, 0)};
            if (j > 0) lower.push_back(face(i, j - 1, 1));
            if (i + 1 < n) lower.push_back(face(i + 1, j, 1));
            if (j + 1 < n) upper.push_back(face(i, j + 1, 0));
            if (i > 0) upper.push_back(face(i - 1, j, 0));
            std::sort(lower.begin(), lower.end());
            std::sort(upper.begin(), upper.end());
            EXPECT_EQ(of(a, face(i, j, 0)), lower) << i << "," << j;
            EXPECT_EQ(of(a, face(i, j, 1)), upper) << i << "," << j;
        }
}

TEST(FaceAdjacency, EmptyMesh) {
    const FaceAdjacency a = buildFaceAdjacency(Mesh{});
    EXPECT_EQ(a.offsets, List{0});
    EXPECT_TRUE(a.neighbours.empty());
    EXPECT_EQ(a.open_edges, 0u);
}

TEST(FaceAdjacency, BadMeshIsAnError) {
    Mesh m = square();
    m.faces[1] = {0, 2, 4};
    std::string e = errorOf(m);
    EXPECT_NE(e.find("face 1 corner 2 is vertex 4; expected < 4"), std::string::npos) << e;
    m = square();
    m.positions[3].y = std::numeric_limits<double>::quiet_NaN();
    e = errorOf(m);
    EXPECT_NE(e.find("vertex 3 has a non-finite coordinate"), std::string::npos) << e;
}

// The CAD-like facade scene (README): not manifold, with 249 open edges and
// an edge shared by three faces.
TEST(FaceAdjacency, FacadeScene) {
    const std::filesystem::path path = VKTEX_SHARED_SCENES_DIR "/facade/mesh.ply";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
    const Mesh mesh = vktex::loadMesh(path);
    ASSERT_EQ(mesh.faces.size(), 470u);
    const FaceAdjacency a = buildFaceAdjacency(mesh);
    EXPECT_EQ(a.open_edges, 249u);
    EXPECT_GE(a.non_manifold_edges, 1u);
    // Symmetric, sorted, no self.
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
        const List n = of(a, f);
        EXPECT_TRUE(std::is_sorted(n.begin(), n.end()));
        EXPECT_EQ(std::adjacent_find(n.begin(), n.end()), n.end());
        for (uint32_t g : n) {
            EXPECT_NE(g, f);
            const List back = of(a, g);
            EXPECT_TRUE(std::binary_search(back.begin(), back.end(), uint32_t(f))) << f << " " << g;
        }
    }
}

TEST(FaceAdjacency, FacesNearOpenEdgesByRings) {
    // A 4 x 4 grid of quads, two triangles each: its 16 border edges belong
    // to 14 triangles (two corner quads have one triangle with two open edges).
    Mesh m;
    for (int y = 0; y <= 4; ++y)
        for (int x = 0; x <= 4; ++x) m.positions.push_back({double(x), double(y), 0.0});
    auto v = [](int x, int y) { return uint32_t(y * 5 + x); };
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            m.faces.push_back({v(x, y), v(x + 1, y), v(x + 1, y + 1)});
            m.faces.push_back({v(x, y), v(x + 1, y + 1), v(x, y + 1)});
        }
    const FaceAdjacency a = buildFaceAdjacency(m);
    auto count = [](const std::vector<uint8_t>& flags) { return std::count(flags.begin(), flags.end(), 1); };
    const std::vector<uint8_t> border = facesNearOpenEdges(m, a, 0);
    EXPECT_EQ(count(border), 14);
    for (int k : {0, 1}) EXPECT_EQ(border[size_t(2 * (1 * 4 + 1) + k)], 0) << "inner quad (1, 1)";
    EXPECT_EQ(border[0], 1);  // quad (0, 0), bottom edge
    EXPECT_EQ(count(facesNearOpenEdges(m, a, 8)), 32);
    EXPECT_GT(count(facesNearOpenEdges(m, a, 1)), 14);
}

TEST(FaceAdjacency, SeamLengthSumsTheEdgesBetweenLabels) {
    // Two unit squares side by side (4 triangles), labels 0 0 | 1 1: the seam
    // is the shared unit edge; an unlabelled face adds nothing.
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
    m.faces = {{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}};
    const FaceAdjacency a = buildFaceAdjacency(m);
    constexpr uint32_t kNone = 99;
    EXPECT_DOUBLE_EQ(seamLength(m, a, {0, 0, 1, 1}, kNone), 1.0);
    EXPECT_DOUBLE_EQ(seamLength(m, a, {0, 1, 2, 3}, kNone), 1.0 + 2.0 * std::sqrt(2.0));
    EXPECT_DOUBLE_EQ(seamLength(m, a, {0, 0, kNone, 1}, kNone), 1.0);
    EXPECT_THROW(seamLength(m, a, {0, 0}, kNone), Error);
}
