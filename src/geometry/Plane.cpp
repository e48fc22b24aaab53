#include "tessera/geometry/Plane.hpp"

#include "tessera/core/OrthonormalBasis.hpp"

#include <glm/geometric.hpp>

#include <xmmintrin.h>

#include <algorithm>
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

RayPacket::Mask Plane::hitLanes(const RayPacket& rays, float* t) const {
    // hitDistance step by step, each operation the IEEE float operation it is there (this
    // translation unit is built for baseline x86-64, which has no FMA to contract into). A lane whose
    // approach is zero misses here too: cmpneq leaves it out, as the scalar test returns; a NaN
    // approach passes cmpneq, as the scalar's == 0 test, and its NaN t fails both comparisons.
    static_assert(sizeof(Ray) == 6 * sizeof(float), "Ray is six packed floats");
    const __m128 nx = _mm_set1_ps(normal_.x);
    const __m128 ny = _mm_set1_ps(normal_.y);
    const __m128 nz = _mm_set1_ps(normal_.z);
    const __m128 px = _mm_set1_ps(point_.x);
    const __m128 py = _mm_set1_ps(point_.y);
    const __m128 pz = _mm_set1_ps(point_.z);
    const __m128 zero = _mm_setzero_ps();
    RayPacket::Mask lanes = 0;
    for (int i = 0; i < rays.size; i += 4) {
        const auto group = static_cast<int>(rays.active >> i & 15);
        if (group == 0) {
            continue;
        }
        // The last group of a packet whose size is not a multiple of four repeats its last ray in
        // the lanes past the size, whose bits are not active.
        const int last = rays.size - 1;
        const auto* r0 = reinterpret_cast<const float*>(&rays.ray[i]);
        const auto* r1 = reinterpret_cast<const float*>(&rays.ray[std::min(i + 1, last)]);
        const auto* r2 = reinterpret_cast<const float*>(&rays.ray[std::min(i + 2, last)]);
        const auto* r3 = reinterpret_cast<const float*>(&rays.ray[std::min(i + 3, last)]);
        // Each Ray is six floats, origin then direction: the four from its start, transposed, give
        // ox, oy, oz and dx; the four from its third float give dy and dz.
        __m128 ox = _mm_loadu_ps(r0);
        __m128 oy = _mm_loadu_ps(r1);
        __m128 oz = _mm_loadu_ps(r2);
        __m128 dx = _mm_loadu_ps(r3);
        _MM_TRANSPOSE4_PS(ox, oy, oz, dx);
        const __m128 back01 = _mm_unpackhi_ps(_mm_loadu_ps(r0 + 2), _mm_loadu_ps(r1 + 2));  // dy dy dz dz
        const __m128 back23 = _mm_unpackhi_ps(_mm_loadu_ps(r2 + 2), _mm_loadu_ps(r3 + 2));
        const __m128 dy = _mm_movelh_ps(back01, back23);
        const __m128 dz = _mm_movehl_ps(back23, back01);
        const __m128 tMax = i + 4 <= rays.size ? _mm_loadu_ps(&rays.tMax[i])
                                               : _mm_setr_ps(rays.tMax[i], rays.tMax[std::min(i + 1, last)],
                                                             rays.tMax[std::min(i + 2, last)], rays.tMax[last]);
        // glm::dot sums as (x x' + y y') + z z'.
        const __m128 approach = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, nx), _mm_mul_ps(dy, ny)), _mm_mul_ps(dz, nz));
        const __m128 toPlane = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(_mm_sub_ps(px, ox), nx), _mm_mul_ps(_mm_sub_ps(py, oy), ny)),
            _mm_mul_ps(_mm_sub_ps(pz, oz), nz));
        const __m128 distance = _mm_div_ps(toPlane, approach);
        const __m128 hits = _mm_and_ps(_mm_cmpneq_ps(approach, zero),
                                       _mm_and_ps(_mm_cmpgt_ps(distance, zero), _mm_cmplt_ps(distance, tMax)));
        _mm_storeu_ps(&t[i], distance);
        lanes |= static_cast<RayPacket::Mask>(_mm_movemask_ps(hits) & group) << i;
    }
    return lanes;
}

RayPacket::Mask Plane::findLocalPacket(const RayPacket& localRays, HitRecord* records) const {
    float distances[RayPacket::capacity];
    const RayPacket::Mask hits = hitLanes(localRays, distances);
    for (RayPacket::Mask m = hits; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        records[i].t = distances[i];
    }
    return hits;
}

RayPacket::Mask Plane::occludedLocalPacket(const RayPacket& localRays) const {
    float distances[RayPacket::capacity];
    return hitLanes(localRays, distances);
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
