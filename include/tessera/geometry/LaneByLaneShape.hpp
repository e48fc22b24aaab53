#pragma once

#include "tessera/geometry/Object.hpp"

namespace tessera {

// A shape whose packet forms are its single-ray forms lane by lane: Object's three packet overrides
// held once for the final shapes (Sphere, Plane, Cone, TriangleSoup), each lane calling Shape's own
// member by its qualified name (the curiously recurring template pattern), so the call a lane is
// direct and inlined where Object's defaults make a virtual one. Each lane gets exactly what the
// single-ray member gives its ray alone. A shape with a packet test of its own (TriangleSoup's
// kernel walks; Sphere's and Plane's tests across lanes) overrides findLocalPacket and
// occludedLocalPacket again.
// Contract: Shape derives from LaneByLaneShape<Shape> and lets it call its protected members
// (friend class LaneByLaneShape<Shape>).
template <class Shape>
class LaneByLaneShape : public Object {
protected:
    // describeLocal lane by lane, then the world map (Object::describeLanes).
    void describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                             SurfaceHit* hits) const override {
        describeLanes(worldRays, lanes, records, uv, hits, [&](const Ray& ray, const HitRecord& record, LocalHit& local) {
            shape().Shape::describeLocal(ray, record, uv, local);
        });
    }
    RayPacket::Mask findLocalPacket(const RayPacket& localRays, HitRecord* records) const override {
        return localRays.activeLanesWhere(
            [&](int i) { return shape().Shape::findLocal(localRays.ray[i], localRays.tMax[i], records[i]); });
    }
    RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const override {
        return localRays.activeLanesWhere(
            [&](int i) { return shape().Shape::occludedLocal(localRays.ray[i], localRays.tMax[i]); });
    }

private:
    const Shape& shape() const { return static_cast<const Shape&>(*this); }
};

}  // namespace tessera
