#include "tessera/geometry/Plane.hpp"

#include "tessera/core/OrthonormalBasis.hpp"

#include <glm/geometric.hpp>

#include <limits>

namespace tessera {

Plane::Plane(const glm::vec3& point, const glm::vec3& normal)
    : point_(point), normal_(glm::normalize(normal)) {
    orthonormalBasis(normal_, tangent_, bitangent_);
}

bool Plane::hitDistance(const Ray& ray, float tMax, float& t) const {
    const float approach = glm::dot(ray.direction, normal_);
    if (approach == 0.0f) {
        return false;  // parallel: no hit, also when the ray lies in the plane
    }
    t = glm::dot(point_ - ray.origin, normal_) / approach;
    return t > 0.0f && t < tMax;
}

bool Plane::findLocal(const Ray& ray, float tMax, HitRecord& record) const {
    float t = 0.0f;
    if (!hitDistance(ray, tMax, t)) {
        return false;
    }
    record.t = t;
    return true;
}

void Plane::describeLocal(const Ray& worldRay, const HitRecord& record, Uv, LocalHit& hit) const {
    const Ray ray = localRay(worldRay);
    const float t = record.t;
    // Project o + t d onto the plane so that the point carries no error along the normal.
    glm::vec3 p = ray.at(t);
    p -= glm::dot(p - point_, normal_) * normal_;
    hit.t = t;
    hit.point = p;
    hit.geometricNormal = normal_;
    hit.shadingNormal = normal_;
    hit.oneNormal = true;
    hit.uv = {glm::dot(p - point_, tangent_), glm::dot(p - point_, bitangent_)};
    hit.dpdu = tangent_;
    hit.dpdv = bitangent_;
    hit.materialIndex = -1;
}

bool Plane::occludedLocal(const Ray& ray, float tMax) const {
    float t = 0.0f;
    return hitDistance(ray, tMax, t);
}

AABB Plane::localBounds() const {
    constexpr float inf = std::numeric_limits<float>::infinity();
    return {glm::vec3(-inf), glm::vec3(inf)};
}

}  // namespace tessera
