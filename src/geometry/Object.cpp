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
    if (!intersectLocal(transform_.toLocal(worldRay), tMax, local)) {
        return false;
    }
    hit.t = local.t;
    hit.point = transform_.pointToWorld(local.point);
    hit.uv = local.uv;
    hit.dpdu = transform_.vectorToWorld(local.dpdu);
    hit.dpdv = transform_.vectorToWorld(local.dpdv);
    hit.materialIndex = local.materialIndex >= 0 ? local.materialIndex : materialIndex_;
    hit.setFaceNormals(worldRay.direction, transform_.normalToWorld(local.geometricNormal),
                       transform_.normalToWorld(local.shadingNormal));
    return true;
}

bool Object::occluded(const Ray& worldRay, float tMax) const {
    return occludedLocal(transform_.toLocal(worldRay), tMax);
}

bool Object::occludedLocal(const Ray& localRay, float tMax) const {
    LocalHit ignored;
    return intersectLocal(localRay, tMax, ignored);
}

AABB Object::worldBounds() const {
    return transform_.boundsToWorld(localBounds());
}

}  // namespace tessera
