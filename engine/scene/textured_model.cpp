#include "scene/textured_model.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace vktex {
namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const glm::vec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

}  // namespace

void validateTexturedModel(const TexturedModel& model) {
    if (!finite(model.origin))
        throw Error(cat("origin (", model.origin.x, ", ", model.origin.y, ", ", model.origin.z,
                        ") is not finite"));
    const size_t n = model.positions.size();
    if (model.normals.size() != n || model.uvs.size() != n)
        throw Error(cat("positions, normals and uvs must have the same length, got ", n, ", ",
                        model.normals.size(), " and ", model.uvs.size()));
    // Indices are uint32: a vertex beyond that could never be referenced.
    if (n > std::numeric_limits<uint32_t>::max())
        throw Error(cat(n, " vertices exceed the 32-bit index range"));
    for (size_t i = 0; i < n; ++i) {
        const glm::vec3& p = model.positions[i];
        if (!finite(p))
            throw Error(cat("position ", i, " (", p.x, ", ", p.y, ", ", p.z, ") is not finite"));
        const glm::vec3& nm = model.normals[i];
        if (!finite(nm))
            throw Error(cat("normal ", i, " (", nm.x, ", ", nm.y, ", ", nm.z, ") is not finite"));
        const glm::vec2& uv = model.uvs[i];
        if (!finite(uv)) throw Error(cat("uv ", i, " (", uv.x, ", ", uv.y, ") is not finite"));
    }
    for (size_t k = 0; k < model.pages.size(); ++k) {
        const RgbImage& page = model.pages[k];
        if (page.width <= 0 || page.height <= 0)
            throw Error(cat("page ", k, ": expected a positive size, got ", page.width, "x", page.height));
        const size_t expected = size_t{3} * static_cast<size_t>(page.width) * static_cast<size_t>(page.height);
        if (page.rgb.size() != expected)
            throw Error(cat("page ", k, ": expected 3 * ", page.width, " * ", page.height, " = ", expected,
                            " samples, got ", page.rgb.size()));
    }
    for (size_t p = 0; p < model.primitives.size(); ++p) {
        const TexturedModel::Primitive& prim = model.primitives[p];
        if (prim.page >= model.pages.size())
            throw Error(cat("primitive ", p, ": page ", prim.page, " out of range (", model.pages.size(),
                            " pages)"));
        if (prim.indices.size() % 3 != 0)
            throw Error(cat("primitive ", p, ": ", prim.indices.size(),
                            " indices, expected a multiple of 3 (triangles)"));
        for (size_t i = 0; i < prim.indices.size(); ++i)
            if (prim.indices[i] >= n)
                throw Error(cat("primitive ", p, ": index ", prim.indices[i], " at position ", i,
                                " out of range (", n, " vertices)"));
    }
}

}  // namespace vktex
