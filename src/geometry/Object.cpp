#include "tessera/geometry/Object.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cstddef>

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

void Object::toSurfaceHits(const RayPacket& worldRays, const int* lane, const LocalHit* local, int count, Uv uv,
                           SurfaceHit* hits) const {
    // Each map reads its field of the local hits in place (stride: one LocalHit) and writes a
    // vec3 a lane; what is left lane by lane is what branches (the material, the skipped uv, a
    // single normal, the face).
    constexpr std::size_t stride = sizeof(LocalHit);
    glm::vec3 point[RayPacket::capacity];
    glm::vec3 geometricNormal[RayPacket::capacity];
    glm::vec3 shadingNormal[RayPacket::capacity];
    glm::vec3 dpdu[RayPacket::capacity];
    glm::vec3 dpdv[RayPacket::capacity];
    transform_.pointsToWorld(&local[0].point, stride, count, point);
    transform_.normalsToWorld(&local[0].geometricNormal, stride, count, geometricNormal);
    // A lane of one normal takes its geometric normal twice, as toSurfaceHit does; the shading
    // normals are mapped only where a lane has its own.
    const bool twoNormals = std::any_of(local, local + count, [](const LocalHit& hit) { return !hit.oneNormal; });
    if (twoNormals) {
        transform_.normalsToWorld(&local[0].shadingNormal, stride, count, shadingNormal);
    }
    if (uv != Uv::skippable) {
        transform_.vectorsToWorld(&local[0].dpdu, stride, count, dpdu);
        transform_.vectorsToWorld(&local[0].dpdv, stride, count, dpdv);
    }
    for (int k = 0; k < count; ++k) {
        SurfaceHit& hit = hits[lane[k]];
        hit.t = local[k].t;
        hit.uv = local[k].uv;
        hit.materialIndex = local[k].materialIndex >= 0 ? local[k].materialIndex : materialIndex_;
        hit.point = point[k];
        hit.dpdu = uv == Uv::skippable ? glm::vec3(0.0f) : dpdu[k];
        hit.dpdv = uv == Uv::skippable ? glm::vec3(0.0f) : dpdv[k];
        hit.setFaceNormals(worldRays.ray[lane[k]].direction, geometricNormal[k],
                           local[k].oneNormal ? geometricNormal[k] : shadingNormal[k]);
    }
}

void Object::describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                                 SurfaceHit* hits) const {
    describeLanes(worldRays, lanes, records, uv, hits,
                  [&](const Ray& ray, const HitRecord& record, LocalHit& local) { describeLocal(ray, record, uv, local); });
}

RayPacket Object::toLocal(const RayPacket& worldRays) const {
    // The rays of every group of four lanes that holds an active lane are carried over, the inactive
    // lanes of those groups too (never traced: RayPacket's contract; Transform::toLocal maps four
    // at a time). The limits, size and mask come with a copy of the whole packet: a packet made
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
