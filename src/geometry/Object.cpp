#include "tessera/geometry/Object.hpp"

#include <glm/geometric.hpp>

namespace tessera {

void SurfaceHit::setFaceNormals(const glm::vec3& rayDirection, const glm::vec3& outwardGeometric,
                                const glm::vec3& outwardShading) {
    frontFace = glm::dot(rayDirection, outwardGeometric) < 0.0f;
    geometricNormal = frontFace ? outwardGeometric : -outwardGeometric;
    shadingNormal = frontFace ? outwardShading : -outwardShading;
}

bool Object::intersect(const Ray& worldRay, float tMax, SurfaceHit& hit) const {
    HitRecord record;
    if (!closestHit(worldRay, tMax, record)) {
        return false;
    }
    describe(worldRay, record, hit);
    return true;
}

bool Object::closestHit(const Ray& worldRay, float tMax, HitRecord& record) const {
    // The identity's local ray is the world ray itself (what toLocal returns), without the copy.
    return transform_.isIdentity() ? findLocal(worldRay, tMax, record) : findLocal(transform_.toLocal(worldRay), tMax, record);
}

void Object::describe(const Ray& worldRay, const HitRecord& record, SurfaceHit& hit, Uv uv) const {
    LocalHit local;
    describeLocal(worldRay, record, uv, local);
    toSurfaceHit(worldRay, local, uv, hit);
}

void Object::toSurfaceHit(const Ray& worldRay, const LocalHit& local, Uv uv, SurfaceHit& hit) const {
    hit.t = local.t;
    hit.uv = local.uv;
    hit.materialIndex = local.materialIndex >= 0 ? local.materialIndex : materialIndex_;
    hit.point = transform_.pointToWorld(local.point);
    if (uv == Uv::skippable) {
        hit.dpdu = glm::vec3(0.0f);
        hit.dpdv = glm::vec3(0.0f);
    } else {
        hit.dpdu = transform_.vectorToWorld(local.dpdu);
        hit.dpdv = transform_.vectorToWorld(local.dpdv);
    }
    if (local.oneNormal) {
        // A sphere, plane, cone, or a mesh hit without a vertex normal reports one normal twice: it
        // is mapped once (the same operations on the same bits give the same bits).
        const glm::vec3 normal = transform_.normalToWorld(local.geometricNormal);
        hit.setFaceNormals(worldRay.direction, normal, normal);
    } else {
        hit.setFaceNormals(worldRay.direction, transform_.normalToWorld(local.geometricNormal),
                           transform_.normalToWorld(local.shadingNormal));
    }
}

void Object::describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                                 SurfaceHit* hits) const {
    describeLanes(worldRays, lanes, records, uv, hits,
                  [&](const Ray& ray, const HitRecord& record, LocalHit& local) { describeLocal(ray, record, uv, local); });
}

RayPacket Object::toLocal(const RayPacket& worldRays) const {
    // Only the active lanes' rays are carried over (the others are never traced: RayPacket's
    // contract). The limits, size and mask come with a copy of the whole packet: a packet made
    // empty writes all 64 rays by Ray's default member initialisers before anything is copied, and
    // cost more (docs/performance.md, "The packet's way into local space").
    RayPacket local = worldRays;
    transform_.toLocal(worldRays.ray, worldRays.active, local.ray);
    return local;
}

RayPacket::Mask Object::closestHits(const RayPacket& worldRays, HitRecord* records) const {
    // The identity's local rays are the world rays themselves, without the packet's copy (which a
    // conditional expression of the packet and toLocal's result would make).
    return transform_.isIdentity() ? findLocalPacket(worldRays, records) : findLocalPacket(toLocal(worldRays), records);
}

RayPacket::Mask Object::occluded(const RayPacket& worldRays) const {
    return transform_.isIdentity() ? occludedLocalPacket(worldRays) : occludedLocalPacket(toLocal(worldRays));  // as in closestHits()
}

RayPacket::Mask Object::findLocalPacket(const RayPacket& localRays, HitRecord* records) const {
    return localRays.activeLanesWhere([&](int i) { return findLocal(localRays.ray[i], localRays.tMax[i], records[i]); });
}

RayPacket::Mask Object::occludedLocalPacket(const RayPacket& localRays) const {
    return localRays.activeLanesWhere([&](int i) { return occludedLocal(localRays.ray[i], localRays.tMax[i]); });
}

bool Object::occluded(const Ray& worldRay, float tMax) const {
    return transform_.isIdentity() ? occludedLocal(worldRay, tMax)  // as in intersect()
                                   : occludedLocal(transform_.toLocal(worldRay), tMax);
}

bool Object::occludedLocal(const Ray& localRay, float tMax) const {
    HitRecord ignored;
    return findLocal(localRay, tMax, ignored);
}

AABB Object::worldBounds() const {
    return transform_.boundsToWorld(localBounds());
}

}  // namespace tessera
