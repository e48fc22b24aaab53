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
    // For the identity transform each lane's world hit written in one step, without the LocalHit
    // and Object's world map between: exactly the bits describeLocal and then the identity's map
    // give it (point and tangents passed on as they are, the normal normalised once more). Any
    // other transform: describeLocal lane by lane and the maps (LaneByLaneShape's form).
    void describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                             SurfaceHit* hits) const override;

private:
    friend class LaneByLaneShape<Sphere>;  // describeLocalPacket: describeLocal lane by lane
    // The root findLocal takes (in double), when it lies in (0, tMax).
    bool nearestRoot(const Ray& localRay, float tMax, double& root) const;
    // The active lanes i for which nearestRoot(localRays.ray[i], localRays.tMax[i], roots[i]) is
    // true, with those roots; two lanes at a time in SSE2, the same double operations in the same
    // order. roots[i] of the other lanes is unspecified. Contract: roots holds RayPacket::capacity.
    RayPacket::Mask hitLanes(const RayPacket& localRays, double* roots) const;
    // describeLocal's unit outward normal at the root of a local ray.
    glm::vec3 outwardAt(const Ray& localRay, double root) const;
    // describeLocal's uv, dp/du and dp/dv at the point of unit outward normal `outward`.
    void surfaceFrame(const glm::vec3& outward, glm::vec2& uv, glm::vec3& dpdu, glm::vec3& dpdv) const;
    glm::vec3 center_;
    float radius_;
};

}  // namespace tessera
