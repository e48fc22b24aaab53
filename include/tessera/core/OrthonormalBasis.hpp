#pragma once

#include <glm/vec3.hpp>

#include <cmath>

namespace tessera {

// Two unit vectors that complete the unit vector n to a right-handed orthonormal basis
// (tangent, bitangent, n), continuous except across n.z = 0 and finite for every unit n.
// Duff et al. 2017, "Building an Orthonormal Basis, Revisited", JCGT 6(1).
inline void orthonormalBasis(const glm::vec3& n, glm::vec3& tangent, glm::vec3& bitangent) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float b = n.x * n.y * a;
    tangent = glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    bitangent = glm::vec3(b, sign + n.y * n.y * a, -n.y);
}

}  // namespace tessera
