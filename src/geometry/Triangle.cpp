#include "tessera/geometry/Triangle.hpp"

#include <glm/geometric.hpp>

namespace tessera {

glm::vec3 Triangle::geometricNormal() const {
    return glm::cross(p[1] - p[0], p[2] - p[0]);
}

}  // namespace tessera
