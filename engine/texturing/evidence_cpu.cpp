// CPU reference of texel_consistency_sample.comp (evidence_cpu.h): the same
// steps with the shared arithmetic (camera_model.h, face_stats_shared.h);
// float results may differ from the device's in the last bit, so callers
// compare colours and tolerances within one step.
#include "texturing/evidence_cpu.h"

#include <algorithm>
#include <cmath>

#include "face_stats_shared.h"
#include "silhouette_map_shared.h"
#include "texel_consistency_shared.h"

namespace vktex {
namespace {

using shader::TexelPhotoParams;

constexpr int kFails = 0, kPasses = 1, kEmpty = 2, kOtherBand = -1;

struct View {
    const TexelPhotoParams& params;
    const EvidenceBand& band;

    uint64_t key(int x, int y) const {
        return band.keys[size_t(y - int(band.y0)) * params.frame_width + size_t(x)];
    }
    int pixelPasses(int x, int y, uint32_t face, float z) const {
        if (x < 0 || y < 0 || x >= int(params.frame_width) || y >= int(params.frame_height)) return kFails;
        if (y < int(band.y0) || y >= int(band.y0 + band.rows)) return kOtherBand;
        if ((params.flags & shader::kTexelFlagNoDepthTest) != 0u) return kPasses;
        const uint64_t k = key(x, y);
        if (k == shader::kEmptyKey) return kEmpty;
        if (shader::keyFace(k) == face) return kPasses;
        const float ratio = z * shader::keyInverseDepth(k);
        return ratio <= 1.0f + params.depth_tolerance ? kPasses : kFails;
    }
    bool strictWindow(int sx, int sy, uint32_t face, float z) const {
        if ((params.flags & shader::kTexelFlagNoDepthTest) != 0u) return true;
        const int side = int(shader::kSilhouetteStrictSide);
        if (sx < 0 || sx + side > int(params.frame_width) || sy < int(band.y0) || sy + side > int(band.y0 + band.rows))
            return false;
        const float limit = 1.0f + params.depth_tolerance;
        bool strict = true;
        for (int dy = 0; dy < side; ++dy)
            for (int dx = 0; dx < side; ++dx) {
                const uint64_t k = key(sx + dx, sy + dy);
                const float ratio = z * shader::uintBitsToFloat(0xFFFFFFFFu - uint32_t(k >> 32));
                strict = strict && (shader::keyFace(k) == face || ratio <= limit);
            }
        return strict;
    }
    // The silhouette guard's definition (silhouette_map_shared.h), read from
    // the keys directly: an empty pixel of the band in the window.
    bool nearBackground(int sx, int sy) const {
        const int reach = params.silhouette_px, span = int(shader::kSilhouetteStrictSide) + 2 * reach;
        for (int y = sy - reach; y < sy - reach + span; ++y)
            for (int x = sx - reach; x < sx - reach + span; ++x) {
                if (x < 0 || x >= int(params.frame_width) || y < int(band.y0) || y >= int(band.y0 + band.rows)) continue;
                if (key(x, y) == shader::kEmptyKey) return true;
            }
        return false;
    }
};

}  // namespace

uint32_t evidenceSampleCpu(const shader::TexelFaceGpu& map, uint32_t face, uint32_t tx, uint32_t ty,
                           const TexelPhotoParams& params, const EvidenceBand& band, std::span<const uint32_t> photo,
                           bool& other_band) {
    other_band = false;
    const View v{params, band};
    const float fx = float(tx) + 0.5f, fy = float(ty) + 0.5f;
    const glm::vec3 world(map.p0.x + map.pu.x * fx + map.pv.x * fy, map.p0.y + map.pu.y * fx + map.pv.y * fy,
                          map.p0.z + map.pu.z * fx + map.pv.z * fy);
    const glm::vec3 cam =
        glm::vec3(glm::dot(glm::vec3(params.rotation0), world), glm::dot(glm::vec3(params.rotation1), world),
                  glm::dot(glm::vec3(params.rotation2), world)) +
        glm::vec3(params.translation);
    if (!(cam.z > params.near_plane)) return 0;
    const glm::vec2 normalized = shader::cameraToNormalized(cam);
    const glm::vec2 ideal = shader::normalizedToIdealPixel(params.ideal_projection, normalized);
    const glm::vec2 pos = shader::normalizedToPhotoPixel(params.camera, normalized);
    const bool finite = !std::isnan(ideal.x) && !std::isnan(ideal.y) && std::abs(ideal.x) < 1e9f && std::abs(ideal.y) < 1e9f;
    if (!finite || !shader::insidePhoto(pos, params.photo_width, params.photo_height)) return 0;
    const int own = v.pixelPasses(int(std::floor(ideal.x)), int(std::floor(ideal.y)), face, cam.z);
    if (own == kOtherBand) other_band = true;
    if (own == kOtherBand || own == kFails) return 0;
    const int sx = int(std::floor(ideal.x - 0.5f)) - 1, sy = int(std::floor(ideal.y - 0.5f)) - 1;
    if (!v.strictWindow(sx, sy, face, cam.z)) return 0;
    if ((params.flags & shader::kTexelFlagSilhouetteGuard) != 0u && v.nearBackground(sx, sy)) return 0;
    // The 3 x 3 pixel tent (texel_consistency_sample.comp, tentRgb).
    const glm::vec2 p = pos - glm::vec2(1.0f);
    const float px = std::floor(p.x), py = std::floor(p.y);
    const float tx_ = p.x - px, ty_ = p.y - py;
    const int last_x = int(params.photo_width) - 1, last_y = int(params.photo_height) - 1;
    const float wl[3] = {1.0f - tx_, tx_, 0.0f}, wr[3] = {0.0f, 1.0f - tx_, tx_};
    const float wt[3] = {1.0f - ty_, ty_, 0.0f}, wb[3] = {0.0f, 1.0f - ty_, ty_};
    glm::vec3 s00(0.0f), s10(0.0f), s01(0.0f), s11(0.0f);
    for (int j = 0; j < 3; ++j) {
        const int yy = std::clamp(int(py) + j, 0, last_y);
        glm::vec3 left(0.0f), right(0.0f);
        for (int i = 0; i < 3; ++i) {
            const int xx = std::clamp(int(px) + i, 0, last_x);
            const uint32_t t = photo[size_t(yy) * params.photo_width + size_t(xx)];
            if (shader::maskedTexel(t)) return 0;
            const glm::vec3 c = shader::unpackRgb8(t);
            left += wl[i] * c;
            right += wr[i] * c;
        }
        s00 += wt[j] * left;
        s10 += wt[j] * right;
        s01 += wb[j] * left;
        s11 += wb[j] * right;
    }
    const glm::vec3 gain(params.gain);
    const glm::vec3 colour = glm::clamp((s00 + s10 + s01 + s11) * 0.25f * gain, glm::vec3(0.0f), glm::vec3(255.0f));
    const glm::vec3 gx = ((s10 + s11) - (s00 + s01)) * 0.5f * gain;
    const glm::vec3 gy = ((s01 + s11) - (s00 + s10)) * 0.5f * gain;
    const glm::vec3 grad = glm::sqrt(gx * gx + gy * gy) * params.consistency.y;
    const glm::vec3 noise = shader::kConsistencyNoiseFactor * params.consistency.x * gain;
    const glm::vec3 spread = glm::sqrt(grad * grad + noise * noise) / (colour + glm::vec3(shader::kLogDarkOffset));
    const float tau = std::max(spread.x, std::max(spread.y, spread.z)) * float(shader::kLogScale);
    const uint32_t tau_steps = uint32_t(std::min(std::floor(tau / float(shader::kTauStep) + 0.5f), float(shader::kTauMax)));
    const glm::uvec3 c8 = glm::uvec3(glm::floor(colour + 0.5f));
    return c8.x | (c8.y << 8) | (c8.z << 16) | (tau_steps << 24) | shader::kSlotPresent;
}

}  // namespace vktex
