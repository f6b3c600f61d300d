#include "support/texel_check.h"

#include <algorithm>
#include <cmath>

#include "support/synthetic_scene.h"

namespace vktex::test {

double TexelCheck::psnr() const {
    if (checked == 0) return 0.0;
    const double mse = squared_error / (3.0 * static_cast<double>(checked));
    return mse > 0.0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

void visitTexels(const TexturedModel& model, const TexelVisitor& visit, double inside) {
    for (const TexturedModel::Primitive& prim : model.primitives) {
        const RgbImage& page = model.pages[prim.page];
        for (size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
            glm::dvec2 uv[3];
            glm::dvec3 p[3];
            for (int c = 0; c < 3; ++c) {
                const uint32_t v = prim.indices[t + c];
                uv[c] = glm::dvec2(model.uvs[v]) * glm::dvec2(page.width, page.height);
                p[c] = model.origin + glm::dvec3(model.positions[v]);
            }
            const glm::dvec2 e1 = uv[1] - uv[0], e2 = uv[2] - uv[0];
            const double det = e1.x * e2.y - e1.y * e2.x;
            if (std::abs(det) < 4.0) continue;  // flat-colour faces (no photo sees them) and slivers
            const double world_area = 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
            const double footprint = std::sqrt(world_area / (0.5 * std::abs(det)));  // world size of a texel
            const int x0 = std::max(0, static_cast<int>(std::floor(std::min({uv[0].x, uv[1].x, uv[2].x}))));
            const int x1 = std::min(page.width - 1, static_cast<int>(std::ceil(std::max({uv[0].x, uv[1].x, uv[2].x}))));
            const int y0 = std::max(0, static_cast<int>(std::floor(std::min({uv[0].y, uv[1].y, uv[2].y}))));
            const int y1 = std::min(page.height - 1, static_cast<int>(std::ceil(std::max({uv[0].y, uv[1].y, uv[2].y}))));
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    const glm::dvec2 d = glm::dvec2(x + 0.5, y + 0.5) - uv[0];
                    const double b1 = (d.x * e2.y - d.y * e2.x) / det;
                    const double b2 = (e1.x * d.y - e1.y * d.x) / det;
                    const double b0 = 1 - b1 - b2;
                    if (b0 < inside || b1 < inside || b2 < inside) continue;
                    visit(b0 * p[0] + b1 * p[1] + b2 * p[2], footprint,
                          page.rgb.data() + 3 * (static_cast<size_t>(y) * page.width + x));
                }
        }
    }
}

TexelCheck checkTexels(const TexturedModel& model) {
    TexelCheck out;
    visitTexels(model, [&](const glm::dvec3& world, double footprint, const uint8_t* got) {
        if (got[0] <= kDarkTexel && got[1] <= kDarkTexel && got[2] <= kDarkTexel) ++out.dark;
        if (checkerEdgeDistance(world) < 2 * footprint) return;
        const glm::vec3 want = checkerAlbedo(world) * 255.0f;
        int err = 0;
        for (int c = 0; c < 3; ++c) {
            const double diff = static_cast<double>(got[c]) - static_cast<double>(want[c]);
            out.squared_error += diff * diff;
            err = std::max(err, static_cast<int>(std::abs(static_cast<float>(got[c]) - want[c]) + 0.5f));
        }
        const bool wall = std::abs(world.y) < 1e-4;
        const bool hidden = wall && std::abs(world.x) < 0.2 && world.z > 0.2 && world.z < 2.8;
        ++out.checked;
        out.hidden_checked += hidden;
        if (err > kTexelTolerance) {
            ++out.wrong;
            out.hidden_wrong += hidden;
        }
        out.worst = std::max(out.worst, err);
    });
    return out;
}

}  // namespace vktex::test
