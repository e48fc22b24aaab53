#include "tessera/geometry/Mesh.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace tessera {

std::vector<glm::vec3> angleWeightedNormals(const std::vector<glm::vec3>& positions,
                                            const std::vector<std::array<std::uint32_t, 3>>& triangles) {
    std::vector<glm::vec3> normals(positions.size(), glm::vec3(0.0f));
    for (const auto& triangle : triangles) {
        const glm::vec3 p[3] = {positions[triangle[0]], positions[triangle[1]], positions[triangle[2]]};
        const glm::vec3 faceNormal = glm::cross(p[1] - p[0], p[2] - p[0]);
        const float length = glm::length(faceNormal);
        if (!(length > 0.0f)) {
            continue;
        }
        const glm::vec3 unitNormal = faceNormal / length;
        for (int corner = 0; corner < 3; ++corner) {
            const glm::vec3 a = p[(corner + 1) % 3] - p[corner];
            const glm::vec3 b = p[(corner + 2) % 3] - p[corner];
            const float lengths = glm::length(a) * glm::length(b);
            if (!(lengths > 0.0f)) {
                continue;
            }
            const float angle = std::acos(std::clamp(glm::dot(a, b) / lengths, -1.0f, 1.0f));
            normals[triangle[corner]] += angle * unitNormal;
        }
    }
    for (glm::vec3& n : normals) {
        const float length = glm::length(n);
        n = length > 0.0f ? n / length : glm::vec3(0.0f);
    }
    return normals;
}

}  // namespace tessera
