// View selection on hand-built statistics: ranking by each data term, ties,
// how many candidates a face keeps, the per-photo and unseen counts, and the
// errors on malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "selection/view_selection.h"

using vktex::DataTerm;
using vktex::Error;
using vktex::FaceViewStats;
using vktex::selectViews;
using vktex::ViewSelection;
using vktex::ViewSelectionOptions;

namespace {

// A partly visible entry (below the default fully-visible fraction).
FaceViewStats entry(uint32_t face, uint32_t photo, double gmi, uint32_t pixels = 10, float cos = 1.0f,
                    float fraction = 0.5f) {
    FaceViewStats s;
    s.face = face;
    s.photo = photo;
    s.gmi = gmi;
    s.visible_pixels = pixels;
    s.mean_cos = cos;
    s.visible_fraction = fraction;
    s.projected_area = float(pixels) / fraction;
    return s;
}

// Options ranking by the gradient term (the default is the area term).
ViewSelectionOptions gmi() {
    ViewSelectionOptions o;
    o.term = DataTerm::Gmi;
    return o;
}

std::vector<uint32_t> candidates(const ViewSelection& v, size_t face) {
    auto c = v.candidates(face);
    return {c.begin(), c.end()};
}

std::string errorOf(const std::vector<FaceViewStats>& stats, size_t faces, size_t photos,
                    const ViewSelectionOptions& options = {}) {
    try {
        selectViews(stats, faces, photos, options);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST(ViewSelection, DataTerms) {
    EXPECT_EQ(ViewSelectionOptions{}.term, DataTerm::Area);
    FaceViewStats s = entry(0, 0, 2.5, 40, 0.5f);
    EXPECT_EQ(vktex::dataTerm(s, DataTerm::Gmi), 2.5 * 0.25);  // gmi x cos^2
    EXPECT_EQ(vktex::dataTerm(s, DataTerm::Area), 20.0);       // pixels x cos
    // A sub-pixel face weighs as the fraction of a pixel it covers...
    FaceViewStats sub = entry(0, 0, 0.25, 0, 0.75f);
    sub.subpixel = true;
    sub.projected_area = 0.5f;
    EXPECT_EQ(vktex::dataTerm(sub, DataTerm::Area), 0.5 * 0.75);
    EXPECT_EQ(vktex::dataTerm(sub, DataTerm::Gmi), 0.25 * 0.5 * 0.75 * 0.75);
    // ... at most one pixel.
    sub.projected_area = 3.0f;
    EXPECT_EQ(vktex::dataTerm(sub, DataTerm::Area), 0.75);
    EXPECT_EQ(vktex::dataTerm(sub, DataTerm::Gmi), 0.25 * 0.75 * 0.75);
    // No pixel and not sub-pixel: nothing.
    EXPECT_EQ(vktex::dataTerm(entry(0, 0, 0.0, 0), DataTerm::Area), 0.0);
}

TEST(ViewSelection, GmiPenalizesForeshortening) {
    // Equal gradient sums; the grazing view (cos 0.5) loses to the frontal
    // one (cos 0.9) by cos^2.
    const std::vector<FaceViewStats> stats = {entry(0, 0, 4.0, 10, 0.5f), entry(0, 1, 4.0, 10, 0.9f)};
    const ViewSelection v = selectViews(stats, 1, 2, gmi());
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{1, 0}));
    EXPECT_EQ(v.scores, (std::vector<float>{float(4.0 * double(0.9f) * double(0.9f)), 1.0f}));
}

TEST(ViewSelection, RanksByGmiBestFirst) {
    const std::vector<FaceViewStats> stats = {entry(0, 0, 1.0), entry(0, 1, 3.0), entry(0, 2, 2.0),
                                              entry(0, 3, 0.5)};
    const ViewSelection v = selectViews(stats, 1, 4, gmi());
    ASSERT_EQ(v.faceCount(), 1u);
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{1, 2, 0, 3}));
    EXPECT_EQ(v.scores, (std::vector<float>{3.0f, 2.0f, 1.0f, 0.5f}));
    EXPECT_EQ(v.chosen(0), 1u);
    EXPECT_EQ(v.chosen_stats, (std::vector<uint32_t>{1}));
    EXPECT_EQ(v.offsets, (std::vector<uint32_t>{0, 4}));
}

TEST(ViewSelection, RanksByAreaTimesCosine) {
    // GMI would pick photo 0; the area term (pixels x cos) picks photo 1.
    const std::vector<FaceViewStats> stats = {entry(0, 0, 9.0, 100, 0.2f), entry(0, 1, 1.0, 50, 0.8f),
                                              entry(0, 2, 5.0, 30, 1.0f)};
    ViewSelectionOptions options;
    options.term = DataTerm::Area;
    const ViewSelection v = selectViews(stats, 1, 3, options);
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{1, 2, 0}));
    EXPECT_EQ(v.scores, (std::vector<float>{40.0f, 30.0f, 20.0f}));
    EXPECT_EQ(v.chosen_stats[0], 1u);
}

TEST(ViewSelection, TiesGoToTheLowerPhotoIndex) {
    const std::vector<FaceViewStats> stats = {entry(0, 2, 1.0), entry(0, 5, 2.0), entry(0, 7, 2.0),
                                              entry(0, 9, 1.0)};
    const ViewSelection v = selectViews(stats, 1, 10, gmi());
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{5, 7, 2, 9}));
    EXPECT_EQ(v.chosen(0), 5u);
}

TEST(ViewSelection, FullyVisibleFaceKeepsOnlyTheChosenPhoto) {
    std::vector<FaceViewStats> stats = {entry(0, 0, 1.0), entry(0, 1, 3.0, 10, 1.0f, 0.98f), entry(0, 2, 2.0)};
    ViewSelection v = selectViews(stats, 1, 3, gmi());
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{1}));
    // Only the CHOSEN photo's fraction matters: a fully visible fallback does
    // not cut the list.
    stats = {entry(0, 0, 1.0, 10, 1.0f, 1.0f), entry(0, 1, 3.0, 10000, 1.0f, 0.97f)};
    v = selectViews(stats, 1, 2, gmi());
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{1, 0}));
    // The threshold is an option.
    ViewSelectionOptions options = gmi();
    options.fully_visible_fraction = 0.5f;
    stats = {entry(0, 0, 1.0, 10, 1.0f, 0.5f), entry(0, 1, 0.5)};
    v = selectViews(stats, 1, 2, options);
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{0}));
}

// A hidden area within the pixel-count noise (sqrt(area)) is not occlusion.
TEST(ViewSelection, PixelCountNoiseIsNotOcclusion) {
    // 9 px face, 7 seen: 2 missing <= sqrt(9) = 3.
    std::vector<FaceViewStats> stats = {entry(0, 0, 1.0, 7, 1.0f, 7.0f / 9.0f), entry(0, 1, 0.5)};
    EXPECT_EQ(candidates(selectViews(stats, 1, 2, gmi()), 0), (std::vector<uint32_t>{0}));
    // 9 px face, 5 seen: 4 missing > 3: fallbacks.
    stats = {entry(0, 0, 1.0, 5, 1.0f, 5.0f / 9.0f), entry(0, 1, 0.5)};
    EXPECT_EQ(candidates(selectViews(stats, 1, 2, gmi()), 0), (std::vector<uint32_t>{0, 1}));
    // 10000 px face, 9500 seen: 500 missing > 100.
    stats = {entry(0, 0, 1.0, 9500, 1.0f, 0.95f), entry(0, 1, 0.5)};
    EXPECT_EQ(candidates(selectViews(stats, 1, 2, gmi()), 0), (std::vector<uint32_t>{0, 1}));
}

TEST(ViewSelection, PartlyVisibleFaceKeepsUpToMaxCandidates) {
    std::vector<FaceViewStats> stats;
    for (uint32_t p = 0; p < 6; ++p) stats.push_back(entry(0, p, 1.0 + p));
    ViewSelectionOptions options = gmi();
    options.max_candidates = 3;
    const ViewSelection v = selectViews(stats, 1, 6, options);
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{5, 4, 3}));
    EXPECT_EQ(v.scores, (std::vector<float>{6.0f, 5.0f, 4.0f}));
    options.max_candidates = 1;
    EXPECT_EQ(candidates(selectViews(stats, 1, 6, options), 0), (std::vector<uint32_t>{5}));
}

TEST(ViewSelection, OnlyPhotosThatSeeTheFaceWithAPositiveScore) {
    FaceViewStats unseen = entry(0, 0, 5.0, 0);  // no pixel, not subpixel
    FaceViewStats zero = entry(0, 1, 0.0);
    FaceViewStats nan = entry(0, 2, std::numeric_limits<double>::quiet_NaN());
    FaceViewStats inf = entry(0, 3, std::numeric_limits<double>::infinity());
    FaceViewStats negative = entry(0, 4, -1.0);
    FaceViewStats sub = entry(0, 5, 0.1, 0);
    sub.subpixel = true;
    sub.projected_area = 0.5f;
    FaceViewStats speck = entry(0, 6, 0.1, 0);  // sub-pixel with no area: weighs nothing
    speck.subpixel = true;
    speck.projected_area = 0.0f;
    const ViewSelection v = selectViews({unseen, zero, nan, inf, negative, sub, speck}, 1, 7, gmi());
    EXPECT_EQ(candidates(v, 0), (std::vector<uint32_t>{5}));
    EXPECT_EQ(v.chosen_stats[0], 5u);
}

TEST(ViewSelection, CountsUnseenFacesAndFacesPerPhoto) {
    // Face 0: photo 2; face 1: no entry; face 2: only a zero score (unseen);
    // face 3: photo 0; face 4: photo 2; face 5 (last): no entry.
    const std::vector<FaceViewStats> stats = {entry(0, 1, 1.0), entry(0, 2, 2.0), entry(2, 0, 0.0),
                                              entry(3, 0, 4.0), entry(3, 2, 3.0), entry(4, 2, 1.0)};
    const ViewSelection v = selectViews(stats, 6, 3, gmi());
    ASSERT_EQ(v.faceCount(), 6u);
    EXPECT_EQ(v.offsets, (std::vector<uint32_t>{0, 2, 2, 2, 4, 5, 5}));
    EXPECT_EQ(v.photos, (std::vector<uint32_t>{2, 1, 0, 2, 2}));
    const uint32_t none = ViewSelection::kNoPhoto;
    EXPECT_EQ(v.chosen_stats, (std::vector<uint32_t>{1, none, none, 3, 5, none}));
    EXPECT_EQ(v.chosen(1), none);
    EXPECT_EQ(v.chosen(2), none);
    EXPECT_TRUE(v.candidates(5).empty());
    EXPECT_EQ(v.unseen_faces, 3u);
    EXPECT_EQ(v.faces_per_photo, (std::vector<uint32_t>{1, 0, 2}));
}

TEST(ViewSelection, NoStatsAtAll) {
    const ViewSelection v = selectViews({}, 3, 2);
    EXPECT_EQ(v.offsets, (std::vector<uint32_t>{0, 0, 0, 0}));
    EXPECT_EQ(v.unseen_faces, 3u);
    EXPECT_EQ(v.faces_per_photo, (std::vector<uint32_t>{0, 0}));
    EXPECT_EQ(selectViews({}, 0, 0).faceCount(), 0u);
}

TEST(ViewSelection, BadInputNamesTheEntry) {
    std::string e = errorOf({entry(0, 0, 1.0), entry(4, 0, 1.0)}, 4, 1);
    EXPECT_NE(e.find("stats entry 1 (face 4, photo 0)"), std::string::npos) << e;
    EXPECT_NE(e.find("face index out of range; expected < 4"), std::string::npos) << e;

    e = errorOf({entry(0, 0, 1.0), entry(1, 3, 1.0)}, 2, 3);
    EXPECT_NE(e.find("stats entry 1 (face 1, photo 3)"), std::string::npos) << e;
    EXPECT_NE(e.find("photo index out of range; expected < 3"), std::string::npos) << e;

    e = errorOf({entry(1, 0, 1.0), entry(0, 1, 1.0)}, 2, 2);
    EXPECT_NE(e.find("stats entry 1 (face 0, photo 1) follows entry 0 (face 1, photo 0)"), std::string::npos) << e;
    EXPECT_NE(e.find("sorted by (face, photo)"), std::string::npos) << e;

    e = errorOf({entry(0, 1, 1.0), entry(0, 0, 1.0)}, 1, 2);
    EXPECT_NE(e.find("stats entry 1 (face 0, photo 0) follows entry 0 (face 0, photo 1)"), std::string::npos) << e;

    e = errorOf({entry(0, 1, 1.0), entry(0, 1, 2.0)}, 1, 2);
    EXPECT_NE(e.find("stats entry 1 (face 0, photo 1) follows entry 0 (face 0, photo 1)"), std::string::npos) << e;
    EXPECT_NE(e.find("without duplicates"), std::string::npos) << e;

    ViewSelectionOptions options;
    options.max_candidates = 0;
    e = errorOf({}, 1, 1, options);
    EXPECT_NE(e.find("max_candidates is 0; expected 1 to 63"), std::string::npos) << e;
    options.max_candidates = 64;
    e = errorOf({}, 1, 1, options);
    EXPECT_NE(e.find("max_candidates is 64; expected 1 to 63"), std::string::npos) << e;
    options.max_candidates = 63;
    EXPECT_EQ(errorOf({}, 1, 1, options), "(no error)");
}

TEST(ViewSelection, ParseDataTerm) {
    EXPECT_EQ(vktex::parseDataTerm("gmi"), DataTerm::Gmi);
    EXPECT_EQ(vktex::parseDataTerm("area"), DataTerm::Area);
    EXPECT_STREQ(vktex::dataTermName(DataTerm::Gmi), "gmi");
    EXPECT_STREQ(vktex::dataTermName(DataTerm::Area), "area");
    for (const char* bad : {"GMI", "", "areas", "mrf"}) {
        try {
            vktex::parseDataTerm(bad);
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()), std::string("unknown data term '") + bad + "' (expected one of: gmi, area)");
        }
    }
}
