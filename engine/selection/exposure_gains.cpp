#include "selection/exposure_gains.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <future>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "core/error.h"
#include "core/log.h"

namespace vktex {
namespace {

// IRLS stops once no log-gain moves by more than this between rounds: 400 times
// below what an 8-bit texel can show (one step at full scale is 1/255, 4e-3 in
// log).
constexpr double kConvergedLogGain = 1e-5;

constexpr int kChannels = 3;

// One usable observation of one channel.
struct Observation {
    uint32_t entry = 0;  // index into the input stats
    uint32_t photo = 0;
    double log_colour = 0;
    double weight = 0;  // base weight (pixels), robust weight applied separately
};

// The observations of one channel, grouped by face: observations of face slot
// i are obs[face_begin[i] .. face_begin[i + 1]). Only faces with >= 2 entries.
struct ChannelData {
    std::vector<Observation> obs;
    std::vector<uint32_t> face_begin{0};
    size_t faceCount() const { return face_begin.size() - 1; }
};

void checkInput(const std::vector<FaceViewStats>& stats, size_t photo_count, const ExposureOptions& o) {
    if (!(o.regularization > 0.0 && std::isfinite(o.regularization)))
        throw Error(cat("exposure gains: regularization is ", o.regularization, "; expected a finite value > 0"));
    if (!(o.robust_scale > 0.0))
        throw Error(cat("exposure gains: robust_scale is ", o.robust_scale, "; expected a value > 0 (log units)"));
    if (o.iterations < 0)
        throw Error(cat("exposure gains: iterations is ", o.iterations, "; expected >= 0"));
    if (o.max_weight_pixels == 0)
        throw Error("exposure gains: max_weight_pixels is 0; expected >= 1");
    if (!(o.min_gain > 0.0 && o.min_gain <= 1.0 && o.max_gain >= 1.0 && std::isfinite(o.max_gain)))
        throw Error(cat("exposure gains: gain clamp is [", o.min_gain, ", ", o.max_gain,
                        "]; expected finite bounds with 0 < min_gain <= 1 <= max_gain"));
    checkStatsOrder(stats, photo_count, "exposure gains");
}

// Fills `data` (its storage reused between channels).
void gatherChannel(const std::vector<FaceViewStats>& stats, int channel, const ExposureOptions& o, ChannelData& data) {
    data.obs.clear();
    data.obs.reserve(stats.size());
    data.face_begin.assign(1, 0);
    size_t i = 0;
    while (i < stats.size()) {
        const uint32_t face = stats[i].face;
        const size_t first = data.obs.size();
        for (; i < stats.size() && stats[i].face == face; ++i) {
            const FaceViewStats& s = stats[i];
            if (s.visible_pixels < o.min_pixels || s.visible_pixels == 0) continue;
            const double c = double(s.mean_colour[channel]);
            // Written so that NaN fails too.
            if (!(c >= kExposureMinColour && c <= kExposureMaxColour)) continue;
            const double pixels = double(std::min(s.visible_pixels, o.max_weight_pixels));
            data.obs.push_back({uint32_t(i), s.photo, std::log(c), std::sqrt(pixels)});
        }
        if (data.obs.size() - first >= 2)
            data.face_begin.push_back(uint32_t(data.obs.size()));
        else
            data.obs.resize(first);  // one view alone says nothing about gains
    }
}

// Per face slot, the weighted mean of (log colour + log-gain).
std::vector<double> faceMeans(const ChannelData& d, const std::vector<double>& robust, const Eigen::VectorXd& g) {
    std::vector<double> means(d.faceCount());
    for (size_t f = 0; f < d.faceCount(); ++f) {
        double sum = 0, weight = 0;
        for (uint32_t k = d.face_begin[f]; k < d.face_begin[f + 1]; ++k) {
            const double w = d.obs[k].weight * robust[k];
            sum += w * (d.obs[k].log_colour + g[d.obs[k].photo]);
            weight += w;
        }
        means[f] = sum / weight;
    }
    return means;
}

// Minimizes sum w (l_fp + g_p - a_f)^2 + lambda |g|^2 (w: base weight times
// robust weight) with the face unknowns a_f eliminated (a_f = the weighted mean
// of l_fp + g_p). With W_f the face's weight sum, the normal equations are
//   S g = r,  S_pp = lambda + sum_f w_fp (1 - w_fp / W_f),
//            S_pq = -sum_f w_fp w_fq / W_f  (faces seen by both p and q),
//            r_p  = sum_f w_fp (mean_f(l) - l_fp).
// S is sparse (photos sharing faces) and its pattern does not change between
// IRLS rounds: it is found and analysed once; each round refills its values
// and refactorizes. Only the lower triangle is stored (what the solver reads).
class ChannelSystem {
public:
    ChannelSystem(const ChannelData& data, size_t photo_count, double lambda, bool dense_fill)
        : m_data(data), m_photos(photo_count), m_lambda(lambda) {
        // Observations by photo, each photo's in face order (counting sort).
        m_obs_face.resize(data.obs.size());
        m_photo_begin.assign(photo_count + 1, 0);
        for (size_t f = 0; f < data.faceCount(); ++f)
            for (uint32_t k = data.face_begin[f]; k < data.face_begin[f + 1]; ++k) {
                m_obs_face[k] = uint32_t(f);
                ++m_photo_begin[data.obs[k].photo + 1];
            }
        for (size_t p = 0; p < photo_count; ++p) m_photo_begin[p + 1] += m_photo_begin[p];
        m_photo_obs.resize(data.obs.size());
        std::vector<uint32_t> fill(m_photo_begin.begin(), m_photo_begin.end() - 1);
        for (uint32_t k = 0; k < data.obs.size(); ++k) m_photo_obs[fill[data.obs[k].photo]++] = k;

        // Pattern: column q holds q and every later photo sharing a face with
        // it (a face's observations are in photo order).
        constexpr uint32_t kUnmarked = 0xFFFFFFFFu;
        std::vector<uint32_t> mark(photo_count, kUnmarked);
        std::vector<Eigen::Triplet<double>> pattern;
        for (uint32_t q = 0; q < photo_count; ++q) {
            pattern.emplace_back(q, q, 0.0);
            mark[q] = q;
            forEachLater(q, [&](uint32_t, uint32_t j) {
                const uint32_t p = m_data.obs[j].photo;
                if (mark[p] != q) {
                    mark[p] = q;
                    pattern.emplace_back(p, q, 0.0);
                }
            });
        }
        m_system.resize(Eigen::Index(photo_count), Eigen::Index(photo_count));
        m_system.setFromTriplets(pattern.begin(), pattern.end());
        m_system.makeCompressed();
        m_solver.analyzePattern(m_system);
        m_weight.resize(data.obs.size());
        m_obs_face_share.resize(data.obs.size());
        if (dense_fill)
            m_dense.assign(photo_count * photo_count, 0.0);
        else
            m_column.assign(photo_count, 0.0);
    }

    Eigen::VectorXd solve(const std::vector<double>& robust) {
        const ChannelData& d = m_data;
        Eigen::VectorXd rhs = Eigen::VectorXd::Zero(Eigen::Index(m_photos));
        for (size_t f = 0; f < d.faceCount(); ++f) {
            double weight = 0, sum = 0;
            for (uint32_t k = d.face_begin[f]; k < d.face_begin[f + 1]; ++k) {
                m_weight[k] = d.obs[k].weight * robust[k];
                weight += m_weight[k];
                sum += m_weight[k] * d.obs[k].log_colour;
            }
            const double mean = sum / weight;
            for (uint32_t k = d.face_begin[f]; k < d.face_begin[f + 1]; ++k) {
                m_obs_face_share[k] = m_weight[k] / weight;
                rhs[d.obs[k].photo] += m_weight[k] * (mean - d.obs[k].log_colour);
            }
        }

        if (m_dense.empty())
            fillByPhoto();
        else
            fillByFace();

        m_solver.factorize(m_system);
        if (m_solver.info() != Eigen::Success)
            throw Error(cat("exposure gains: the ", m_photos, "-photo system could not be factorized "
                            "(numerical failure; regularization ", m_lambda, ")"));
        Eigen::VectorXd g = m_solver.solve(rhs);
        if (m_solver.info() != Eigen::Success || !g.allFinite())
            throw Error(cat("exposure gains: solving the ", m_photos, "-photo system failed (regularization ",
                            m_lambda, ")"));
        return g;
    }

private:
    // S's values (m_weight, m_obs_face_share current), column by column: photo
    // q's observations, each with the later ones of its face, in face order.
    void fillByPhoto() {
        const ChannelData& d = m_data;
        const int* outer = m_system.outerIndexPtr();
        const int* inner = m_system.innerIndexPtr();
        double* values = m_system.valuePtr();
        for (uint32_t q = 0; q < m_photos; ++q) {
            for (uint32_t i = m_photo_begin[q]; i < m_photo_begin[q + 1]; ++i) {
                const uint32_t k = m_photo_obs[i];
                m_column[q] += m_weight[k] * (1.0 - m_obs_face_share[k]);
            }
            forEachLater(q, [&](uint32_t k, uint32_t j) {
                m_column[d.obs[j].photo] -= m_weight[k] * m_obs_face_share[j];
            });
            for (int n = outer[q]; n < outer[q + 1]; ++n) {
                values[n] = m_column[size_t(inner[n])] + (uint32_t(inner[n]) == q ? m_lambda : 0.0);
                m_column[size_t(inner[n])] = 0.0;
            }
        }
    }

    // The same sums face by face into m_dense (row p, column q <= p), then
    // copied into S's pattern: each entry still gets its terms in face order.
    void fillByFace() {
        const ChannelData& d = m_data;
        const size_t n = m_photos;
        std::fill(m_dense.begin(), m_dense.end(), 0.0);
        for (size_t f = 0; f < d.faceCount(); ++f) {
            const uint32_t end = d.face_begin[f + 1];
            for (uint32_t k = d.face_begin[f]; k < end; ++k) {
                const size_t q = d.obs[k].photo;
                const double w = m_weight[k];
                m_dense[q * n + q] += w * (1.0 - m_obs_face_share[k]);
                for (uint32_t j = k + 1; j < end; ++j) m_dense[d.obs[j].photo * n + q] -= w * m_obs_face_share[j];
            }
        }
        const int* outer = m_system.outerIndexPtr();
        const int* inner = m_system.innerIndexPtr();
        double* values = m_system.valuePtr();
        for (uint32_t q = 0; q < n; ++q)
            for (int e = outer[q]; e < outer[q + 1]; ++e)
                values[e] = m_dense[size_t(inner[e]) * n + q] + (uint32_t(inner[e]) == q ? m_lambda : 0.0);
    }

    // Calls fn(k, j) for every observation k of photo q and every later
    // observation j of the same face (so of a photo > q), in face order.
    template <class Fn>
    void forEachLater(uint32_t q, Fn&& fn) const {
        for (uint32_t i = m_photo_begin[q]; i < m_photo_begin[q + 1]; ++i) {
            const uint32_t k = m_photo_obs[i];
            const uint32_t end = m_data.face_begin[m_obs_face[k] + 1];
            for (uint32_t j = k + 1; j < end; ++j) fn(k, j);
        }
    }

    const ChannelData& m_data;
    size_t m_photos;
    double m_lambda;
    std::vector<uint32_t> m_obs_face;     // per observation, its face slot
    std::vector<uint32_t> m_photo_begin;  // observations of photo p: m_photo_obs[begin[p] .. begin[p + 1])
    std::vector<uint32_t> m_photo_obs;
    std::vector<double> m_weight;          // per observation, base times robust weight
    std::vector<double> m_obs_face_share;  // per observation, its weight / its face's weight sum
    std::vector<double> m_column;          // scratch of fillByPhoto: one column of S, by row
    std::vector<double> m_dense;           // scratch of fillByFace: S, row-major (empty: fill by photo)
    Eigen::SparseMatrix<double> m_system;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> m_solver;
};

// The log-gains of one channel, with IRLS (Huber weights on the residuals);
// `rounds` = the IRLS rounds run.
Eigen::VectorXd solveRobust(const ChannelData& d, size_t photo_count, const ExposureOptions& o, int& rounds) {
    ChannelSystem system(d, photo_count, o.regularization, photo_count <= o.dense_fill_max_photos);
    std::vector<double> robust(d.obs.size(), 1.0);
    Eigen::VectorXd g = system.solve(robust);
    rounds = 0;
    while (rounds < o.iterations) {
        ++rounds;
        const std::vector<double> means = faceMeans(d, robust, g);
        for (size_t f = 0; f < d.faceCount(); ++f) {
            for (uint32_t k = d.face_begin[f]; k < d.face_begin[f + 1]; ++k) {
                const double r = std::abs(d.obs[k].log_colour + g[d.obs[k].photo] - means[f]);
                robust[k] = r <= o.robust_scale ? 1.0 : o.robust_scale / r;
            }
        }
        const Eigen::VectorXd next = system.solve(robust);
        const double change = (next - g).cwiseAbs().maxCoeff();
        g = next;
        if (change <= kConvergedLogGain) break;
    }
    return g;
}

// Sum of squared residuals to the base-weighted face means, given log-gains.
double squaredResiduals(const ChannelData& d, const Eigen::VectorXd& g) {
    const std::vector<double> means = faceMeans(d, std::vector<double>(d.obs.size(), 1.0), g);
    double sum = 0;
    for (size_t f = 0; f < d.faceCount(); ++f)
        for (uint32_t k = d.face_begin[f]; k < d.face_begin[f + 1]; ++k) {
            const double r = d.obs[k].log_colour + g[d.obs[k].photo] - means[f];
            sum += r * r;
        }
    return sum;
}

}  // namespace

ExposureGains solveExposureGains(const std::vector<FaceViewStats>& stats, size_t photo_count,
                                 const ExposureOptions& options) {
    checkInput(stats, photo_count, options);
    ExposureGains out;
    out.gains.assign(photo_count, glm::vec3(1.0f));

    // The three channels are independent systems: solved side by side, each
    // on its own data, and combined in channel order (same result whatever
    // the scheduling).
    struct ChannelResult {
        std::vector<bool> entry_used;
        std::vector<float> gains;  // per photo; 1 where it has no evidence
        double squares_before = 0, squares_after = 0;
        size_t observations = 0;
        int rounds = 0;
    };
    auto solveChannel = [&](int c) {
        ChannelResult r;
        r.gains.assign(photo_count, 1.0f);
        ChannelData data;
        gatherChannel(stats, c, options, data);
        if (data.obs.empty()) return r;
        r.entry_used.assign(stats.size(), false);
        std::vector<bool> has_evidence(photo_count, false);
        for (const Observation& ob : data.obs) {
            has_evidence[ob.photo] = true;
            r.entry_used[ob.entry] = true;
        }
        const Eigen::VectorXd g = solveRobust(data, photo_count, options, r.rounds);
        // The applied (clamped, float) gains, back in log for the statistics.
        Eigen::VectorXd applied = Eigen::VectorXd::Zero(Eigen::Index(photo_count));
        for (size_t p = 0; p < photo_count; ++p) {
            if (!has_evidence[p]) continue;
            r.gains[p] = float(std::clamp(std::exp(g[Eigen::Index(p)]), options.min_gain, options.max_gain));
            applied[Eigen::Index(p)] = std::log(double(r.gains[p]));
        }
        r.squares_before = squaredResiduals(data, Eigen::VectorXd::Zero(Eigen::Index(photo_count)));
        r.squares_after = squaredResiduals(data, applied);
        r.observations = data.obs.size();
        return r;
    };
    std::future<ChannelResult> red = std::async(std::launch::async, solveChannel, 0);
    std::future<ChannelResult> green = std::async(std::launch::async, solveChannel, 1);
    std::array<ChannelResult, kChannels> channels;
    channels[2] = solveChannel(2);
    channels[0] = red.get();
    channels[1] = green.get();

    std::vector<bool> entry_used(stats.size(), false);
    double squares_before = 0, squares_after = 0;
    size_t observations = 0;
    int rounds[kChannels] = {0, 0, 0};
    for (int c = 0; c < kChannels; ++c) {
        const ChannelResult& r = channels[size_t(c)];
        for (size_t p = 0; p < photo_count; ++p) out.gains[p][c] = r.gains[p];
        for (size_t i = 0; i < r.entry_used.size(); ++i)
            if (r.entry_used[i]) entry_used[i] = true;
        squares_before += r.squares_before;
        squares_after += r.squares_after;
        observations += r.observations;
        rounds[c] = r.rounds;
    }

    // A face is used when any of its entries is (a face's entries are
    // contiguous: the input is sorted).
    bool face_counted = false;
    for (size_t i = 0; i < stats.size(); ++i) {
        if (i > 0 && stats[i].face != stats[i - 1].face) face_counted = false;
        if (!entry_used[i]) continue;
        ++out.pairs_used;
        if (!face_counted) ++out.faces_used;
        face_counted = true;
    }
    if (observations > 0) {
        out.rms_before = std::sqrt(squares_before / double(observations));
        out.rms_after = std::sqrt(squares_after / double(observations));
    }
    log::debug(cat("exposure gains: ", out.faces_used, " faces, ", out.pairs_used,
                   " (face, photo) entries, IRLS rounds ", rounds[0], "/", rounds[1], "/", rounds[2],
                   " (R/G/B); RMS log-colour difference ", out.rms_before, " -> ", out.rms_after));
    return out;
}

}  // namespace vktex
