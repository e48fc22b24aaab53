#pragma once

#include "tessera/geometry/LaneByLaneShape.hpp"

namespace tessera {

// An infinite plane through `point` with unit `normal` (its front side). uv are world-unit
// coordinates along two fixed tangent directions, so a checkerboard's scale is squares per unit.
class Plane final : public LaneByLaneShape<Plane> {
public:
    Plane(const glm::vec3& point, const glm::vec3& normal);

    const char* typeName() const override { return "plane"; }

protected:
    bool findLocal(const Ray& localRay, float tMax, HitRecord& record) const override;
    void describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const override;
    // The same test as findLocal.
    bool occludedLocal(const Ray& localRay, float tMax) const override;
    AABB localBounds() const override;  // unbounded: infinite on the axes the plane spans
    // hitDistance across lanes (hitLanes): each lane gets exactly findLocal's and occludedLocal's
    // answer for its ray alone.
    RayPacket::Mask findLocalPacket(const RayPacket& localRays, HitRecord* records) const override;
    RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const override;
    // For the identity transform each lane's world hit written in one step, without the LocalHit
    // and Object's world map between: exactly the bits describeLocal and then the identity's map
    // give it (a point and tangents passed on as they are, the normal normalised: worldNormal_).
    // Any other transform: describeLocal lane by lane and the maps (LaneByLaneShape's form).
    void describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                             SurfaceHit* hits) const override;

private:
    friend class LaneByLaneShape<Plane>;  // describeLocalPacket: describeLocal lane by lane
    // The distance along the ray to the plane, when it lies in (0, tMax).
    bool hitDistance(const Ray& localRay, float tMax, float& t) const;
    // The active lanes i for which hitDistance(localRays.ray[i], localRays.tMax[i], t[i]) is true,
    // with those distances; four lanes at a time in SSE, the same float operations in the same
    // order. t[i] of the other lanes is unspecified. Contract: t holds RayPacket::capacity.
    RayPacket::Mask hitLanes(const RayPacket& localRays, float* t) const;
    // The point of a local ray at distance t, projected onto the plane (describeLocal's point).
    glm::vec3 pointAt(const Ray& localRay, float t) const;
    glm::vec3 point_;
    glm::vec3 normal_;
    // glm::normalize(normal_): what the identity's normal map (Transform::normalToWorld) makes of
    // the normal every hit reports; normal_ is unit only to within rounding, so it is not the same
    // bits in general.
    glm::vec3 worldNormal_;
    glm::vec3 tangent_;
    glm::vec3 bitangent_;
};

}  // namespace tessera
