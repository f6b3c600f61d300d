// Chart growing on hand-built scenes (one pinhole camera, 100 x 100 pixels,
// f = 100): UVs are the exact projections, charts split by photo and by
// connectivity, a fold whose front part would cover its back part is split,
// a corner behind the chosen camera moves the face to the next candidate; and
// the 2D triangle overlap test on its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "atlas/charts.h"
#include "atlas/mesh_adjacency.h"
#include "core/error.h"
#include "core/log.h"
#include "scene/camera.h"
#include "scene/mesh.h"
#include "scene/pose.h"
#include "selection/view_selection.h"
#include "visibility/ideal_frame.h"

using vktex::buildCharts;
using vktex::Chart;
using vktex::ChartSet;
using vktex::Error;
using vktex::Mesh;
using vktex::Pose;
using vktex::trianglesOverlap;
using vktex::ViewProjection;
using vktex::ViewSelection;
using Tri = std::array<glm::dvec2, 3>;
using List = std::vector<uint32_t>;

namespace {

vktex::Camera camera() {
    vktex::Camera c;
    c.model = vktex::CameraModel::Pinhole;
    c.width = 100;
    c.height = 100;
    c.params = {100.0, 100.0, 50.0, 50.0};
    return c;
}

ViewProjection view(const Pose& pose = {}) { return {pose, vktex::idealFrame(camera())}; }

// A sheet of nu x nv quads (two triangles each) with shared vertices at
// point(i, j), i in 0..nu, j in 0..nv. Quad (i, j) is faces 2 (j nu + i) and
// 2 (j nu + i) + 1: the first has the quad's side at i + 1, the second the
// side at i.
void addSheet(Mesh& m, int nu, int nv, const std::function<glm::dvec3(int, int)>& point) {
    const uint32_t base = uint32_t(m.positions.size());
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) m.positions.push_back(point(i, j));
    auto v = [&](int i, int j) { return base + uint32_t(j * (nu + 1) + i); };
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            m.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
            m.faces.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
        }
}

// A view selection with the given candidates per face (scores descending,
// made up).
ViewSelection selection(const std::vector<List>& candidates, size_t photo_count) {
    ViewSelection s;
    s.offsets.push_back(0);
    s.faces_per_photo.assign(photo_count, 0);
    for (const List& c : candidates) {
        for (size_t k = 0; k < c.size(); ++k) {
            s.photos.push_back(c[k]);
            s.scores.push_back(float(c.size() - k));
        }
        s.offsets.push_back(uint32_t(s.photos.size()));
        s.chosen_stats.push_back(c.empty() ? ViewSelection::kNoPhoto : uint32_t(s.photos.size() - c.size()));
        if (c.empty())
            ++s.unseen_faces;
        else
            ++s.faces_per_photo[c[0]];
    }
    return s;
}

ViewSelection allIn(size_t faces, uint32_t photo) { return selection(std::vector<List>(faces, List{photo}), photo + 1); }

List sorted(List v) {
    std::sort(v.begin(), v.end());
    return v;
}

List range(uint32_t first, uint32_t end) {
    List v;
    for (uint32_t f = first; f < end; ++f) v.push_back(f);
    return v;
}

// Checks the invariants every chart set has, including (all pairs) that no
// two faces of one chart overlap.
void expectConsistent(const Mesh& mesh, const ChartSet& set) {
    ASSERT_EQ(set.chart_of_face.size(), mesh.faces.size());
    size_t charted = 0;
    for (size_t c = 0; c < set.charts.size(); ++c) {
        const Chart& chart = set.charts[c];
        ASSERT_FALSE(chart.faces.empty());
        glm::dvec2 lo = set.face_uv[chart.faces[0]][0], hi = lo;
        for (uint32_t f : chart.faces) {
            EXPECT_EQ(set.chart_of_face[f], c);
            EXPECT_EQ(set.chart_photo[f], chart.photo);
            for (const glm::dvec2& uv : set.face_uv[f]) {
                lo = glm::min(lo, uv);
                hi = glm::max(hi, uv);
            }
        }
        EXPECT_EQ(chart.uv_min, lo);
        EXPECT_EQ(chart.uv_max, hi);
        for (size_t a = 0; a < chart.faces.size(); ++a)
            for (size_t b = a + 1; b < chart.faces.size(); ++b)
                EXPECT_FALSE(trianglesOverlap(set.face_uv[chart.faces[a]], set.face_uv[chart.faces[b]],
                                              vktex::kChartOverlapTolerance))
                    << "chart " << c << ": faces " << chart.faces[a] << " and " << chart.faces[b] << " overlap";
        charted += chart.faces.size();
    }
    EXPECT_EQ(charted + set.unseen_faces, mesh.faces.size());
}

}  // namespace

// ---- trianglesOverlap ----

TEST(TrianglesOverlap, SharedEdgeIsNotOverlap) {
    const Tri a = {{{0, 0}, {1, 0}, {0, 1}}};
    const Tri b = {{{1, 0}, {1, 1}, {0, 1}}};
    EXPECT_FALSE(trianglesOverlap(a, b));
    EXPECT_FALSE(trianglesOverlap(b, a));
    EXPECT_FALSE(trianglesOverlap(a, b, 0.0));
    // Large coordinates, as in a photo's texel frame.
    const glm::dvec2 o{2831.37, 2127.91};
    const Tri c = {{o + glm::dvec2(0.1, 0.2), o + glm::dvec2(1.3, 0.05), o + glm::dvec2(0.4, 1.7)}};
    const Tri d = {{c[1], o + glm::dvec2(1.9, 1.2), c[2]}};
    EXPECT_FALSE(trianglesOverlap(c, d, 0.0));
    // The same edge with the third corners on the same side: a fold.
    const Tri folded = {{{1, 0}, {0.9, 0.6}, {0, 1}}};
    EXPECT_TRUE(trianglesOverlap(b, folded));
}

TEST(TrianglesOverlap, ContainmentIsOverlap) {
    const Tri big = {{{0, 0}, {10, 0}, {0, 10}}};
    const Tri small = {{{1, 1}, {2, 1}, {1, 2}}};
    EXPECT_TRUE(trianglesOverlap(big, small));
    EXPECT_TRUE(trianglesOverlap(small, big));
    EXPECT_TRUE(trianglesOverlap(big, big));  // identical
    const Tri flipped = {{big[0], big[2], big[1]}};  // orientation does not matter
    EXPECT_TRUE(trianglesOverlap(big, flipped));
    // Two triangles crossing like a star, no corner inside the other.
    const Tri up = {{{0, 0}, {6, 0}, {3, 6}}};
    const Tri down = {{{0, 4}, {6, 4}, {3, -2}}};
    EXPECT_TRUE(trianglesOverlap(up, down));
}

TEST(TrianglesOverlap, DisjointAndTouchingCorner) {
    const Tri a = {{{0, 0}, {1, 0}, {0, 1}}};
    EXPECT_FALSE(trianglesOverlap(a, {{{2, 2}, {3, 2}, {2, 3}}}));
    // Boxes overlap, triangles do not (across the hypotenuse).
    EXPECT_FALSE(trianglesOverlap(a, {{{1, 1}, {0.6, 1}, {1, 0.6}}}));
    // Corner to corner, and a corner touching an edge's middle.
    EXPECT_FALSE(trianglesOverlap(a, {{{1, 0}, {2, 0}, {2, 1}}}));
    EXPECT_FALSE(trianglesOverlap(a, {{{0.5, 0.5}, {1, 1}, {2, 0}}}, 0.0));
}

TEST(TrianglesOverlap, DegenerateHasNoInterior) {
    const Tri a = {{{0, 0}, {4, 0}, {0, 4}}};
    // Collinear corners crossing a's interior.
    EXPECT_FALSE(trianglesOverlap(a, {{{-1, 1}, {1, 1}, {3, 1}}}));
    EXPECT_FALSE(trianglesOverlap({{{-1, 1}, {1, 1}, {3, 1}}}, a));
    // All three corners at one point inside a.
    EXPECT_FALSE(trianglesOverlap(a, {{{1, 1}, {1, 1}, {1, 1}}}));
}

TEST(TrianglesOverlap, ThinnerThanEpsIsNotOverlap) {
    const Tri a = {{{0, 0}, {1, 0}, {0, 1}}};
    const Tri b = {{{1, -1e-7}, {1, 1}, {-1e-7, 1}}};  // crosses the shared edge by ~7e-8
    EXPECT_TRUE(trianglesOverlap(a, b, 0.0));
    EXPECT_TRUE(trianglesOverlap(a, b, 1e-9));
    EXPECT_FALSE(trianglesOverlap(a, b, 1e-6));
}

// ---- buildCharts ----

TEST(Charts, FlatGridInOnePhotoIsOneChartWithExactUvs) {
    // A 6 x 4 grid, 8 to 10 m in front of a rotated camera.
    const Pose pose = Pose::fromColmap(0.99, 0.05, -0.08, 0.03, {0.3, -0.2, 1.0});
    Mesh m;
    addSheet(m, 6, 4, [&](int i, int j) { return pose.toWorld({-2.0 + 0.6 * i, -1.5 + 0.7 * j, 8.0 + 0.3 * i}); });
    const ViewProjection v = view(pose);
    vktex::ChartOptions options;
    options.texel_scale = 2.5;
    const ChartSet set = buildCharts(m, vktex::buildFaceAdjacency(m), allIn(m.faces.size(), 0), {v}, options);
    expectConsistent(m, set);
    ASSERT_EQ(set.charts.size(), 1u);
    const Chart& chart = set.charts[0];
    EXPECT_EQ(chart.photo, 0u);
    EXPECT_EQ(chart.faces.front(), 0u);
    EXPECT_EQ(sorted(chart.faces), range(0, uint32_t(m.faces.size())));
    EXPECT_EQ(set.unseen_faces, 0u);
    EXPECT_EQ(set.overlap_splits, 0u);
    EXPECT_EQ(set.recharted_faces, 0u);
    for (size_t f = 0; f < m.faces.size(); ++f)
        for (int c = 0; c < 3; ++c) {
            const glm::dvec3 p = pose.toCamera(m.positions[m.faces[f][c]]);
            const glm::dvec2 expected = v.frame.toPixel({p.x / p.z, p.y / p.z}) * 2.5;
            EXPECT_EQ(set.face_uv[f][c], expected) << "face " << f << " corner " << c;
        }
    // Breadth-first from face 0, neighbours in ascending order: face 0 (quad
    // (0,0): its diagonal and its side at i = 1) reaches its partner 1, then
    // quad (1,0)'s second face 3.
    ASSERT_GE(chart.faces.size(), 3u);
    EXPECT_EQ(chart.faces[1], 1u);
    EXPECT_EQ(chart.faces[2], 3u);
}

TEST(Charts, PhotosSplitChartsByPhotoAndConnectivity) {
    // Columns of quads: 0-1 in photo 0, 2-3 in photo 1, 4-5 in photo 0 again.
    constexpr int nu = 6, nv = 3;
    Mesh m;
    addSheet(m, nu, nv, [](int i, int j) { return glm::dvec3(-3.0 + i, -1.5 + j, 10.0); });
    std::vector<List> candidates;
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i)
            for (int half = 0; half < 2; ++half) candidates.push_back({i / 2 == 1 ? 1u : 0u});
    const std::vector<ViewProjection> views = {view(), view(Pose::fromColmap(1, 0, 0, 0, {0.5, 0, 0}))};
    const ChartSet set = buildCharts(m, vktex::buildFaceAdjacency(m), selection(candidates, 2), views);
    expectConsistent(m, set);
    ASSERT_EQ(set.charts.size(), 3u);
    auto facesOfColumns = [&](int i0, int i1) {
        List v;
        for (int j = 0; j < nv; ++j)
            for (int i = i0; i <= i1; ++i) v.push_back(uint32_t(2 * (j * nu + i))), v.push_back(uint32_t(2 * (j * nu + i) + 1));
        return sorted(v);
    };
    // In seed order: face 0 (column 0), face 4 (column 2), face 8 (column 4).
    EXPECT_EQ(set.charts[0].photo, 0u);
    EXPECT_EQ(sorted(set.charts[0].faces), facesOfColumns(0, 1));
    EXPECT_EQ(set.charts[1].photo, 1u);
    EXPECT_EQ(set.charts[1].faces.front(), 4u);
    EXPECT_EQ(sorted(set.charts[1].faces), facesOfColumns(2, 3));
    EXPECT_EQ(set.charts[2].photo, 0u);
    EXPECT_EQ(set.charts[2].faces.front(), 8u);
    EXPECT_EQ(sorted(set.charts[2].faces), facesOfColumns(4, 5));
    // Photo 1's UVs are in photo 1's frame: shifted by f * 0.5 / 10 = 5 px.
    const glm::dvec3 p = m.positions[m.faces[4][0]];
    EXPECT_EQ(set.face_uv[4][0], views[1].frame.toPixel({(p.x + 0.5) / p.z, p.y / p.z}));
}

TEST(Charts, CheckerboardOfPhotosTouchingAtCornersOnlyIsOneChartPerQuad) {
    constexpr int n = 4;
    Mesh m;
    addSheet(m, n, n, [](int i, int j) { return glm::dvec3(-2.0 + i, -2.0 + j, 10.0); });
    std::vector<List> candidates;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) candidates.insert(candidates.end(), 2, List{uint32_t((i + j) % 2)});
    const ChartSet set = buildCharts(m, vktex::buildFaceAdjacency(m), selection(candidates, 2), {view(), view()});
    expectConsistent(m, set);
    ASSERT_EQ(set.charts.size(), size_t(n * n));
    for (size_t q = 0; q < set.charts.size(); ++q) {
        EXPECT_EQ(set.charts[q].faces, (List{uint32_t(2 * q), uint32_t(2 * q + 1)}));
        EXPECT_EQ(set.charts[q].photo, uint32_t((q % n + q / n) % 2));
    }
}

TEST(Charts, FoldThatCoversItselfIsSplit) {
    // A sheet folded like a Z seen from the camera at the origin: a back wall
    // A (z = 10, x from -3 to 0), a slope B up to (1, 5), then a front flap C
    // (z = 5) going back over B and A. All one photo, all connected.
    // Columns: A 0..5, B 6..7, C 8..12.
    const std::vector<glm::dvec2> xz = {{-3, 10},  {-2.5, 10}, {-2, 10}, {-1.5, 10}, {-1, 10},
                                        {-0.5, 10}, {0, 10},    {0.5, 7.5}, {1, 5},   {0.5, 5},
                                        {0, 5},     {-0.5, 5},  {-1, 5},    {-1.5, 5}};
    constexpr int nu = 13, nv = 2;
    Mesh m;
    addSheet(m, nu, nv, [&](int i, int j) { return glm::dvec3(xz[size_t(i)].x, -1.0 + j, xz[size_t(i)].y); });
    const vktex::FaceAdjacency adjacency = vktex::buildFaceAdjacency(m);
    const ChartSet set = buildCharts(m, adjacency, allIn(m.faces.size(), 0), {view()});
    expectConsistent(m, set);
    auto facesOfColumns = [&](int i0, int i1) {
        List v;
        for (int j = 0; j < nv; ++j)
            for (int i = i0; i <= i1; ++i) v.push_back(uint32_t(2 * (j * nu + i))), v.push_back(uint32_t(2 * (j * nu + i) + 1));
        return sorted(v);
    };
    ASSERT_EQ(set.charts.size(), 2u);
    EXPECT_EQ(sorted(set.charts[0].faces), facesOfColumns(0, 7));  // A and B
    EXPECT_EQ(sorted(set.charts[1].faces), facesOfColumns(8, 12)); // C
    // Refused by chart 0: the faces of C's first column that share B's edge
    // (one per row; the refused faces do not spread the search).
    EXPECT_EQ(set.overlap_splits, size_t(nv));
    // The flap's faces do overlap the wall's: the split is real.
    bool any = false;
    for (uint32_t c : set.charts[1].faces)
        for (uint32_t a : set.charts[0].faces) any = any || trianglesOverlap(set.face_uv[c], set.face_uv[a]);
    EXPECT_TRUE(any);
    // The face of C next to B (column 8, second face of row 0) overlaps a
    // face of B or A and is not in their chart.
    EXPECT_EQ(set.chart_of_face[2 * 8 + 1], 1u);
}

TEST(Charts, CornerBehindTheChosenCameraUsesTheNextCandidate) {
    // Photo 0 at the origin looking along +z; photo 1 ten metres behind it.
    Mesh m;
    m.positions = {{0, 0, 5}, {1, 0, 5}, {0, 1, -1},   // face 0: a corner behind photo 0
                   {2, 0, 5}, {3, 0, 5}, {2, 1, 0},    // face 1: a corner exactly on its plane
                   {4, 0, 5}, {5, 0, 5}, {4, 1, -2},   // face 2: only photo 0 as candidate
                   {0, 2, 5}, {1, 2, 5}, {0, 3, 5}};   // face 3: fine in photo 0
    m.faces = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}, {9, 10, 11}};
    const std::vector<ViewProjection> views = {view(), view(Pose::fromColmap(1, 0, 0, 0, {0, 0, 10}))};
    const ViewSelection sel = selection({{0, 1}, {0, 1}, {0}, {0, 1}}, 2);
    std::vector<std::string> warnings;
    vktex::log::setSink([&](vktex::log::Level level, std::string_view msg) {
        if (level == vktex::log::Level::Warn) warnings.emplace_back(msg);
    });
    const ChartSet set = buildCharts(m, vktex::buildFaceAdjacency(m), sel, views);
    vktex::log::setSink({});
    expectConsistent(m, set);
    EXPECT_EQ(set.chart_photo, (List{1, 1, ViewSelection::kNoPhoto, 0}));
    EXPECT_EQ(set.recharted_faces, 2u);
    EXPECT_EQ(set.unseen_faces, 1u);
    EXPECT_EQ(set.chart_of_face[2], ChartSet::kNoChart);
    EXPECT_EQ(set.face_uv[2], (Tri{}));
    const glm::dvec3 p = m.positions[2] + glm::dvec3(0, 0, 10);
    EXPECT_EQ(set.face_uv[0][2], views[1].frame.toPixel({p.x / p.z, p.y / p.z}));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("1 faces are seen only by photos that have one of their corners behind the camera"),
              std::string::npos)
        << warnings[0];
}

TEST(Charts, UnseenFacesHaveNoChart) {
    Mesh m;
    addSheet(m, 2, 1, [](int i, int j) { return glm::dvec3(i, j, 10.0); });
    const ChartSet set = buildCharts(m, vktex::buildFaceAdjacency(m), selection({{0}, {}, {}, {0}}, 1), {view()});
    expectConsistent(m, set);
    EXPECT_EQ(set.unseen_faces, 2u);
    EXPECT_EQ(set.chart_of_face, (List{0, ChartSet::kNoChart, ChartSet::kNoChart, 0}));  // 0 and 3 share an edge
    EXPECT_EQ(set.chart_photo, (List{0, ViewSelection::kNoPhoto, ViewSelection::kNoPhoto, 0}));
}

TEST(Charts, Deterministic) {
    const std::vector<glm::dvec2> xz = {{-3, 10}, {-1.5, 10}, {0, 10}, {1, 5}, {0, 5}, {-1.5, 5}, {-2.5, 6}};
    Mesh m;
    addSheet(m, 6, 5, [&](int i, int j) { return glm::dvec3(xz[size_t(i)].x, -1.0 + 0.4 * j, xz[size_t(i)].y); });
    std::vector<List> candidates;
    for (size_t f = 0; f < m.faces.size(); ++f) candidates.push_back(f % 7 == 3 ? List{1, 0} : List{0, 1});
    const std::vector<ViewProjection> views = {view(), view(Pose::fromColmap(1, 0.1, 0, 0, {0.2, 0, 1}))};
    const vktex::FaceAdjacency adjacency = vktex::buildFaceAdjacency(m);
    const ChartSet a = buildCharts(m, adjacency, selection(candidates, 2), views);
    const ChartSet b = buildCharts(m, adjacency, selection(candidates, 2), views);
    expectConsistent(m, a);
    ASSERT_EQ(a.charts.size(), b.charts.size());
    for (size_t c = 0; c < a.charts.size(); ++c) {
        EXPECT_EQ(a.charts[c].photo, b.charts[c].photo);
        EXPECT_EQ(a.charts[c].faces, b.charts[c].faces);
        EXPECT_EQ(a.charts[c].uv_min, b.charts[c].uv_min);
        EXPECT_EQ(a.charts[c].uv_max, b.charts[c].uv_max);
    }
    EXPECT_EQ(a.chart_of_face, b.chart_of_face);
    EXPECT_EQ(a.chart_photo, b.chart_photo);
    EXPECT_EQ(a.face_uv, b.face_uv);
    EXPECT_EQ(a.overlap_splits, b.overlap_splits);
    EXPECT_GT(a.overlap_splits, 0u);
}

TEST(Charts, BadInputIsAnError) {
    Mesh m;
    addSheet(m, 2, 1, [](int i, int j) { return glm::dvec3(i, j, 10.0); });
    const vktex::FaceAdjacency adjacency = vktex::buildFaceAdjacency(m);
    auto errorOf = [&](const ViewSelection& sel, const std::vector<ViewProjection>& views, double scale = 1.0,
                       const vktex::FaceAdjacency* adj = nullptr) -> std::string {
        try {
            vktex::ChartOptions options;
            options.texel_scale = scale;
            buildCharts(m, adj ? *adj : adjacency, sel, views, options);
        } catch (const Error& e) {
            return e.what();
        }
        return "(no error)";
    };
    EXPECT_EQ(errorOf(allIn(4, 0), {view()}), "(no error)");
    std::string e = errorOf(allIn(3, 0), {view()});
    EXPECT_NE(e.find("the view selection has 3 faces, the mesh 4"), std::string::npos) << e;
    e = errorOf(selection({{0}, {0}, {0, 2}, {0}}, 3), {view(), view()});
    EXPECT_NE(e.find("face 2 has candidate photo 2; expected < 2"), std::string::npos) << e;
    e = errorOf(allIn(4, 0), {view()}, 0.0);
    EXPECT_NE(e.find("texel_scale is 0; expected a finite value > 0"), std::string::npos) << e;
    vktex::FaceAdjacency bad = adjacency;
    bad.offsets.pop_back();
    e = errorOf(allIn(4, 0), {view()}, 1.0, &bad);
    EXPECT_NE(e.find("the face adjacency has 4 offsets"), std::string::npos) << e;
    bad = adjacency;
    std::swap(bad.offsets[1], bad.offsets[2]);
    e = errorOf(allIn(4, 0), {view()}, 1.0, &bad);
    EXPECT_NE(e.find("the face adjacency's offsets decrease at face"), std::string::npos) << e;
    ViewSelection sel = allIn(4, 0);
    std::swap(sel.offsets[2], sel.offsets[3]);
    sel.offsets[2] = 4;
    e = errorOf(sel, {view()});
    EXPECT_NE(e.find("the view selection's offsets decrease at face 2 (4 then 2)"), std::string::npos) << e;
    bad = adjacency;
    bad.neighbours[0] = 9;
    e = errorOf(allIn(4, 0), {view()}, 1.0, &bad);
    EXPECT_NE(e.find("face adjacency entry 0 is face 9; expected < 4"), std::string::npos) << e;
}
