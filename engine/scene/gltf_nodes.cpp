#include "scene/gltf_nodes.h"

#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "core/error.h"

namespace vktex::gltf_read {

glm::dmat4 nodeTransform(const tinygltf::Node& node, size_t index, const std::string& file) {
    constexpr size_t kMatrixValues = 16, kQuaternionValues = 4, kVectorValues = 3;
    auto need = [&](const std::vector<double>& v, size_t n, const char* what) {
        if (v.size() != n)
            throw Error(cat(file, ": node ", index, ": ", what, " must have ", n, " values, got ", v.size()));
    };
    if (!node.matrix.empty()) {
        need(node.matrix, kMatrixValues, "matrix");
        return glm::make_mat4(node.matrix.data());  // both column-major
    }
    glm::dmat4 m(1.0);
    if (!node.translation.empty()) {
        need(node.translation, kVectorValues, "translation");
        m = glm::translate(m, glm::make_vec3(node.translation.data()));
    }
    if (!node.rotation.empty()) {
        need(node.rotation, kQuaternionValues, "rotation");
        const std::vector<double>& r = node.rotation;  // glTF order: x, y, z, w
        m *= glm::mat4_cast(glm::normalize(glm::dquat(r[3], r[0], r[1], r[2])));
    }
    if (!node.scale.empty()) {
        need(node.scale, kVectorValues, "scale");
        m = glm::scale(m, glm::make_vec3(node.scale.data()));
    }
    return m;  // T * R * S
}

}  // namespace vktex::gltf_read
