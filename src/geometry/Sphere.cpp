#include "tessera/geometry/Sphere.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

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

void Sphere::describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const {
    const Ray ray = localRay(worldRay);
    const double root = record.root;
    const glm::dvec3 f = glm::dvec3(ray.origin) - glm::dvec3(center_);
    const glm::dvec3 d(ray.direction);
    // The hit point as center + radius * outward, with outward from the center-relative point
    // f + t d in double: o + t d in float would carry the rounding of the ray's length, which for a
    // small sphere far away is as large as the sphere, and the ray-origin offset relies on a point
    // accurate to a few ULPs.
    const glm::vec3 outward(glm::normalize(f + root * d));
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
    const float u = std::atan2(-outward.z, outward.x) * glm::one_over_two_pi<float>() + 0.5f;
    const float polar = std::acos(std::clamp(outward.y, -1.0f, 1.0f));
    hit.uv = {u, 1.0f - polar * glm::one_over_pi<float>()};
    // With phi = 2 pi (u - 1/2) = atan2(-z, x) and the polar angle theta = pi (1 - v) from +y,
    // p = center + r (sin theta cos phi, cos theta, -sin theta sin phi), so
    //   dp/du = 2 pi (z, 0, -x) (zero at the poles, where the frame falls back), and
    //   dp/dv = -pi dp/dtheta = pi r (-cos theta cos phi, sin theta, cos theta sin phi).
    const float sinPolar = std::sqrt(std::max(0.0f, 1.0f - outward.y * outward.y));
    const glm::vec2 around = sinPolar > 0.0f ? glm::vec2(outward.x, -outward.z) / sinPolar : glm::vec2(1.0f, 0.0f);
    hit.dpdu = glm::two_pi<float>() * radius_ * glm::vec3(outward.z, 0.0f, -outward.x);
    hit.dpdv = glm::pi<float>() * radius_ * glm::vec3(-outward.y * around.x, sinPolar, outward.y * around.y);
}

AABB Sphere::localBounds() const {
    return {center_ - glm::vec3(radius_), center_ + glm::vec3(radius_)};
}

}  // namespace tessera
