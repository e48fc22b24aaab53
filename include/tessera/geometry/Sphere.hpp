#pragma once

#include "tessera/geometry/LaneByLaneShape.hpp"

namespace tessera {

// A sphere. uv (docs/scene-format.md): u = atan2(-z, x) / 2pi + 0.5 around the y axis, v = 1 - polar
// angle / pi from +y (v = 0 at the south pole and 1 at the north pole, so that images stand upright).
class Sphere final : public LaneByLaneShape<Sphere> {
public:
    Sphere(const glm::vec3& center, float radius);

    const char* typeName() const override { return "sphere"; }
    const glm::vec3& center() const { return center_; }
    float radius() const { return radius_; }

protected:
    // The record keeps the root in double, from which describeLocal makes the point.
    bool findLocal(const Ray& localRay, float tMax, HitRecord& record) const override;
    void describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const override;
    // The same root as findLocal.
    bool occludedLocal(const Ray& localRay, float tMax) const override;
    AABB localBounds() const override;
    // nearestRoot across lanes (hitLanes): each lane gets exactly findLocal's and occludedLocal's
    // answer for its ray alone.
    RayPacket::Mask findLocalPacket(const RayPacket& localRays, HitRecord* records) const override;
    RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const override;

private:
    friend class LaneByLaneShape<Sphere>;  // describeLocalPacket: describeLocal lane by lane
    // The root findLocal takes (in double), when it lies in (0, tMax).
    bool nearestRoot(const Ray& localRay, float tMax, double& root) const;
    // The active lanes i for which nearestRoot(localRays.ray[i], localRays.tMax[i], roots[i]) is
    // true, with those roots; two lanes at a time in SSE2, the same double operations in the same
    // order. roots[i] of the other lanes is unspecified. Contract: roots holds RayPacket::capacity.
    RayPacket::Mask hitLanes(const RayPacket& localRays, double* roots) const;
    glm::vec3 center_;
    float radius_;
};

}  // namespace tessera
