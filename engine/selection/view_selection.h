// View selection: for every face, the photos that may texture it, best first,
// from the per-(face, photo) statistics of the visibility stage. The first is
// the face's chosen photo; the others are the fallbacks the texel sampler uses
// where the chosen photo does not see a texel (a large triangle partly hidden
// behind a column).
//
// Data terms (higher is better):
//   Area  visible projected area x mean cosine (visible_pixels * mean_cos):
//         the default. Measured with ../shared/eval on the synthetic scenes it
//         beats the gradient term (stone: 38.2 dB against 36.3 dB).
//   Gmi   the integral of the photo's gradient magnitude over the face's
//         visible pixels inside a surface (FaceViewStats::gmi; Waechter et al.
//         2014), times mean_cos^2: prefers close, sharp, unoccluded views. The
//         cos^2 is ours: on its own GMI barely penalizes foreshortening (a
//         texture squeezed into fewer pixels has proportionally larger
//         gradients, and aliasing at grazing angles adds more), so on the
//         stone scene plain GMI chose grazing views for 12% of the faces and
//         scored 22.9 dB.
// A sub-pixel face (no pixel, one centroid sample) weighs by the fraction of
// a pixel it covers (projected_area, at most 1) in both terms.
// Ties (equal score) go to the lower photo index, so the result is
// deterministic. A photo is a candidate of a face only if it sees the face
// (visible_pixels > 0 or subpixel) and the score is > 0 and finite.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "visibility/face_stats.h"

namespace vktex {

enum class DataTerm { Gmi, Area };

// "gmi" / "area"; throws vktex::Error listing the accepted names otherwise.
DataTerm parseDataTerm(std::string_view name);
const char* dataTermName(DataTerm term);

struct ViewSelectionOptions {
    DataTerm term = DataTerm::Area;
    // Candidates kept per face, the chosen photo included (at least 1). The
    // texel sampler stores a candidate's rank in 6 bits, so at most 63.
    uint32_t max_candidates = 8;
    // A face whose chosen photo sees at least this fraction of it
    // (FaceViewStats::visible_fraction) keeps only the chosen photo as
    // candidate: fallbacks are only needed where the chosen view is partly
    // occluded, and each candidate costs sampling work.
    float fully_visible_fraction = 0.98f;
    // Per face (empty: none), 1 keeps every candidate even when the chosen
    // photo sees all of the face: faces near a border of the mesh, where the
    // texel sampler's silhouette guard may need another photo.
    std::vector<uint8_t> keep_fallbacks;
};

// A face also counts as fully visible when its hidden area (projected_area -
// visible_pixels) is within kPixelCountNoise * sqrt(projected_area) pixels:
// the error of counting pixel centres on a triangle that size. Without it,
// nearly every small face of a dense scan asks for fallbacks (on the 175k-face
// Sceaux mesh: 714k fallback tiles of 8 x 8 texels over 11 photos).
inline constexpr double kPixelCountNoise = 1.0;

struct ViewSelection {
    static constexpr uint32_t kNoPhoto = 0xFFFFFFFFu;
    // Per face, candidates best first: photos[offsets[f] .. offsets[f + 1]),
    // score[...] their data term; empty for a face no photo sees.
    std::vector<uint32_t> offsets;  // face_count + 1
    std::vector<uint32_t> photos;   // photo indices (FaceViewStats::photo)
    std::vector<float> scores;
    // Per face, the index into `stats` (the input) of the chosen photo's
    // entry, or kNoPhoto.
    std::vector<uint32_t> chosen_stats;

    size_t faceCount() const { return offsets.empty() ? 0 : offsets.size() - 1; }
    uint32_t chosen(size_t face) const {
        return offsets[face] == offsets[face + 1] ? kNoPhoto : photos[offsets[face]];
    }
    std::span<const uint32_t> candidates(size_t face) const {
        return {photos.data() + offsets[face], photos.data() + offsets[face + 1]};
    }
    size_t unseen_faces = 0;                 // faces without any candidate
    std::vector<uint32_t> faces_per_photo;   // faces whose chosen photo it is, per photo index
};

// The data term of one entry (see above).
double dataTerm(const FaceViewStats& stats, DataTerm term);

// `stats` sorted by (face, photo), as VisibilityRun::stats; every face index
// must be < face_count and every photo index < photo_count (else
// vktex::Error naming the entry; also for an entry out of order or a repeated
// (face, photo), and for max_candidates outside 1..63 or a NaN
// fully_visible_fraction).
// The input contract above, on its own (selectViewsForMethod checks the same).
void checkSelectionInput(const std::vector<FaceViewStats>& stats, size_t face_count, size_t photo_count,
                         const ViewSelectionOptions& options);

ViewSelection selectViews(const std::vector<FaceViewStats>& stats, size_t face_count, size_t photo_count,
                          const ViewSelectionOptions& options = {});

}  // namespace vktex
