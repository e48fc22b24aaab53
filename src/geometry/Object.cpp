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
    LocalHit local;
    // The identity's local ray is the world ray itself (what toLocal returns), without the copy.
    const bool found = transform_.isIdentity() ? intersectLocal(worldRay, tMax, local)
                                               : intersectLocal(transform_.toLocal(worldRay), tMax, local);
    if (!found) {
        return false;
    }
    toSurfaceHit(worldRay, local, hit);
    return true;
}

void Object::toSurfaceHit(const Ray& worldRay, const LocalHit& local, SurfaceHit& hit) const {
    hit.t = local.t;
    hit.uv = local.uv;
    hit.materialIndex = local.materialIndex >= 0 ? local.materialIndex : materialIndex_;
    hit.point = transform_.pointToWorld(local.point);
    hit.dpdu = transform_.vectorToWorld(local.dpdu);
    hit.dpdv = transform_.vectorToWorld(local.dpdv);
    hit.setFaceNormals(worldRay.direction, transform_.normalToWorld(local.geometricNormal),
                       transform_.normalToWorld(local.shadingNormal));
}

RayPacket Object::toLocal(const RayPacket& worldRays) const {
    RayPacket local = worldRays;
    for (int i = 0; i < worldRays.size; ++i) {
        local.ray[i] = transform_.toLocal(worldRays.ray[i]);
    }
    return local;
}

RayPacket::Mask Object::intersect(const RayPacket& worldRays, SurfaceHit* hits) const {
    LocalHit local[RayPacket::capacity];
    const RayPacket::Mask hit = intersectLocalPacket(transform_.isIdentity() ? worldRays : toLocal(worldRays), local);
    for (RayPacket::Mask m = hit; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        toSurfaceHit(worldRays.ray[i], local[i], hits[i]);
    }
    return hit;
}

RayPacket::Mask Object::occluded(const RayPacket& worldRays) const {
    return occludedLocalPacket(transform_.isIdentity() ? worldRays : toLocal(worldRays));
}

RayPacket::Mask Object::intersectLocalPacket(const RayPacket& localRays, LocalHit* hits) const {
    RayPacket::Mask hit = 0;
    for (RayPacket::Mask m = localRays.active; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        if (intersectLocal(localRays.ray[i], localRays.tMax[i], hits[i])) {
            hit |= RayPacket::Mask{1} << i;
        }
    }
    return hit;
}

RayPacket::Mask Object::occludedLocalPacket(const RayPacket& localRays) const {
    RayPacket::Mask blocked = 0;
    for (RayPacket::Mask m = localRays.active; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        if (occludedLocal(localRays.ray[i], localRays.tMax[i])) {
            blocked |= RayPacket::Mask{1} << i;
        }
    }
    return blocked;
}

bool Object::occluded(const Ray& worldRay, float tMax) const {
    return transform_.isIdentity() ? occludedLocal(worldRay, tMax)  // as in intersect()
                                   : occludedLocal(transform_.toLocal(worldRay), tMax);
}

bool Object::occludedLocal(const Ray& localRay, float tMax) const {
    LocalHit ignored;
    return intersectLocal(localRay, tMax, ignored);
}

AABB Object::worldBounds() const {
    return transform_.boundsToWorld(localBounds());
}

}  // namespace tessera
