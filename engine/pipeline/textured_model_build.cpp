#include "pipeline/textured_model_build.h"

#include <unordered_map>

#include "core/error.h"
#include "texturing/face_coverage.h"

namespace vktex {

TexturedModel buildTexturedModel(const Mesh& mesh, const ChartSet& charts, const AtlasLayout& layout,
                                 const AtlasRaster& raster, const std::vector<ViewProjection>& views,
                                 std::vector<RgbImage> pages) {
    const size_t faces = mesh.faces.size();
    if (charts.chart_of_face.size() != faces || raster.faces.size() != faces)
        throw Error(cat("model assembly: charts or atlas raster do not match the mesh's ", faces, " faces"));
    TexturedModel model;
    const Bounds box = bounds(mesh);
    model.origin = faces == 0 ? glm::dvec3(0.0) : (box.min + box.max) * 0.5;
    model.pages = std::move(pages);
    model.primitives.resize(model.pages.size());
    for (size_t k = 0; k < model.primitives.size(); ++k) model.primitives[k].page = static_cast<uint32_t>(k);

    const std::vector<uint32_t> blocks = flatBlocksOfFaces(charts);
    const uint64_t flat_base = charts.charts.size();
    std::unordered_map<uint64_t, uint32_t> vertex_of;
    vertex_of.reserve(faces * 2);
    std::vector<glm::dvec3> normal_sums;

    for (size_t f = 0; f < faces; ++f) {
        uint32_t page = 0;
        glm::dvec2 corner_uv[3];
        uint64_t group = 0;
        glm::dvec3 n = faceNormal(mesh, f);
        if (charts.chart_of_face[f] != ChartSet::kNoChart) {
            const FaceTexels& t = raster.faces[f];
            if (t.page == FaceTexels::kNoPage || t.page >= model.pages.size())
                throw Error(cat("model assembly: charted face ", f, " has no atlas page"));
            page = t.page;
            const glm::dvec2 size(model.pages[page].width, model.pages[page].height);
            for (int c = 0; c < 3; ++c) corner_uv[c] = t.corners[c] / size;
            group = charts.chart_of_face[f];
            const uint32_t photo = charts.chart_photo[f];
            if (photo < views.size()) {
                const glm::dvec3 centroid = (mesh.positions[mesh.faces[f][0]] + mesh.positions[mesh.faces[f][1]] +
                                             mesh.positions[mesh.faces[f][2]]) / 3.0;
                if (glm::dot(n, views[photo].pose.centre() - centroid) < 0) n = -n;
            }
        } else {
            page = layout.flat_page;
            if (page >= model.pages.size()) throw Error("model assembly: the flat region's page does not exist");
            const glm::dvec2 size(model.pages[page].width, model.pages[page].height);
            const glm::dvec2 centre = glm::dvec2(layout.flatBlock(blocks[f])) + 0.5 * kFlatBlockSide;
            for (int c = 0; c < 3; ++c) corner_uv[c] = centre / size;
            group = flat_base + blocks[f];
        }
        TexturedModel::Primitive& primitive = model.primitives[page];
        for (int c = 0; c < 3; ++c) {
            const uint32_t v = mesh.faces[f][c];
            const uint64_t key = (uint64_t{v} << 32) ^ group;
            auto [it, inserted] = vertex_of.try_emplace(key, static_cast<uint32_t>(model.positions.size()));
            if (inserted) {
                model.positions.push_back(glm::vec3(mesh.positions[v] - model.origin));
                model.uvs.push_back(glm::vec2(corner_uv[c]));
                normal_sums.push_back(glm::dvec3(0.0));
            }
            normal_sums[it->second] += n;
            primitive.indices.push_back(it->second);
        }
    }
    model.normals.resize(normal_sums.size());
    for (size_t i = 0; i < normal_sums.size(); ++i) {
        const double len = glm::length(normal_sums[i]);
        model.normals[i] = len > 0 ? glm::vec3(normal_sums[i] / len) : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    // Pages nobody references would be empty primitives: drop the primitive
    // (the page stays, writers tolerate it).
    std::erase_if(model.primitives, [](const TexturedModel::Primitive& p) { return p.indices.empty(); });
    return model;
}

}  // namespace vktex
