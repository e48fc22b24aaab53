#include "tessera/core/AABB.hpp"

#include <glm/common.hpp>

#include <cmath>

namespace tessera {

int AABB::longestAxis() const {
    const glm::vec3 e = extent();
    if (e.x >= e.y && e.x >= e.z) {
        return 0;
    }
    return e.y >= e.z ? 1 : 2;
}

bool AABB::bounded() const {
    return !empty() && std::isfinite(min.x) && std::isfinite(min.y) && std::isfinite(min.z) &&
           std::isfinite(max.x) && std::isfinite(max.y) && std::isfinite(max.z);
}

}  // namespace tessera
