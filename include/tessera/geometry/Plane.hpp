#pragma once

#include "tessera/geometry/Object.hpp"

namespace tessera {

// An infinite plane through `point` with unit `normal` (its front side). uv are world-unit
// coordinates along two fixed tangent directions, so a checkerboard's scale is squares per unit.
class Plane final : public Object {
public:
    Plane(const glm::vec3& point, const glm::vec3& normal);

    const char* typeName() const override { return "plane"; }

protected:
    bool findLocal(const Ray& localRay, float tMax, HitRecord& record) const override;
    void describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const override;
    // describeLocal lane by lane, called directly (Plane is final).
    void describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                             SurfaceHit* hits) const override;
    // The same test as findLocal.
    bool occludedLocal(const Ray& localRay, float tMax) const override;
    // Each lane gets findLocal's and occludedLocal's result to the bit (those tests called lane by
    // lane without a virtual call).
    RayPacket::Mask findLocalPacket(const RayPacket& localRays, HitRecord* records) const override;
    RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const override;
    AABB localBounds() const override;  // unbounded: infinite on the axes the plane spans

private:
    // The distance along the ray to the plane, when it lies in (0, tMax).
    bool hitDistance(const Ray& localRay, float tMax, float& t) const;
    glm::vec3 point_;
    glm::vec3 normal_;
    glm::vec3 tangent_;
    glm::vec3 bitangent_;
};

}  // namespace tessera
