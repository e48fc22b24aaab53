#pragma once

#include "tessera/geometry/Object.hpp"

namespace tessera {

// A sphere. uv (docs/scene-format.md): u = atan2(-z, x) / 2pi + 0.5 around the y axis, v = 1 - polar
// angle / pi from +y (v = 0 at the south pole and 1 at the north pole, so that images stand upright).
class Sphere final : public Object {
public:
    Sphere(const glm::vec3& center, float radius);

    const char* typeName() const override { return "sphere"; }
    const glm::vec3& center() const { return center_; }
    float radius() const { return radius_; }

protected:
    // The record keeps the root in double, from which describeLocal makes the point.
    bool findLocal(const Ray& localRay, float tMax, HitRecord& record) const override;
    void describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const override;
    // describeLocal lane by lane, called directly (Sphere is final).
    void describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                             SurfaceHit* hits) const override;
    // The same root as findLocal.
    bool occludedLocal(const Ray& localRay, float tMax) const override;
    // Each lane gets findLocal's and occludedLocal's result to the bit (those tests called lane by
    // lane without a virtual call, and a miss leaves at the discriminant's test).
    RayPacket::Mask findLocalPacket(const RayPacket& localRays, HitRecord* records) const override;
    RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const override;
    AABB localBounds() const override;

private:
    // The root findLocal takes (in double), when it lies in (0, tMax).
    bool nearestRoot(const Ray& localRay, float tMax, double& root) const;
    glm::vec3 center_;
    float radius_;
};

}  // namespace tessera
