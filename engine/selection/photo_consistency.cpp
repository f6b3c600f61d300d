// Photo-consistency rejection: exposure offsets by robust medians, then a
// per-face mean-shift consensus in log-RGB (see photo_consistency.h).
#include "selection/photo_consistency.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <future>

#include "core/error.h"
#include "core/log.h"

namespace vktex {
namespace {

// Histogram of residuals for the exposure medians: [-kResidualRange,
// kResidualRange) in kResidualBins bins of 1/128 (0.8%, under 3% of the
// default max_distance). Beyond +-2 (a factor 7.4) a residual is an outlier
// whatever its size, so clamping it into the end bin leaves the median as is.
// Fixed bins keep the memory at 6 KiB per photo and the median exact up to a
// bin, independent of summation order.
constexpr double kResidualRange = 2.0;
constexpr size_t kResidualBins = 512;
// Face ranges worked on side by side (fixed, so the split never depends on the machine).
constexpr size_t kThreads = 2;

struct FaceRange {
    size_t begin = 0, end = 0;  // entries [begin, end) of the input
    size_t voters = 0;
};

void checkInput(const std::vector<FaceViewStats>& stats, size_t photo_count, const ConsistencyOptions& o) {
    if (!(o.max_distance > 0.0) || !std::isfinite(o.max_distance))
        throw Error(cat("photo consistency: max_distance is ", o.max_distance,
                        "; expected a positive distance in log-RGB units (default 0.3)"));
    if (!(o.exposure_allowance >= 0.0) || !std::isfinite(o.exposure_allowance))
        throw Error(cat("photo consistency: exposure_allowance is ", o.exposure_allowance,
                        "; expected a log-RGB distance >= 0 (default ln 1.3)"));
    if (std::isnan(o.min_visible_fraction))
        throw Error("photo consistency: min_visible_fraction is NaN; expected a fraction (0 to 1)");
    if (o.min_photos < 3)
        throw Error(cat("photo consistency: min_photos is ", o.min_photos,
                        "; expected at least 3 (a consensus needs 2 photos against 1)"));
    for (size_t i = 0; i < stats.size(); ++i) {
        const FaceViewStats& s = stats[i];
        const auto where = [&] {
            return cat("photo consistency: stats entry ", i, " (face ", s.face, ", photo ", s.photo, ")");
        };
        if (s.photo >= photo_count)
            throw Error(cat(where(), ": photo index out of range; expected < ", photo_count, " (the photo count)"));
        for (int c = 0; c < 3; ++c) {
            const float v = s.mean_colour[c];
            if (!std::isfinite(v) || v < 0.0f || v > 1.0f + kMeanColourSlack)
                throw Error(cat(where(), ": mean_colour channel ", c, " is ", v, "; expected 0 to 1"));
        }
        if (i > 0) {
            const FaceViewStats& p = stats[i - 1];
            if (s.face < p.face || (s.face == p.face && s.photo <= p.photo))
                throw Error(cat(where(), " follows entry ", i - 1, " (face ", p.face, ", photo ", p.photo,
                                "); expected entries sorted by (face, photo) without duplicates"));
        }
    }
}

// Median of v (reordered): the middle value, or the mean of the two middle ones.
double medianOf(std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return (n % 2 == 1) ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

glm::dvec3 channelMedian(const std::vector<glm::dvec3>& points, std::vector<double>& scratch) {
    glm::dvec3 m(0.0);
    for (int c = 0; c < 3; ++c) {
        scratch.clear();
        for (const glm::dvec3& p : points) scratch.push_back(p[c]);
        m[c] = medianOf(scratch);
    }
    return m;
}

// Euclidean log-RGB distance, each channel's difference first reduced by
// `dead_zone` (0 for photos with a measured exposure).
double distance(const glm::dvec3& x, const glm::dvec3& m, double dead_zone) {
    double sum = 0.0;
    for (int c = 0; c < 3; ++c) {
        const double d = std::max(std::abs(x[c] - m[c]) - dead_zone, 0.0);
        sum += d * d;
    }
    return std::sqrt(sum);
}

class ResidualHistograms {
public:
    explicit ResidualHistograms(size_t photos) : m_bins(photos * 3 * kResidualBins, 0), m_counts(photos, 0) {}

    void add(uint32_t photo, const glm::dvec3& residual) {
        for (int c = 0; c < 3; ++c) {
            const double u = (residual[c] + kResidualRange) / (2.0 * kResidualRange) * double(kResidualBins);
            const auto bin = static_cast<size_t>(std::clamp(std::floor(u), 0.0, double(kResidualBins - 1)));
            ++m_bins[(size_t(photo) * 3 + size_t(c)) * kResidualBins + bin];
        }
        ++m_counts[photo];
    }
    uint32_t count(uint32_t photo) const { return m_counts[photo]; }
    // Adds another range's counts (integers: the order does not matter).
    void merge(const ResidualHistograms& other) {
        for (size_t i = 0; i < m_bins.size(); ++i) m_bins[i] += other.m_bins[i];
        for (size_t i = 0; i < m_counts.size(); ++i) m_counts[i] += other.m_counts[i];
    }
    // Centre of the bin holding the lower median, per channel.
    glm::dvec3 median(uint32_t photo) const {
        glm::dvec3 m(0.0);
        const uint32_t rank = (m_counts[photo] + 1) / 2;  // 1-based
        for (int c = 0; c < 3; ++c) {
            const uint32_t* bins = &m_bins[(size_t(photo) * 3 + size_t(c)) * kResidualBins];
            uint32_t seen = 0;
            size_t b = 0;
            while (b + 1 < kResidualBins && (seen += bins[b]) < rank) ++b;
            m[c] = (double(b) + 0.5) / double(kResidualBins) * 2.0 * kResidualRange - kResidualRange;
        }
        return m;
    }

private:
    std::vector<uint32_t> m_bins;
    std::vector<uint32_t> m_counts;
};

}  // namespace

ConsistencyResult rejectInconsistentPhotos(const std::vector<FaceViewStats>& stats, size_t photo_count,
                                           const ConsistencyOptions& options) {
    checkInput(stats, photo_count, options);
    const size_t n = stats.size();
    std::vector<glm::dvec3> q(n);
    std::vector<uint8_t> voter(n);
    for (size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) q[i][c] = std::log(double(stats[i].mean_colour[c]) + kDarkOffset);
        voter[i] = stats[i].visible_pixels >= options.min_pixels &&
                           stats[i].visible_fraction >= options.min_visible_fraction
                       ? 1
                       : 0;
    }
    std::vector<FaceRange> faces;
    for (size_t i = 0; i < n; ++i) {
        if (i == 0 || stats[i].face != stats[i - 1].face) faces.push_back({i, i, 0});
        faces.back().end = i + 1;
        faces.back().voters += voter[i];
    }
    const auto checked = [&](const FaceRange& f) { return f.voters >= options.min_photos; };

    // Steps 2 to 4 treat each face on its own: the faces are split into
    // kThreads fixed ranges run side by side, and what the ranges produce
    // (integer histogram counts, rejections in face order) is combined in
    // range order, so the result does not depend on the scheduling.
    const auto ranges = [&](auto&& work) {
        std::array<size_t, kThreads + 1> cut{};
        for (size_t t = 0; t <= kThreads; ++t) cut[t] = faces.size() * t / kThreads;
        std::array<std::future<void>, kThreads - 1> others;
        for (size_t t = 1; t < kThreads; ++t)
            others[t - 1] = std::async(std::launch::async, [&, t] { work(t, cut[t], cut[t + 1]); });
        work(size_t{0}, cut[0], cut[1]);
        for (auto& other : others) other.get();
    };

    // 2. Exposure offsets, per photo and channel, relative to the face medians.
    std::vector<glm::dvec3> offset(photo_count, glm::dvec3(0.0));
    std::vector<uint8_t> measured(photo_count, 0);
    for (int pass = 0; pass < kExposurePasses; ++pass) {
        std::vector<ResidualHistograms> histograms(kThreads, ResidualHistograms(photo_count));
        ranges([&](size_t t, size_t begin, size_t end) {
            std::vector<glm::dvec3> points;
            std::vector<double> scratch;
            for (size_t k = begin; k < end; ++k) {
                const FaceRange& f = faces[k];
                if (!checked(f)) continue;
                points.clear();
                for (size_t i = f.begin; i < f.end; ++i)
                    if (voter[i]) points.push_back(q[i] - offset[stats[i].photo]);
                const glm::dvec3 m = channelMedian(points, scratch);
                for (size_t i = f.begin, j = 0; i < f.end; ++i)
                    if (voter[i]) histograms[t].add(stats[i].photo, points[j++] - m);
            }
        });
        for (size_t t = 1; t < kThreads; ++t) histograms[0].merge(histograms[t]);
        for (uint32_t p = 0; p < photo_count; ++p) {
            measured[p] = histograms[0].count(p) >= options.min_exposure_faces ? 1 : 0;
            if (measured[p]) offset[p] += histograms[0].median(p);
        }
    }

    // 3. and 4. Consensus per face, then rejection.
    const double sigma = options.max_distance * kKernelSigmaRatio;
    const auto deadZone = [&](uint32_t photo) { return measured[photo] ? 0.0 : options.exposure_allowance; };
    struct RangeResult {
        std::vector<size_t> rejected;
        std::vector<uint32_t> rejected_per_photo;
        size_t faces_checked = 0, faces_without_consensus = 0, faces_with_rejections = 0;
    };
    std::vector<RangeResult> parts(kThreads);
    ranges([&](size_t t, size_t begin, size_t end) {
        RangeResult& part = parts[t];
        part.rejected_per_photo.assign(photo_count, 0);
        std::vector<glm::dvec3> points;
        std::vector<double> scratch, dead;
        for (size_t r = begin; r < end; ++r) {
            const FaceRange& f = faces[r];
            if (!checked(f)) continue;
            ++part.faces_checked;
            points.clear();
            dead.clear();
            for (size_t i = f.begin; i < f.end; ++i)
                if (voter[i]) {
                    points.push_back(q[i] - offset[stats[i].photo]);
                    dead.push_back(deadZone(stats[i].photo));
                }
            glm::dvec3 mode = channelMedian(points, scratch);
            for (int it = 0; it < kMaxShiftIterations; ++it) {
                glm::dvec3 sum(0.0);
                double weight = 0.0;
                for (size_t k = 0; k < points.size(); ++k) {
                    const double d = distance(points[k], mode, dead[k]) / sigma;
                    const double w = std::exp(-0.5 * d * d);
                    sum += w * points[k];
                    weight += w;
                }
                if (!(weight > 0.0)) break;  // every voter far out of the kernel: stay at the median
                const glm::dvec3 next = sum / weight;
                const double shift = glm::length(next - mode);
                mode = next;
                if (shift < kShiftConvergence) break;
            }
            size_t support = 0;
            for (size_t k = 0; k < points.size(); ++k)
                if (distance(points[k], mode, dead[k]) <= options.max_distance) ++support;
            if (2 * support <= points.size()) {
                ++part.faces_without_consensus;
                continue;
            }
            bool any = false;
            for (size_t i = f.begin; i < f.end; ++i) {
                const uint32_t p = stats[i].photo;
                if (voter[i] && distance(q[i] - offset[p], mode, deadZone(p)) > options.max_distance) {
                    part.rejected.push_back(i);
                    ++part.rejected_per_photo[p];
                    any = true;
                }
            }
            if (any) ++part.faces_with_rejections;
        }
    });
    ConsistencyResult result;
    result.rejected_per_photo.assign(photo_count, 0);
    for (const RangeResult& part : parts) {
        result.rejected.insert(result.rejected.end(), part.rejected.begin(), part.rejected.end());
        for (size_t p = 0; p < photo_count; ++p) result.rejected_per_photo[p] += part.rejected_per_photo[p];
        result.faces_checked += part.faces_checked;
        result.faces_without_consensus += part.faces_without_consensus;
        result.faces_with_rejections += part.faces_with_rejections;
    }

    result.rejected_pairs = result.rejected.size();
    result.kept.reserve(n - result.rejected_pairs);
    for (size_t i = 0, r = 0; i < n; ++i) {
        if (r < result.rejected.size() && result.rejected[r] == i) {
            ++r;
            continue;
        }
        result.kept.push_back(stats[i]);
    }
    result.exposure.resize(photo_count);
    for (size_t p = 0; p < photo_count; ++p) result.exposure[p] = glm::vec3(glm::exp(offset[p]));
    result.exposure_measured = measured;
    log::debug(cat("photo consistency: ", result.rejected_pairs, " (face, photo) pairs rejected on ",
                   result.faces_with_rejections, " faces; ", result.faces_checked, " faces checked, ",
                   result.faces_without_consensus, " without a majority"));
    return result;
}

void spreadRejections(ConsistencyResult& result, const std::vector<FaceViewStats>& stats, size_t face_count,
                      std::span<const uint32_t> adjacency_offsets, std::span<const uint32_t> adjacency_neighbours) {
    if (adjacency_offsets.size() != face_count + 1 || adjacency_offsets.back() != adjacency_neighbours.size())
        throw Error(cat("photo consistency: the adjacency has ", adjacency_offsets.size(), " offsets for ", face_count,
                        " faces; expected face count + 1, the last one the neighbour count"));
    // Per face, its entries in `stats` (sorted by face).
    std::vector<uint32_t> first(face_count + 1, 0);
    for (const FaceViewStats& e : stats) {
        if (e.face >= face_count)
            throw Error(cat("photo consistency: stats name face ", e.face, "; expected < ", face_count));
        ++first[e.face + 1];
    }
    for (size_t f = 0; f < face_count; ++f) first[f + 1] += first[f];
    std::vector<uint8_t> dropped(stats.size(), 0);
    for (size_t i : result.rejected) dropped[i] = 1;
    std::vector<size_t> spread;
    for (size_t i : result.rejected) {
        const uint32_t f = stats[i].face, p = stats[i].photo;
        for (uint32_t k = adjacency_offsets[f]; k < adjacency_offsets[f + 1]; ++k) {
            const uint32_t g = adjacency_neighbours[k];
            if (g >= face_count) throw Error(cat("photo consistency: the adjacency names face ", g));
            size_t target = stats.size(), others = 0;
            for (uint32_t j = first[g]; j < first[g + 1]; ++j) {
                if (stats[j].photo == p)
                    target = j;
                else if (!dropped[j])
                    ++others;
            }
            if (target == stats.size() || dropped[target] || others == 0) continue;
            dropped[target] = 1;
            spread.push_back(target);
        }
    }
    if (spread.empty()) return;
    result.spread_pairs = spread.size();
    result.rejected.clear();
    result.kept.clear();
    std::fill(result.rejected_per_photo.begin(), result.rejected_per_photo.end(), 0u);
    result.faces_with_rejections = 0;
    uint32_t last_face = 0xFFFFFFFFu;
    for (size_t i = 0; i < stats.size(); ++i) {
        if (!dropped[i]) {
            result.kept.push_back(stats[i]);
            continue;
        }
        result.rejected.push_back(i);
        ++result.rejected_per_photo[stats[i].photo];
        if (stats[i].face != last_face) ++result.faces_with_rejections;
        last_face = stats[i].face;
    }
    result.rejected_pairs = result.rejected.size();
}

}  // namespace vktex
