// Binary glTF writer. The model is assembled as a tinygltf::Model whose single
// buffer holds the vertex arrays, the index lists and the encoded pages, and
// tinygltf serialises it (JSON + BIN chunk) into the atomic file. Debian's
// tinygltf is a shared library with the implementation built in, so the header
// is included without TINYGLTF_IMPLEMENTATION.
#include "output/gltf_writer.h"

#include <algorithm>
#include <limits>
#include <string>

#include <tiny_gltf.h>

#include "core/error.h"
#include "output/atomic_file.h"
#include "output/page_images.h"

namespace vktex {
namespace {

constexpr const char* kUnlitExtension = "KHR_materials_unlit";
// glTF buffer views holding vertex data start on 4-byte boundaries (the largest
// component here, float / uint32, is 4 bytes).
constexpr size_t kViewAlignment = 4;
// GLB stores every length in 32 bits. The JSON chunk is a few hundred bytes per
// page; this much headroom for it and the headers is far more than any model needs.
constexpr size_t kGlbJsonHeadroom = size_t{16} << 20;
constexpr size_t kMaxGlbBinBytes = std::numeric_limits<uint32_t>::max() - kGlbJsonHeadroom;

// World Z-up (x, y, z) -> glTF Y-up (x, z, -y). `0 - y` rather than `-y` so a
// zero stays +0 and the JSON does not show "-0.0".
glm::vec3 toYUp(const glm::vec3& v) { return {v.x, v.z, 0.0f - v.y}; }
glm::dvec3 toYUp(const glm::dvec3& v) { return {v.x, v.z, 0.0 - v.y}; }

class GltfBuilder {
public:
    explicit GltfBuilder(tinygltf::Model& gltf) : gltf_(gltf) { gltf_.buffers.emplace_back(); }

    // Appends `bytes` to the buffer as a new view and returns the view's index.
    int addView(const void* data, size_t bytes, int target) {
        std::vector<unsigned char>& buffer = gltf_.buffers[0].data;
        buffer.resize((buffer.size() + kViewAlignment - 1) / kViewAlignment * kViewAlignment, 0);
        tinygltf::BufferView view;
        view.buffer = 0;
        view.byteOffset = buffer.size();
        view.byteLength = bytes;
        view.target = target;
        const auto* first = static_cast<const unsigned char*>(data);
        buffer.insert(buffer.end(), first, first + bytes);
        gltf_.bufferViews.push_back(view);
        return static_cast<int>(gltf_.bufferViews.size() - 1);
    }

    template <class T>
    int addAccessor(const std::vector<T>& values, int componentType, int type, int target) {
        tinygltf::Accessor a;
        a.bufferView = addView(values.data(), values.size() * sizeof(T), target);
        a.componentType = componentType;
        a.type = type;
        a.count = values.size();
        gltf_.accessors.push_back(a);
        return static_cast<int>(gltf_.accessors.size() - 1);
    }

private:
    tinygltf::Model& gltf_;
};

// POSITION, NORMAL and TEXCOORD_0 accessors shared by every primitive.
struct VertexAccessors {
    int position = -1, normal = -1, uv = -1;
};

VertexAccessors addVertices(GltfBuilder& builder, tinygltf::Model& gltf, const TexturedModel& model) {
    std::vector<glm::vec3> positions(model.positions.size()), normals(model.normals.size());
    std::transform(model.positions.begin(), model.positions.end(), positions.begin(),
                   [](const glm::vec3& p) { return toYUp(p); });
    std::transform(model.normals.begin(), model.normals.end(), normals.begin(),
                   [](const glm::vec3& n) { return toYUp(n); });
    VertexAccessors v;
    v.position = builder.addAccessor(positions, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                                     TINYGLTF_TARGET_ARRAY_BUFFER);
    // POSITION must carry its bounds (glTF 2.0, 3.7.2.1).
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    for (const glm::vec3& p : positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    tinygltf::Accessor& pa = gltf.accessors[static_cast<size_t>(v.position)];
    pa.minValues = {double(lo.x), double(lo.y), double(lo.z)};
    pa.maxValues = {double(hi.x), double(hi.y), double(hi.z)};
    v.normal = builder.addAccessor(normals, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                                   TINYGLTF_TARGET_ARRAY_BUFFER);
    v.uv = builder.addAccessor(model.uvs, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2,
                               TINYGLTF_TARGET_ARRAY_BUFFER);
    return v;
}

// One sampler, then per page: image (in the buffer), texture, unlit material.
void addPages(GltfBuilder& builder, tinygltf::Model& gltf, const std::vector<std::vector<unsigned char>>& encoded,
              const ModelWriteOptions& options) {
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    // Charts end at page borders too; repeating would bleed the opposite edge in.
    sampler.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    gltf.samplers.push_back(sampler);
    for (size_t k = 0; k < encoded.size(); ++k) {
        tinygltf::Image image;
        image.name = cat("page", k);
        image.mimeType = detail::pageMimeType(options.format);
        image.bufferView = builder.addView(encoded[k].data(), encoded[k].size(), 0);
        gltf.images.push_back(image);

        tinygltf::Texture texture;
        texture.source = static_cast<int>(k);
        texture.sampler = 0;
        gltf.textures.push_back(texture);

        tinygltf::Material material;
        material.name = cat("page", k);
        material.doubleSided = true;
        material.pbrMetallicRoughness.baseColorTexture.index = static_cast<int>(k);
        // For viewers without the unlit extension: a rough dielectric, the
        // closest lit look to a photo texture.
        material.pbrMetallicRoughness.metallicFactor = 0.0;
        material.pbrMetallicRoughness.roughnessFactor = 1.0;
        material.extensions[kUnlitExtension] = tinygltf::Value(tinygltf::Value::Object());
        gltf.materials.push_back(material);
    }
}

tinygltf::Model buildGltf(const TexturedModel& model, const std::vector<std::vector<unsigned char>>& encoded,
                          const ModelWriteOptions& options) {
    tinygltf::Model gltf;
    gltf.asset.version = "2.0";
    gltf.asset.generator = model.generator;
    gltf.extensionsUsed.push_back(kUnlitExtension);
    GltfBuilder builder(gltf);
    const VertexAccessors vertices = addVertices(builder, gltf, model);

    tinygltf::Mesh mesh;
    for (const TexturedModel::Primitive& p : model.primitives) {
        if (p.indices.empty()) continue;  // glTF accessors hold at least one element
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        prim.material = static_cast<int>(p.page);
        prim.attributes["POSITION"] = vertices.position;
        prim.attributes["NORMAL"] = vertices.normal;
        prim.attributes["TEXCOORD_0"] = vertices.uv;
        prim.indices = builder.addAccessor(p.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                           TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        mesh.primitives.push_back(std::move(prim));
    }
    gltf.meshes.push_back(std::move(mesh));
    addPages(builder, gltf, encoded, options);

    tinygltf::Node node;
    node.mesh = 0;
    const glm::dvec3 t = toYUp(model.origin);
    node.translation = {t.x, t.y, t.z};
    gltf.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    gltf.scenes.push_back(scene);
    gltf.defaultScene = 0;
    return gltf;
}

}  // namespace

void writeGlb(const std::filesystem::path& path, const TexturedModel& model, const ModelWriteOptions& options) {
    const std::string file = path.string();
    try {
        validateTexturedModel(model);
    } catch (const Error& e) {
        throw Error(cat(file, ": cannot write an invalid model: ", e.what()));
    }
    const bool anyTriangle = std::any_of(model.primitives.begin(), model.primitives.end(),
                                         [](const TexturedModel::Primitive& p) { return !p.indices.empty(); });
    if (!anyTriangle) throw Error(cat(file, ": cannot write a model without triangles"));
    // Fail before the (slow) page encoding when the file cannot be created anyway.
    const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw Error(cat(file, ": cannot write: ", dir.string(), " is not an existing directory"));

    std::vector<std::vector<unsigned char>> encoded;
    try {
        encoded = detail::encodePages(model.pages, options);
    } catch (const Error& e) {
        throw Error(cat(file, ": ", e.what()));
    }
    const tinygltf::Model gltf = buildGltf(model, encoded, options);
    encoded.clear();
    const size_t binBytes = gltf.buffers[0].data.size();
    if (binBytes > kMaxGlbBinBytes)
        throw Error(cat(file, ": ", binBytes, " bytes of geometry and images exceed what a GLB file can hold (",
                        kMaxGlbBinBytes, "); use fewer or smaller pages, JPEG, or OBJ"));
    writeFileAtomically(path, [&](std::ostream& out) {
        tinygltf::TinyGLTF writer;
        constexpr bool kPrettyPrint = false, kBinary = true;
        if (!writer.WriteGltfSceneToStream(&gltf, out, kPrettyPrint, kBinary))
            throw Error(cat(file, ": tinygltf could not serialise the model"));
    });
}

}  // namespace vktex
