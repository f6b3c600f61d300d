// glTF 2.0 -> TexturedModel, through tinygltf (Debian's shared library, which
// has the implementation built in: no TINYGLTF_IMPLEMENTATION here).
//
// The default scene is flattened: every mesh a node instances gets that node's
// world transform (composed in double down the hierarchy); each glTF mesh is
// decoded once, in its own frame, however many nodes instance it. Accessor and
// buffer ranges are checked in gltf_accessors.cpp, pages come from
// gltf_pages.cpp.
#include "scene/textured_model_read.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <system_error>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "core/error.h"
#include "core/log.h"
#include "scene/gltf_accessors.h"
#include "scene/gltf_nodes.h"
#include "scene/gltf_pages.h"

namespace vktex {
namespace {

using gltf_read::AccessorReader;

// Vertex attributes in a mesh's frame. Primitives naming the same accessors
// share one set, so a vertex they share (as vktex writes them) stays one vertex.
struct VertexSet {
    std::vector<glm::dvec3> positions;
    std::vector<glm::dvec3> normals;  // empty when the file has none
    std::vector<glm::vec2> uvs;       // empty for a flat-colour page
};

struct DecodedPrimitive {
    size_t vertexSet = 0;
    std::vector<uint32_t> corners;  // 3 per triangle, in range of the set
    uint32_t page = 0;
};

struct DecodedMesh {
    bool decoded = false;
    std::vector<VertexSet> vertexSets;
    std::vector<DecodedPrimitive> primitives;
    std::map<std::array<int, 3>, size_t> setOf;  // (POSITION, NORMAL, TEXCOORD) accessors -> set
};

bool isFinite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// A VECn attribute of floats, or of normalized integers where `normalizedOk`.
template <int N>
std::vector<glm::vec<N, double>> readAttribute(const AccessorReader& a, size_t expectedCount, bool normalizedOk,
                                               const char* expected) {
    const bool isFloat = a.componentType() == TINYGLTF_COMPONENT_TYPE_FLOAT;
    const bool isNormalized =
        normalizedOk && a.normalized() && a.componentType() != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    if (a.components() != N || !(isFloat || isNormalized))
        throw Error(cat(a.where(), "expected ", expected, ", got componentType ", a.componentType(),
                        a.normalized() ? " (normalized)" : "", " with ", a.components(), " components"));
    if (a.count() != expectedCount)
        throw Error(cat(a.where(), "has ", a.count(), " elements, POSITION has ", expectedCount));
    std::vector<glm::vec<N, double>> out(a.count());
    for (size_t i = 0; i < a.count(); ++i)
        for (int c = 0; c < N; ++c) {
            out[i][c] = a.get(i, c);
            if (!std::isfinite(out[i][c])) throw Error(cat(a.where(), "element ", i, " is not finite"));
        }
    return out;
}

void assembleTriangles(const tinygltf::Primitive& prim, const std::vector<uint32_t>& order, DecodedPrimitive& out) {
    const size_t n = order.size();
    auto emit = [&](size_t a, size_t b, size_t c) {
        out.corners.insert(out.corners.end(), {order[a], order[b], order[c]});
    };
    // Triangle orders as the glTF 2.0 specification defines them (3.7.2.1).
    if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < n; i += 3) emit(i, i + 1, i + 2);
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t i = 0; i + 2 < n; ++i) emit(i, i + 1 + i % 2, i + 2 - i % 2);
    } else {
        for (size_t i = 0; i + 2 < n; ++i) emit(i + 1, i + 2, 0);
    }
}

// False for primitives without triangles or without POSITION (skipped).
bool decodePrimitive(const tinygltf::Model& gltf, const tinygltf::Primitive& prim, const std::string& where,
                     gltf_read::PageTable& pages, DecodedMesh& mesh, DecodedPrimitive& out) {
    if (prim.extensions.count("KHR_draco_mesh_compression"))
        throw Error(cat(where, "Draco-compressed primitives are not supported"));
    const bool triangles = prim.mode == TINYGLTF_MODE_TRIANGLES || prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
                           prim.mode == TINYGLTF_MODE_TRIANGLE_FAN;
    const auto pos = prim.attributes.find("POSITION");
    if (!triangles || pos == prim.attributes.end()) return false;

    const auto nrm = prim.attributes.find("NORMAL");
    int texCoord = -1;
    gltf_read::PageSource source = pages.sourceFor(prim.material, where, texCoord);
    const auto uv = prim.attributes.find(cat("TEXCOORD_", texCoord));
    const bool textured = texCoord >= 0 && uv != prim.attributes.end();
    if (!textured) source.image = -1;  // no UVs to map a texture with: the factor alone
    out.page = pages.page(source);

    const std::array<int, 3> key{pos->second, nrm != prim.attributes.end() ? nrm->second : -1,
                                 textured ? uv->second : -1};
    const auto [set, inserted] = mesh.setOf.try_emplace(key, mesh.vertexSets.size());
    out.vertexSet = set->second;
    if (inserted) {
        VertexSet v;
        const AccessorReader positions(gltf, pos->second, where, "POSITION");
        v.positions = readAttribute<3>(positions, positions.count(), false, "float VEC3");
        if (key[1] >= 0)
            v.normals = readAttribute<3>(AccessorReader(gltf, key[1], where, "NORMAL"), positions.count(), true,
                                         "float or normalized VEC3");
        if (textured)
            for (const glm::dvec2& t : readAttribute<2>(AccessorReader(gltf, key[2], where, uv->first),
                                                        positions.count(), true, "float or normalized VEC2"))
                v.uvs.emplace_back(t);
        mesh.vertexSets.push_back(std::move(v));
    }
    const size_t vertices = mesh.vertexSets[out.vertexSet].positions.size();

    std::vector<uint32_t> order;
    if (prim.indices >= 0) {
        const AccessorReader indices(gltf, prim.indices, where, "indices");
        const int t = indices.componentType();
        if (indices.components() != 1 || indices.normalized() ||
            (t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
             t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
            throw Error(cat(indices.where(), "expected unsigned byte, short or int SCALAR"));
        order.resize(indices.count());
        for (size_t i = 0; i < order.size(); ++i) {
            order[i] = indices.index(i);
            if (order[i] >= vertices)
                throw Error(cat(indices.where(), "index ", order[i], " at position ", i, " out of range (",
                                vertices, " vertices)"));
        }
    } else {
        order.resize(vertices);
        for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<uint32_t>(i);
    }
    assembleTriangles(prim, order, out);
    return true;
}

struct Flattener {
    Flattener(const tinygltf::Model& g, const std::string& f, gltf_read::PageTable& p)
        : gltf(g), file(f), pages(p), meshes(g.meshes.size()), visited(g.nodes.size(), false) {}

    const tinygltf::Model& gltf;
    const std::string& file;
    gltf_read::PageTable& pages;
    std::vector<DecodedMesh> meshes;
    std::vector<bool> visited;
    size_t skippedPrimitives = 0;
    // The model being assembled: world positions in double until the origin is known.
    std::vector<glm::dvec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec2> uvs;
    std::vector<std::vector<uint32_t>> indicesByPage;

    void visit(int index, const glm::dmat4& parent) {
        if (index < 0 || static_cast<size_t>(index) >= gltf.nodes.size())
            throw Error(cat(file, ": node ", index, " does not exist (", gltf.nodes.size(), " nodes)"));
        const size_t i = static_cast<size_t>(index);
        if (visited[i])  // also catches cycles, which would never end
            throw Error(cat(file, ": node ", index, " is reached twice; glTF nodes must form a tree"));
        visited[i] = true;
        const tinygltf::Node& node = gltf.nodes[i];
        const glm::dmat4 world = parent * gltf_read::nodeTransform(node, i, file);
        if (node.mesh >= 0) {
            if (static_cast<size_t>(node.mesh) >= gltf.meshes.size())
                throw Error(cat(file, ": node ", index, ": mesh ", node.mesh, " does not exist (", gltf.meshes.size(),
                                " meshes)"));
            instance(mesh(node.mesh), world, index);
        }
        for (int child : node.children) visit(child, world);
    }

    const DecodedMesh& mesh(int index) {
        DecodedMesh& m = meshes[static_cast<size_t>(index)];
        if (m.decoded) return m;
        const std::vector<tinygltf::Primitive>& prims = gltf.meshes[static_cast<size_t>(index)].primitives;
        for (size_t p = 0; p < prims.size(); ++p) {
            DecodedPrimitive d;
            if (decodePrimitive(gltf, prims[p], cat(file, ": mesh ", index, " primitive ", p, ": "), pages, m, d))
                m.primitives.push_back(std::move(d));
            else
                ++skippedPrimitives;
        }
        m.decoded = true;
        return m;
    }

    void instance(const DecodedMesh& m, const glm::dmat4& world, int node) {
        const glm::dmat3 linear(world);
        // A mirroring transform turns faces inside out; swapping two corners
        // keeps each pointing the way the file meant.
        const bool mirrored = glm::determinant(linear) < 0.0;
        const size_t first = positions.size();
        std::vector<size_t> base;
        for (const VertexSet& v : m.vertexSets) {
            base.push_back(positions.size());
            if (v.positions.size() > std::numeric_limits<uint32_t>::max() - positions.size())
                throw Error(cat(file, ": more than 2^32 vertices after instancing (node ", node, ")"));
            for (const glm::dvec3& p : v.positions) {
                const glm::dvec3 w = gltf_read::yUpToZUp(glm::dvec3(world * glm::dvec4(p, 1.0)));
                if (!isFinite(w))
                    throw Error(cat(file, ": node ", node, " transforms a vertex to a non-finite position"));
                positions.push_back(w);
            }
            uvs.insert(uvs.end(), v.uvs.begin(), v.uvs.end());
            uvs.resize(positions.size(), glm::vec2(0.0f));  // flat-colour pages: (0, 0)
        }
        // Area-weighted normals from the triangles, for sets without normals.
        std::vector<glm::dvec3> computed(positions.size() - first, glm::dvec3(0.0));
        for (const DecodedPrimitive& p : m.primitives) {
            const uint32_t b = static_cast<uint32_t>(base[p.vertexSet]);
            if (indicesByPage.size() <= p.page) indicesByPage.resize(p.page + 1);
            std::vector<uint32_t>& out = indicesByPage[p.page];
            for (size_t t = 0; t + 2 < p.corners.size(); t += 3) {
                const uint32_t c[3] = {b + p.corners[t], b + p.corners[t + (mirrored ? 2 : 1)],
                                       b + p.corners[t + (mirrored ? 1 : 2)]};
                out.insert(out.end(), {c[0], c[1], c[2]});
                const glm::dvec3 n = glm::cross(positions[c[1]] - positions[c[0]], positions[c[2]] - positions[c[0]]);
                for (uint32_t k : c) computed[k - first] += n;
            }
        }
        // The file's normals go through the inverse transpose; zero or
        // non-finite ones fall back to the computed ones.
        const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(linear));
        for (size_t s = 0; s < m.vertexSets.size(); ++s) {
            const VertexSet& v = m.vertexSets[s];
            for (size_t i = 0; i < v.positions.size(); ++i) {
                glm::dvec3 n = v.normals.empty() ? glm::dvec3(0.0) : gltf_read::yUpToZUp(normalMatrix * v.normals[i]);
                if (!(glm::length(n) > 0.0) || !isFinite(n)) n = computed[base[s] + i - first];
                const double len = glm::length(n);
                normals.push_back(len > 0.0 && std::isfinite(len) ? glm::vec3(n / len) : glm::vec3(0.0f, 0.0f, 1.0f));
            }
        }
    }
};

std::vector<int> sceneRoots(const tinygltf::Model& gltf, const std::string& file) {
    if (gltf.defaultScene >= 0 || !gltf.scenes.empty()) {
        const int scene = gltf.defaultScene >= 0 ? gltf.defaultScene : 0;
        if (static_cast<size_t>(scene) >= gltf.scenes.size())
            throw Error(cat(file, ": default scene ", scene, " does not exist (", gltf.scenes.size(), " scenes)"));
        return gltf.scenes[static_cast<size_t>(scene)].nodes;
    }
    std::vector<bool> isChild(gltf.nodes.size(), false);  // no scene: every node that is nobody's child
    for (const tinygltf::Node& n : gltf.nodes)
        for (int c : n.children)
            if (c >= 0 && static_cast<size_t>(c) < isChild.size()) isChild[static_cast<size_t>(c)] = true;
    std::vector<int> roots;
    for (size_t i = 0; i < gltf.nodes.size(); ++i)
        if (!isChild[i]) roots.push_back(static_cast<int>(i));
    return roots;
}

tinygltf::Model loadGltf(const std::filesystem::path& path, const std::string& file) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(cat(file, ": cannot read glTF: no such file"));
    std::string ext = path.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".glb" && ext != ".gltf")
        throw Error(cat(file, ": expected a .gltf or .glb file, got extension '", ext, "'"));
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(gltf_read::decodeGltfImage, nullptr);
    tinygltf::Model gltf;
    std::string err, warn;
    const bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&gltf, &err, &warn, file)
                                  : loader.LoadASCIIFromFile(&gltf, &err, &warn, file);
    if (!warn.empty()) log::warn(cat(file, ": glTF: ", gltf_read::oneLine(warn)));
    if (!ok) throw Error(cat(file, ": cannot read glTF: ", err.empty() ? "unknown error" : gltf_read::oneLine(err)));
    return gltf;
}

}  // namespace

TexturedModel readTexturedModel(const std::filesystem::path& path) {
    const std::string file = path.string();
    tinygltf::Model gltf = loadGltf(path, file);
    gltf_read::PageTable pages(gltf, file);
    Flattener f(gltf, file, pages);
    for (int root : sceneRoots(gltf, file)) f.visit(root, glm::dmat4(1.0));
    if (f.skippedPrimitives > 0)
        log::warn(cat(file, ": skipped ", f.skippedPrimitives,
                      " glTF primitives that are not triangles or have no POSITION"));
    const bool anyTriangle = std::any_of(f.indicesByPage.begin(), f.indicesByPage.end(),
                                         [](const std::vector<uint32_t>& i) { return !i.empty(); });
    if (!anyTriangle) throw Error(cat(file, ": no triangles in the default scene"));

    TexturedModel model;
    model.generator = gltf.asset.generator;
    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
    for (const glm::dvec3& p : f.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    model.origin = (lo + hi) * 0.5;  // keeps the float offsets as small as the model allows
    model.positions.reserve(f.positions.size());
    for (const glm::dvec3& p : f.positions) model.positions.emplace_back(p - model.origin);
    model.normals = std::move(f.normals);
    model.uvs = std::move(f.uvs);
    for (size_t page = 0; page < f.indicesByPage.size(); ++page)
        if (!f.indicesByPage[page].empty())
            model.primitives.push_back({static_cast<uint32_t>(page), std::move(f.indicesByPage[page])});
    model.pages = pages.build();
    try {
        validateTexturedModel(model);
    } catch (const Error& e) {
        throw Error(cat(file, ": ", e.what()));
    }
    return model;
}

}  // namespace vktex
