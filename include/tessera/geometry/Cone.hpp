#pragma once

#include "tessera/geometry/Object.hpp"

namespace tessera {

// A finite right circular cone closed by its base disk: base center, unit axis toward the apex,
// base radius and height. uv on the side: u = angle around the axis / 2pi, v = height fraction
// (0 at the base, 1 at the apex). uv on the cap: the disk projected onto [0, 1]^2.
class Cone final : public Object {
public:
    Cone(const glm::vec3& baseCenter, const glm::vec3& axis, float radius, float height);

    const char* typeName() const override { return "cone"; }

protected:
    bool intersectLocal(const Ray& localRay, float tMax, LocalHit& hit) const override;
    AABB localBounds() const override;

private:
    glm::vec3 baseCenter_;
    glm::vec3 axis_;       // unit
    glm::vec3 tangent_;    // unit, perpendicular to the axis: u = 0
    glm::vec3 bitangent_;  // axis x tangent
    float radius_;
    float height_;
};

}  // namespace tessera
