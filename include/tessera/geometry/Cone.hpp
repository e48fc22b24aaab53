#pragma once

#include "tessera/geometry/LaneByLaneShape.hpp"

namespace tessera {

// A finite right circular cone closed by its base disk: base center, unit axis toward the apex,
// base radius and height. uv on the side: u = angle around the axis / 2pi, v = height fraction
// (0 at the base, 1 at the apex). uv on the cap: the disk projected onto [0, 1]^2.
class Cone final : public LaneByLaneShape<Cone> {
public:
    Cone(const glm::vec3& baseCenter, const glm::vec3& axis, float radius, float height);

    const char* typeName() const override { return "cone"; }

protected:
    // The record says whether the hit is on the base (primitive 1) or the side (0).
    bool findLocal(const Ray& localRay, float tMax, HitRecord& record) const override;
    void describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const override;
    AABB localBounds() const override;

private:
    friend class LaneByLaneShape<Cone>;  // the packet forms: these members lane by lane
    glm::vec3 apexPoint() const { return baseCenter_ + height_ * axis_; }
    float squaredSlope() const { return (radius_ / height_) * (radius_ / height_); }  // k^2 = (R / H)^2

    glm::vec3 baseCenter_;
    glm::vec3 axis_;       // unit
    glm::vec3 tangent_;    // unit, perpendicular to the axis: u = 0
    glm::vec3 bitangent_;  // axis x tangent
    float radius_;
    float height_;
};

}  // namespace tessera
