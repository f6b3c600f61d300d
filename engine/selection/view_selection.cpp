#include "selection/view_selection.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vktex {
namespace {

// The texel sampler stores a candidate's rank in 6 bits (view_selection.h).
constexpr uint32_t kMaxCandidatesLimit = 63;

struct Candidate {
    double score = 0;
    uint32_t photo = 0;
    uint32_t entry = 0;  // index into the input stats
};

bool better(const Candidate& a, const Candidate& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.photo < b.photo;
}

}  // namespace

void checkSelectionInput(const std::vector<FaceViewStats>& stats, size_t face_count, size_t photo_count,
                         const ViewSelectionOptions& options) {
    if (options.max_candidates < 1 || options.max_candidates > kMaxCandidatesLimit)
        throw Error(cat("view selection: max_candidates is ", options.max_candidates, "; expected 1 to ",
                        kMaxCandidatesLimit));
    if (!options.keep_fallbacks.empty() && options.keep_fallbacks.size() != face_count)
        throw Error(cat("view selection: keep_fallbacks has ", options.keep_fallbacks.size(), " entries for ",
                        face_count, " faces"));
    if (std::isnan(options.fully_visible_fraction))
        throw Error("view selection: fully_visible_fraction is NaN; expected a fraction (0 to 1)");
    for (size_t i = 0; i < stats.size(); ++i) {
        const FaceViewStats& s = stats[i];
        if (s.face >= face_count)
            throw Error(cat("view selection: stats entry ", i, " (face ", s.face, ", photo ", s.photo,
                            "): face index out of range; expected < ", face_count, " (the mesh's face count)"));
    }
    checkStatsOrder(stats, photo_count, "view selection");
}

DataTerm parseDataTerm(std::string_view name) {
    if (name == "gmi") return DataTerm::Gmi;
    if (name == "area") return DataTerm::Area;
    throw Error(cat("unknown data term '", name, "' (expected one of: gmi, area)"));
}

const char* dataTermName(DataTerm term) {
    switch (term) {
        case DataTerm::Gmi: return "gmi";
        case DataTerm::Area: return "area";
    }
    return "unknown";
}

double dataTerm(const FaceViewStats& stats, DataTerm term) {
    // A sub-pixel face has one sample (at its centroid) standing for its
    // whole projection: it weighs as the fraction of a pixel it covers, so a
    // view where the face spans pixels beats one where it is a speck (often
    // edge-on on a silhouette, where the one gradient sample is the
    // silhouette's contrast, not the face's texture).
    const bool speck = stats.visible_pixels == 0 && stats.subpixel;
    const double footprint = std::clamp(double(stats.projected_area), 0.0, 1.0);
    switch (term) {
        case DataTerm::Gmi: return (speck ? stats.gmi * footprint : stats.gmi) * double(stats.mean_cos) * double(stats.mean_cos);
        case DataTerm::Area: {
            const double pixels = speck ? footprint : double(stats.visible_pixels);
            return pixels * double(stats.mean_cos);
        }
    }
    return 0.0;
}

ViewSelection selectViews(const std::vector<FaceViewStats>& stats, size_t face_count, size_t photo_count,
                          const ViewSelectionOptions& options) {
    checkSelectionInput(stats, face_count, photo_count, options);

    ViewSelection out;
    out.offsets.assign(face_count + 1, 0);
    out.chosen_stats.assign(face_count, ViewSelection::kNoPhoto);
    out.faces_per_photo.assign(photo_count, 0);
    out.photos.reserve(std::min(stats.size(), face_count * size_t(options.max_candidates)));
    out.scores.reserve(out.photos.capacity());

    // Scratch for one face's candidates, reused (a face has at most
    // photo_count entries).
    std::vector<Candidate> candidates;
    size_t next = 0;  // first stats entry of the current face
    for (size_t face = 0; face < face_count; ++face) {
        candidates.clear();
        for (; next < stats.size() && stats[next].face == face; ++next) {
            const FaceViewStats& s = stats[next];
            if (s.visible_pixels == 0 && !s.subpixel) continue;
            const double score = dataTerm(s, options.term);
            if (!(std::isfinite(score) && score > 0.0)) continue;
            candidates.push_back({score, s.photo, uint32_t(next)});
        }
        if (!candidates.empty()) {
            std::sort(candidates.begin(), candidates.end(), better);
            const Candidate& best = candidates.front();
            const FaceViewStats& chosen = stats[best.entry];
            // Counting pixel centres inside a triangle misses its area by up
            // to about its perimeter / 2 in pixels (~2.3 sqrt(area)): a small
            // face may look partly hidden when nothing hides it. Only a
            // deficit beyond that noise asks for fallbacks.
            const double area = double(chosen.projected_area);
            const double hidden = area - double(chosen.visible_pixels);
            const bool fully_visible = chosen.visible_fraction >= options.fully_visible_fraction ||
                                       hidden <= kPixelCountNoise * std::sqrt(std::max(area, 0.0));
            const bool forced = !options.keep_fallbacks.empty() && options.keep_fallbacks[face] != 0;
            const size_t keep =
                fully_visible && !forced ? 1 : std::min<size_t>(options.max_candidates, candidates.size());
            for (size_t k = 0; k < keep; ++k) {
                out.photos.push_back(candidates[k].photo);
                out.scores.push_back(float(candidates[k].score));
            }
            out.chosen_stats[face] = best.entry;
            ++out.faces_per_photo[best.photo];
        } else {
            ++out.unseen_faces;
        }
        out.offsets[face + 1] = uint32_t(out.photos.size());
    }
    return out;
}

}  // namespace vktex
