#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/core/Ray.hpp"

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

namespace tessera {

// An affine map from an object's local space to world space, with the inverse kept beside it.
// Objects intersect rays in local space (instancing): the world ray is carried into local space, so a
// moved, rotated or scaled object never changes its own geometry.
class Transform {
public:
    Transform() = default;  // identity
    explicit Transform(const glm::mat4& worldFromLocal);

    // worldFromLocal = translate * rotateZ * rotateY * rotateX * scale; angles in degrees.
    static Transform fromComponents(const glm::vec3& translate, const glm::vec3& rotateDegrees,
                                    const glm::vec3& scale);

    bool isIdentity() const { return identity_; }
    Ray toLocal(const Ray& worldRay) const;
    glm::vec3 pointToWorld(const glm::vec3& localPoint) const;
    // Tangent vectors (differences of points) transform by the linear part; their length scales.
    glm::vec3 vectorToWorld(const glm::vec3& localVector) const;
    // Normals transform by the inverse transpose; the result has unit length.
    glm::vec3 normalToWorld(const glm::vec3& localNormal) const;
    AABB boundsToWorld(const AABB& localBounds) const;
    const glm::mat4& worldFromLocal() const { return worldFromLocal_; }

private:
    glm::mat4 worldFromLocal_{1.0f};
    glm::mat4 localFromWorld_{1.0f};
    glm::mat3 normalToWorld_{1.0f};
    bool identity_ = true;
};

}  // namespace tessera
