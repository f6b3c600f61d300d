// Exposure / white-balance compensation: one gain per photo and colour channel
// such that a face seen by several photos gets the same colour from each, solved
// by robust least squares from the visibility pass's per-(face, photo) mean
// colours.
//
// Model, per channel c independently (log of the colour):
//   log(colour_fp,c) + g_p,c  =  a_f,c + residual
// for every face f and photo p whose entry is usable (below); a_f,c is the face's
// unknown compensated log colour, g_p,c the photo's log-gain. The face unknowns
// are eliminated exactly (each a_f,c is the weighted mean of its compensated
// observations, a Schur complement), leaving a photo_count x photo_count sparse
// symmetric system per channel (non-zero where two photos share a face) solved
// with Eigen's sparse LDLT (its values filled face by face through a dense
// matrix while the photos are few, see dense_fill_max_photos). Each solve
// (1 + IRLS rounds, per channel) costs
// O(sum over faces of k_f^2) for a face seen by k_f photos plus the
// factorization; memory is O(entries + co-visible photo pairs), so the photo
// count has no hard limit. Measured (Release, loaded 2-core box): 300k faces x
// 5 photos of 60, 5% noise: 2.8 s, 6 IRLS rounds.
//
// Usable entry: visible_pixels >= min_pixels, and per channel, the mean colour
// within [kExposureMinColour, kExposureMaxColour] (dark: the log of a value near
// 0 is mostly noise; bright: a clipped value does not scale with exposure). A
// face enters a channel's system when it has at least two usable entries there.
// Entry weight: sqrt(min(visible_pixels, max_weight_pixels)) times the robust
// (Huber) weight of its residual, re-estimated for `iterations` IRLS rounds.
//
// Gauge: a common factor on all gains of photos linked by shared faces is not
// observable. The regularization (lambda * sum g^2) fixes it: its minimum has
// mean log-gain exactly 0 over each connected group of photos (the data term
// does not change under a shift of the group, so the optimum is where the
// regularizer's derivative along the shift, 2 lambda sum g, vanishes), i.e. the
// geometric mean of each group's gains is 1 per channel (before the clamp).
//
// Colour space: the gains multiply the photo's values as stored, scaled to 0..1
// (the space of FaceViewStats::mean_colour, i.e. 8-bit value / 255, no gamma
// decoding). A gain k in that space is about k^2.2 on gamma-decoded light.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "visibility/face_stats.h"

namespace vktex {

// Usable channel values (0..1). 8/255: one 8-bit step is 6% of it in log
// terms, and sensor noise and the tone curve's toe dominate below. 250/255:
// a mean that high means most of the face's pixels are at or near 255, clipped.
inline constexpr double kExposureMinColour = 8.0 / 255.0;
inline constexpr double kExposureMaxColour = 250.0 / 255.0;

struct ExposureOptions {
    // An entry counts when its face has at least this many visible pixels in
    // that photo: a mean over fewer pixels is dominated by noise and by the
    // colours of neighbouring surfaces bleeding across the face's edges.
    uint32_t min_pixels = 16;
    // Weight cap (pixels): the noise of a mean colour falls as 1 / sqrt(pixels),
    // but beyond a few hundred pixels model errors (view-dependent shading,
    // misregistration) dominate, so a large face must not outweigh hundreds of
    // small ones. Weights then range from sqrt(16) = 4 to 32.
    uint32_t max_weight_pixels = 1024;
    // lambda, in the units of the weights. It only has to make the system
    // positive definite and fix the gauge (which it does exactly, whatever its
    // size); beyond that it shrinks each log-gain towards 0 by a fraction of
    // about lambda / (the photo's evidence weight). A photo linked to another
    // by a single 16-pixel face has evidence weight ~2 (4 * 4 / (4 + 4)), so
    // 1e-3 shrinks its log-gain by 0.05% of itself (a gain of 1.3 becomes
    // 1.2998), while the condition number (~ total weight / lambda, about 1e10
    // for a 300k-face scan) stays far from double precision's limit.
    double regularization = 1e-3;
    // Huber scale on log-colour residuals (0.05 = 5%): differences below it
    // (JPEG, demosaicing, slight misregistration, mild view-dependent shading,
    // a few percent between registered views of a matte surface) count
    // quadratically; beyond it, linearly, so a foreign occluder in one photo
    // (typically tens of percent off) pulls its gain with bounded force.
    double robust_scale = 0.05;
    // IRLS rounds after the initial least-squares solve (0 = plain least
    // squares). Huber IRLS settles within a handful of rounds; it stops early
    // when no log-gain moves by more than 1e-9.
    int iterations = 10;
    // Clamp of the resulting gains (a compensation beyond a factor 2 is more
    // likely a failure of the model than a real exposure difference). Must
    // hold 1 (min_gain <= 1 <= max_gain).
    double min_gain = 0.5, max_gain = 2.0;
    // Up to this many photos the system is filled face by face into a dense
    // photo x photo matrix (contiguous reads, the matrix in cache); beyond,
    // photo by photo straight into the sparse one (memory O(co-visible
    // pairs)). Both add every term in face order: the same gains to the bit.
    size_t dense_fill_max_photos = 256;
};

struct ExposureGains {
    // Per photo index (photo_count entries): multiply the photo's 0..1 colour
    // by it, channel by channel. 1 for a photo (channel) without evidence: no
    // usable entry on a face that another photo also sees usably.
    std::vector<glm::vec3> gains;
    size_t faces_used = 0;  // faces that entered the system of at least one channel
    size_t pairs_used = 0;  // (face, photo) entries used in at least one channel
    // RMS over the used (entry, channel) observations of the log-colour
    // difference to the face's mean (weighted by the base weights, robust
    // weights not applied), without gains and with the final (clamped) gains.
    double rms_before = 0, rms_after = 0;
};

// `stats` sorted by (face, photo) without duplicates (as VisibilityRun::stats),
// every photo index < photo_count; throws vktex::Error naming the entry
// otherwise, and for options out of range (regularization not > 0 and finite,
// robust_scale not > 0, iterations < 0, max_weight_pixels 0, gains not
// 0 < min_gain <= 1 <= max_gain finite). Deterministic: the result depends only
// on the input (accumulation follows the input's order).
ExposureGains solveExposureGains(const std::vector<FaceViewStats>& stats, size_t photo_count,
                                 const ExposureOptions& options = {});

}  // namespace vktex
