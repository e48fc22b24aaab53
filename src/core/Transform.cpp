#include "tessera/core/Transform.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

namespace tessera {

Transform::Transform(const glm::mat4& worldFromLocal)
    : worldFromLocal_(worldFromLocal),
      localFromWorld_(glm::inverse(worldFromLocal)),
      normalToWorld_(glm::transpose(glm::inverse(glm::mat3(worldFromLocal)))),
      identity_(worldFromLocal == glm::mat4(1.0f)) {}

Transform Transform::fromComponents(const glm::vec3& translate, const glm::vec3& rotateDegrees,
                                    const glm::vec3& scale) {
    glm::mat4 m = glm::translate(glm::mat4(1.0f), translate);
    m = glm::rotate(m, glm::radians(rotateDegrees.z), glm::vec3(0.0f, 0.0f, 1.0f));
    m = glm::rotate(m, glm::radians(rotateDegrees.y), glm::vec3(0.0f, 1.0f, 0.0f));
    m = glm::rotate(m, glm::radians(rotateDegrees.x), glm::vec3(1.0f, 0.0f, 0.0f));
    m = glm::scale(m, scale);
    return Transform(m);
}

AABB Transform::boundsToWorld(const AABB& localBounds) const {
    if (identity_ || !localBounds.bounded()) {
        return localBounds;
    }
    AABB world;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p((corner & 1) ? localBounds.max.x : localBounds.min.x,
                          (corner & 2) ? localBounds.max.y : localBounds.min.y,
                          (corner & 4) ? localBounds.max.z : localBounds.min.z);
        world.grow(pointToWorld(p));
    }
    return world;
}

}  // namespace tessera
