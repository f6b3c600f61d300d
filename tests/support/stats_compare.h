// GPU per-(face, photo) statistics against the CPU reference's
// (visibility/face_stats.h): entry by entry, in order; faces, photos, pixel
// counts, flags and projected areas exactly, the float sums within
// kStatsRelTolerance (relative, at least absolute for values below 1).
#pragma once

#include <vector>

#include "visibility/face_stats.h"

namespace vktex::test {

// GPU and CPU run the same float code (face_stats_shared.h); this bounds what a
// non-IEEE sqrt/division on a real GPU may change.
inline constexpr double kStatsRelTolerance = 1e-5;

// gtest assertions; `what` prefixes each failure message.
void expectSameStats(const std::vector<FaceViewStats>& gpu, const std::vector<FaceViewStats>& cpu,
                     const char* what = "");

}  // namespace vktex::test
