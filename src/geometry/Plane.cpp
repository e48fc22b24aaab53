#include "tessera/geometry/Plane.hpp"

#include "tessera/core/OrthonormalBasis.hpp"

#include <glm/geometric.hpp>

#include <xmmintrin.h>

#include <algorithm>
#include <limits>

namespace tessera {

Plane::Plane(const glm::vec3& point, const glm::vec3& normal)
    : point_(point), normal_(glm::normalize(normal)), worldNormal_(glm::normalize(normal_)) {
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

namespace {

static_assert(sizeof(Ray) == 6 * sizeof(float), "Ray is six packed floats");

// hitDistance for four consecutive rays (rays[0..3], limits tMax[0..3]) of a plane through `point`
// with unit `normal`, step by step, each operation the IEEE float operation it is there (this
// translation unit is built for baseline x86-64, which has no FMA to contract into): the lanes'
// t in `t`, and the mask of the lanes whose test is true. A lane whose approach is zero misses
// here too: cmpneq leaves it out, as the scalar test returns; a NaN approach passes cmpneq, as the
// scalar's == 0 test, and its NaN t fails both comparisons.
int fourHits(const Ray* rays, const float* tMax, const glm::vec3& point, const glm::vec3& normal, float* t) {
    // Each Ray is six floats, origin then direction: the four from its start, transposed, give ox,
    // oy, oz and dx; the four from its third float give dy and dz.
    const auto* r = reinterpret_cast<const float*>(rays);
    __m128 ox = _mm_loadu_ps(r);
    __m128 oy = _mm_loadu_ps(r + 6);
    __m128 oz = _mm_loadu_ps(r + 12);
    __m128 dx = _mm_loadu_ps(r + 18);
    _MM_TRANSPOSE4_PS(ox, oy, oz, dx);
    const __m128 back01 = _mm_unpackhi_ps(_mm_loadu_ps(r + 2), _mm_loadu_ps(r + 8));  // dy dy dz dz
    const __m128 back23 = _mm_unpackhi_ps(_mm_loadu_ps(r + 14), _mm_loadu_ps(r + 20));
    const __m128 dy = _mm_movelh_ps(back01, back23);
    const __m128 dz = _mm_movehl_ps(back23, back01);
    const __m128 nx = _mm_set1_ps(normal.x);
    const __m128 ny = _mm_set1_ps(normal.y);
    const __m128 nz = _mm_set1_ps(normal.z);
    // glm::dot sums as (x x' + y y') + z z'.
    const __m128 approach = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, nx), _mm_mul_ps(dy, ny)), _mm_mul_ps(dz, nz));
    const __m128 toPlane =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_sub_ps(_mm_set1_ps(point.x), ox), nx),
                              _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(point.y), oy), ny)),
                   _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(point.z), oz), nz));
    const __m128 distance = _mm_div_ps(toPlane, approach);
    const __m128 zero = _mm_setzero_ps();
    const __m128 hits = _mm_and_ps(_mm_cmpneq_ps(approach, zero), _mm_and_ps(_mm_cmpgt_ps(distance, zero),
                                                                             _mm_cmplt_ps(distance, _mm_loadu_ps(tMax))));
    _mm_storeu_ps(t, distance);
    return _mm_movemask_ps(hits);
}

}  // namespace

RayPacket::Mask Plane::hitLanes(const RayPacket& rays, float* t) const {
    RayPacket::Mask lanes = 0;
    const int whole = rays.size & ~3;
    for (int i = 0; i < whole; i += 4) {
        const auto group = static_cast<int>(rays.active >> i & 15);
        if (group != 0) {
            lanes |= static_cast<RayPacket::Mask>(fourHits(&rays.ray[i], &rays.tMax[i], point_, normal_, &t[i]) & group)
                     << i;
        }
    }
    // The last lanes of a size that is not a multiple of four, copied and padded with the last ray,
    // whose copies' bits are not active.
    const auto group = whole < rays.size ? static_cast<int>(rays.active >> whole & 15) : 0;
    if (group != 0) {
        Ray tail[4];
        float tailMax[4];
        float tailT[4];
        for (int k = 0; k < 4; ++k) {
            const int lane = std::min(whole + k, rays.size - 1);
            tail[k] = rays.ray[lane];
            tailMax[k] = rays.tMax[lane];
        }
        lanes |= static_cast<RayPacket::Mask>(fourHits(tail, tailMax, point_, normal_, tailT) & group) << whole;
        std::copy(tailT, tailT + (rays.size - whole), t + whole);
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

glm::vec3 Plane::pointAt(const Ray& ray, float t) const {
    // Project o + t d onto the plane so that the point carries no error along the normal.
    glm::vec3 p = ray.at(t);
    p -= glm::dot(p - point_, normal_) * normal_;
    return p;
}

void Plane::describeLocal(const Ray& worldRay, const HitRecord& record, Uv, LocalHit& hit) const {
    const float t = record.t;
    const glm::vec3 p = pointAt(localRay(worldRay), t);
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

void Plane::describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                                SurfaceHit* hits) const {
    if (!transform().isIdentity()) {
        LaneByLaneShape<Plane>::describeLocalPacket(worldRays, lanes, records, uv, hits);
        return;
    }
    // What Object::toSurfaceHit makes of describeLocal's LocalHit for the identity, field by field:
    // t, uv and point as they are (pointToWorld of the identity returns its argument), the object's
    // material (the LocalHit's is -1), dp/du and dp/dv as they are or zero (Uv::skippable), and the
    // one normal normalised (normalToWorld) and faced.
    const glm::vec3 dpdu = uv == Uv::skippable ? glm::vec3(0.0f) : tangent_;
    const glm::vec3 dpdv = uv == Uv::skippable ? glm::vec3(0.0f) : bitangent_;
    for (RayPacket::Mask m = lanes; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        const float t = records[i].t;
        const glm::vec3 p = pointAt(worldRays.ray[i], t);
        SurfaceHit& hit = hits[i];
        hit.t = t;
        hit.uv = {glm::dot(p - point_, tangent_), glm::dot(p - point_, bitangent_)};
        hit.materialIndex = materialIndex();
        hit.point = p;
        hit.dpdu = dpdu;
        hit.dpdv = dpdv;
        hit.setFaceNormals(worldRays.ray[i].direction, worldNormal_, worldNormal_);
    }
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
