#include "tessera/geometry/Sphere.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <emmintrin.h>

#include <algorithm>
#include <cmath>

namespace tessera {

Sphere::Sphere(const glm::vec3& center, float radius) : center_(center), radius_(radius) {}

bool Sphere::nearestRoot(const Ray& ray, float tMax, double& root) const {
    // Haines, Günther, Akenine-Möller 2019, "Precision Improvements for Ray/Sphere Intersection",
    // Ray Tracing Gems, ch. 7. Roots of a t^2 - 2 b t + c = 0 with
    //   a = d.d, b = -f.d, c = f.f - r^2, f = o - center,
    // where the discriminant b^2 - a c is computed as a (r^2 - |f + (b / a) d|^2), which keeps its
    // precision when the sphere is small or far away, and the roots as c / q and q / a with
    // q = b + sign(b) sqrt(discriminant), which avoids cancellation.
    // In double: f is the difference of two points that can be 1e4 apart around a sphere of radius
    // 1e-3, and closest the difference of two vectors of that length, whose float rounding alone is
    // about the radius; and d.d overflows a float for |d| > 1.8e19 (a far-scaled instance).
    const glm::dvec3 f = glm::dvec3(ray.origin) - glm::dvec3(center_);
    const glm::dvec3 d(ray.direction);
    const double r = radius_;
    const double a = glm::dot(d, d);
    const double b = -glm::dot(f, d);
    const glm::dvec3 closest = f + (b / a) * d;  // center -> closest point on the line
    const double discriminant = a * (r * r - glm::dot(closest, closest));
    if (!(discriminant >= 0.0)) {
        return false;
    }
    const double c = glm::dot(f, f) - r * r;
    const double q = b + std::copysign(std::sqrt(discriminant), b);
    if (q == 0.0) {
        return false;  // the ray starts on the sphere and is tangent there
    }
    double root0 = c / q;
    double root1 = q / a;
    if (root0 > root1) {
        std::swap(root0, root1);
    }
    const bool nearRoot = static_cast<float>(root0) > 0.0f;
    root = nearRoot ? root0 : root1;
    const auto t = static_cast<float>(root);
    return t > 0.0f && t < tMax;
}

namespace {

static_assert(sizeof(Ray) == 6 * sizeof(float), "Ray is six packed floats");

// Two lanes' rays as doubles, one component to a register. Each Ray is six floats, origin then
// direction, read as the four from its start and the four from its third float.
struct TwoRays {
    __m128d ox, oy, oz, dx, dy, dz;
};

TwoRays loadTwoRays(const Ray& first, const Ray& second) {
    const auto* p = reinterpret_cast<const float*>(&first);
    const auto* q = reinterpret_cast<const float*>(&second);
    const __m128 front = _mm_unpacklo_ps(_mm_loadu_ps(p), _mm_loadu_ps(q));         // ox ox oy oy
    const __m128 middle = _mm_unpackhi_ps(_mm_loadu_ps(p), _mm_loadu_ps(q));        // oz oz dx dx
    const __m128 back = _mm_unpackhi_ps(_mm_loadu_ps(p + 2), _mm_loadu_ps(q + 2));  // dy dy dz dz
    return {_mm_cvtps_pd(front),  _mm_cvtps_pd(_mm_movehl_ps(front, front)),
            _mm_cvtps_pd(middle), _mm_cvtps_pd(_mm_movehl_ps(middle, middle)),
            _mm_cvtps_pd(back),   _mm_cvtps_pd(_mm_movehl_ps(back, back))};
}

// glm::dot of two dvec3, two lanes at a time, summed as glm sums: (x x' + y y') + z z'.
__m128d dot(__m128d x, __m128d y, __m128d z, __m128d x2, __m128d y2, __m128d z2) {
    return _mm_add_pd(_mm_add_pd(_mm_mul_pd(x, x2), _mm_mul_pd(y, y2)), _mm_mul_pd(z, z2));
}

// The double lanes of a comparison of two floats (the low two of a float comparison's mask).
__m128d widen(__m128 floatMask) {
    return _mm_castps_pd(_mm_unpacklo_ps(floatMask, floatMask));
}

}  // namespace

RayPacket::Mask Sphere::hitLanes(const RayPacket& rays, double* roots) const {
    // nearestRoot step by step, two lanes to a register, each operation the IEEE operation that it
    // is there (this translation unit is built for baseline x86-64, which has no FMA to contract
    // into; sqrt, division and the double -> float conversions round as their scalar forms do), so
    // each lane's values have the bits of its single test's:
    //   copysign(x, b) is x's magnitude bits with b's sign bit;
    //   the swap `root0 > root1` is min_pd(root1, root0) and max_pd(root0, root1), which take the
    //   second operand when the comparison is false (also for NaN), as the swap does not happen;
    //   `!(discriminant >= 0)` and `q == 0` return false before the roots: here the lanes are
    //   computed on (NaN or not, no trap: the exceptions are masked) and those comparisons' masks
    //   drop them at the end (cmpge is false for NaN, cmpneq true, as the scalar tests).
    const __m128d cx = _mm_set1_pd(center_.x);
    const __m128d cy = _mm_set1_pd(center_.y);
    const __m128d cz = _mm_set1_pd(center_.z);
    const double r = radius_;
    const __m128d rr = _mm_set1_pd(r * r);
    const __m128d signBit = _mm_set1_pd(-0.0);
    const __m128d zero = _mm_setzero_pd();
    RayPacket::Mask lanes = 0;
    for (int i = 0; i < rays.size; i += 2) {
        const auto pair = static_cast<int>(rays.active >> i & 3);
        if (pair == 0) {
            continue;
        }
        // A packet of odd size computes its last lane twice; the second's bit is not active.
        const int next = i + 1 < rays.size ? i + 1 : i;
        const TwoRays ray = loadTwoRays(rays.ray[i], rays.ray[next]);
        const __m128d fx = _mm_sub_pd(ray.ox, cx);
        const __m128d fy = _mm_sub_pd(ray.oy, cy);
        const __m128d fz = _mm_sub_pd(ray.oz, cz);
        const __m128d a = dot(ray.dx, ray.dy, ray.dz, ray.dx, ray.dy, ray.dz);
        const __m128d b = _mm_xor_pd(dot(fx, fy, fz, ray.dx, ray.dy, ray.dz), signBit);  // -f.d
        const __m128d s = _mm_div_pd(b, a);
        const __m128d closestX = _mm_add_pd(fx, _mm_mul_pd(s, ray.dx));
        const __m128d closestY = _mm_add_pd(fy, _mm_mul_pd(s, ray.dy));
        const __m128d closestZ = _mm_add_pd(fz, _mm_mul_pd(s, ray.dz));
        const __m128d discriminant =
            _mm_mul_pd(a, _mm_sub_pd(rr, dot(closestX, closestY, closestZ, closestX, closestY, closestZ)));
        const __m128d c = _mm_sub_pd(dot(fx, fy, fz, fx, fy, fz), rr);
        const __m128d root = _mm_sqrt_pd(discriminant);
        const __m128d q = _mm_add_pd(b, _mm_or_pd(_mm_andnot_pd(signBit, root), _mm_and_pd(signBit, b)));
        const __m128d root0 = _mm_div_pd(c, q);
        const __m128d root1 = _mm_div_pd(q, a);
        const __m128d nearer = _mm_min_pd(root1, root0);
        const __m128d farther = _mm_max_pd(root0, root1);
        const __m128 zeroF = _mm_setzero_ps();
        const __m128d nearRoot = widen(_mm_cmpgt_ps(_mm_cvtpd_ps(nearer), zeroF));
        const __m128d chosen = _mm_or_pd(_mm_and_pd(nearRoot, nearer), _mm_andnot_pd(nearRoot, farther));
        const __m128 t = _mm_cvtpd_ps(chosen);
        const __m128 tMax = _mm_unpacklo_ps(_mm_load_ss(&rays.tMax[i]), _mm_load_ss(&rays.tMax[next]));
        const __m128 inRange = _mm_and_ps(_mm_cmpgt_ps(t, zeroF), _mm_cmplt_ps(t, tMax));
        const __m128d hits =
            _mm_and_pd(_mm_and_pd(_mm_cmpge_pd(discriminant, zero), _mm_cmpneq_pd(q, zero)), widen(inRange));
        _mm_storeu_pd(&roots[i], chosen);
        lanes |= static_cast<RayPacket::Mask>(_mm_movemask_pd(hits) & pair) << i;
    }
    return lanes;
}

RayPacket::Mask Sphere::findLocalPacket(const RayPacket& localRays, HitRecord* records) const {
    double roots[RayPacket::capacity];
    const RayPacket::Mask hits = hitLanes(localRays, roots);
    for (RayPacket::Mask m = hits; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        records[i].t = static_cast<float>(roots[i]);
        records[i].root = roots[i];
    }
    return hits;
}

RayPacket::Mask Sphere::occludedLocalPacket(const RayPacket& localRays) const {
    double roots[RayPacket::capacity];
    return hitLanes(localRays, roots);
}

bool Sphere::occludedLocal(const Ray& ray, float tMax) const {
    double root = 0.0;
    return nearestRoot(ray, tMax, root);
}

bool Sphere::findLocal(const Ray& ray, float tMax, HitRecord& record) const {
    double root = 0.0;
    if (!nearestRoot(ray, tMax, root)) {
        return false;
    }
    record.t = static_cast<float>(root);
    record.root = root;
    return true;
}

glm::vec3 Sphere::outwardAt(const Ray& ray, double root) const {
    const glm::dvec3 f = glm::dvec3(ray.origin) - glm::dvec3(center_);
    const glm::dvec3 d(ray.direction);
    // The hit point as center + radius * outward, with outward from the center-relative point
    // f + t d in double: o + t d in float would carry the rounding of the ray's length, which for a
    // small sphere far away is as large as the sphere, and the ray-origin offset relies on a point
    // accurate to a few ULPs.
    return glm::vec3(glm::normalize(f + root * d));
}

void Sphere::surfaceFrame(const glm::vec3& outward, glm::vec2& uv, glm::vec3& dpdu, glm::vec3& dpdv) const {
    const float u = std::atan2(-outward.z, outward.x) * glm::one_over_two_pi<float>() + 0.5f;
    const float polar = std::acos(std::clamp(outward.y, -1.0f, 1.0f));
    uv = {u, 1.0f - polar * glm::one_over_pi<float>()};
    // With phi = 2 pi (u - 1/2) = atan2(-z, x) and the polar angle theta = pi (1 - v) from +y,
    // p = center + r (sin theta cos phi, cos theta, -sin theta sin phi), so
    //   dp/du = 2 pi (z, 0, -x) (zero at the poles, where the frame falls back), and
    //   dp/dv = -pi dp/dtheta = pi r (-cos theta cos phi, sin theta, cos theta sin phi).
    const float sinPolar = std::sqrt(std::max(0.0f, 1.0f - outward.y * outward.y));
    const glm::vec2 around = sinPolar > 0.0f ? glm::vec2(outward.x, -outward.z) / sinPolar : glm::vec2(1.0f, 0.0f);
    dpdu = glm::two_pi<float>() * radius_ * glm::vec3(outward.z, 0.0f, -outward.x);
    dpdv = glm::pi<float>() * radius_ * glm::vec3(-outward.y * around.x, sinPolar, outward.y * around.y);
}

void Sphere::describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const {
    const glm::vec3 outward = outwardAt(localRay(worldRay), record.root);
    hit.t = record.t;
    hit.point = center_ + radius_ * outward;
    hit.geometricNormal = outward;
    hit.shadingNormal = outward;
    hit.oneNormal = true;
    hit.materialIndex = -1;
    if (uv == Uv::skippable) {
        hit.uv = glm::vec2(0.0f);
        hit.dpdu = glm::vec3(0.0f);
        hit.dpdv = glm::vec3(0.0f);
        return;
    }
    surfaceFrame(outward, hit.uv, hit.dpdu, hit.dpdv);
}

void Sphere::describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                                 SurfaceHit* hits) const {
    if (!transform().isIdentity()) {
        LaneByLaneShape<Sphere>::describeLocalPacket(worldRays, lanes, records, uv, hits);
        return;
    }
    // What Object::toSurfaceHit makes of describeLocal's LocalHit for the identity, field by field:
    // t, point, uv, dp/du and dp/dv as they are (pointToWorld and vectorToWorld of the identity
    // return their argument; zero with Uv::skippable, as describeLocal leaves them), the object's
    // material (the LocalHit's is -1), and the one normal normalised (normalToWorld) and faced.
    for (RayPacket::Mask m = lanes; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        const Ray& ray = worldRays.ray[i];
        const glm::vec3 outward = outwardAt(ray, records[i].root);
        SurfaceHit& hit = hits[i];
        hit.t = records[i].t;
        hit.point = center_ + radius_ * outward;
        hit.materialIndex = materialIndex();
        if (uv == Uv::skippable) {
            hit.uv = glm::vec2(0.0f);
            hit.dpdu = glm::vec3(0.0f);
            hit.dpdv = glm::vec3(0.0f);
        } else {
            surfaceFrame(outward, hit.uv, hit.dpdu, hit.dpdv);
        }
        const glm::vec3 normal = glm::normalize(outward);
        hit.setFaceNormals(ray.direction, normal, normal);
    }
}

AABB Sphere::localBounds() const {
    return {center_ - glm::vec3(radius_), center_ + glm::vec3(radius_)};
}

}  // namespace tessera
