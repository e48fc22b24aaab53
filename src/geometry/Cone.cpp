#include "tessera/geometry/Cone.hpp"

#include "tessera/core/OrthonormalBasis.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tessera {

Cone::Cone(const glm::vec3& baseCenter, const glm::vec3& axis, float radius, float height)
    : baseCenter_(baseCenter), axis_(glm::normalize(axis)), radius_(radius), height_(height) {
    orthonormalBasis(axis_, tangent_, bitangent_);
}

namespace {

struct Interval {
    float enter;
    float exit;
    bool empty() const { return !(enter <= exit); }
};

constexpr float infinity = std::numeric_limits<float>::infinity();

}  // namespace

bool Cone::findLocal(const Ray& ray, float tMax, HitRecord& record) const {
    // The solid cone is the intersection of two convex sets: the inside of the infinite double cone
    // {f <= 0} and the slab {-H <= height <= 0} between the base plane and the apex plane, with
    // height measured along the axis from the apex. The ray's parameter range inside the solid is
    // the intersection of its ranges inside each set; the surface it enters or leaves by is the set
    // whose bound is binding. Deciding the rim this way leaves no crack between side and cap: a ray
    // is inside the solid on one interval, whatever rounding does to each bound.
    const glm::vec3 apex = apexPoint();
    const float widen = 1.0f + squaredSlope();
    const glm::vec3 v = ray.origin - apex;
    const float da = glm::dot(ray.direction, axis_);
    const float va = glm::dot(v, axis_);

    // Slab.
    Interval slab{-infinity, infinity};
    bool slabEnterIsBase = false;
    bool slabExitIsBase = false;
    if (da != 0.0f) {
        const float tBase = (-height_ - va) / da;
        const float tApexPlane = -va / da;
        slabEnterIsBase = tBase < tApexPlane;
        slab = slabEnterIsBase ? Interval{tBase, tApexPlane} : Interval{tApexPlane, tBase};
        slabExitIsBase = !slabEnterIsBase;
    } else if (va > 0.0f || va < -height_) {
        return false;
    }

    // Double cone: |v + t d|^2 - (1 + k^2) ((v + t d).a)^2 = A t^2 + 2 B t + C <= 0. Its inside along
    // the ray is one interval when A > 0 and two (around the gap between the roots) when A < 0;
    // A = 0 (the ray parallel to the side) makes f linear in t.
    const float A = glm::dot(ray.direction, ray.direction) - widen * da * da;
    const float B = glm::dot(v, ray.direction) - widen * va * da;
    const float C = glm::dot(v, v) - widen * va * va;
    Interval inside[2] = {{infinity, -infinity}, {infinity, -infinity}};
    if (A == 0.0f) {
        if (B != 0.0f) {
            const float root = -C / (2.0f * B);
            inside[0] = B > 0.0f ? Interval{-infinity, root} : Interval{root, infinity};
        } else if (C <= 0.0f) {
            inside[0] = {-infinity, infinity};
        }
    } else {
        const float discriminant = B * B - A * C;
        if (discriminant >= 0.0f) {
            // Roots without cancellation: q / A and C / q with q = -B - sign(B) sqrt(discriminant).
            const float q = -B - std::copysign(std::sqrt(discriminant), B);
            float r0 = q / A;
            float r1 = q != 0.0f ? C / q : r0;
            if (r0 > r1) {
                std::swap(r0, r1);
            }
            if (A > 0.0f) {
                inside[0] = {r0, r1};
            } else {
                inside[0] = {-infinity, r0};
                inside[1] = {r1, infinity};
            }
        } else if (A < 0.0f) {
            inside[0] = {-infinity, infinity};
        }
    }

    // Nearest boundary crossing in (0, tMax) over the candidate intervals.
    float best = tMax;
    bool onCap = false;
    bool found = false;
    for (const Interval& part : inside) {
        const Interval solid{std::max(part.enter, slab.enter), std::min(part.exit, slab.exit)};
        if (solid.empty()) {
            continue;
        }
        const bool enterIsSlab = slab.enter >= part.enter;
        const bool exitIsSlab = slab.exit <= part.exit;
        if (solid.enter > 0.0f && solid.enter < best) {
            best = solid.enter;
            onCap = enterIsSlab && slabEnterIsBase;
            found = true;
        } else if (solid.enter <= 0.0f && solid.exit > 0.0f && solid.exit < best) {
            best = solid.exit;
            onCap = exitIsSlab && slabExitIsBase;
            found = true;
        }
    }
    if (!found) {
        return false;
    }
    record.t = best;
    record.primitive = onCap ? 1 : 0;
    return true;
}

void Cone::describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const {
    const Ray ray = localRay(worldRay);
    const glm::vec3 apex = apexPoint();
    const float slopeSquared = squaredSlope();
    const float widen = 1.0f + slopeSquared;
    const float best = record.t;
    hit.t = best;
    hit.materialIndex = -1;
    hit.oneNormal = true;  // the side's and the base's
    glm::vec3 p = ray.at(best);
    if (record.primitive == 1) {
        p -= glm::dot(p - baseCenter_, axis_) * axis_;  // onto the cap plane
        const glm::vec3 fromCenter = p - baseCenter_;
        hit.point = p;
        hit.geometricNormal = -axis_;
        hit.shadingNormal = -axis_;
        hit.uv = {0.5f + 0.5f * glm::dot(fromCenter, tangent_) / radius_,
                  0.5f + 0.5f * glm::dot(fromCenter, bitangent_) / radius_};
        hit.dpdu = 2.0f * radius_ * tangent_;
        hit.dpdv = 2.0f * radius_ * bitangent_;
        return;
    }
    // o + t d carries the rounding of t, scaled by the ray's length, which can be far larger than the
    // surface offset of Ray.hpp allows for. One Newton step of f(q) = |q|^2 - (1 + k^2)(q.a)^2 along
    // its gradient moves the point back onto the surface, to within a few ULPs of its apex-relative
    // coordinates.
    {
        const glm::vec3 q = p - apex;
        const float qa = glm::dot(q, axis_);
        const glm::vec3 halfGradient = q - widen * qa * axis_;
        const float g2 = glm::dot(halfGradient, halfGradient);
        if (g2 > 0.0f) {
            const float f = glm::dot(q, q) - widen * qa * qa;
            p -= (f / (2.0f * g2)) * halfGradient;
        }
    }
    const glm::vec3 fromApex = p - apex;
    const float along = glm::dot(fromApex, axis_);  // <= 0
    const glm::vec3 radial = fromApex - along * axis_;
    // Half the gradient of f: q_perp - k^2 (q.a) a. It vanishes at the apex, where the axis is the
    // one direction outward for every side.
    glm::vec3 normal = radial - slopeSquared * along * axis_;
    if (glm::dot(normal, normal) == 0.0f) {
        normal = axis_;
    }
    hit.point = p;
    hit.geometricNormal = normal;
    hit.shadingNormal = normal;
    if (uv == Uv::skippable) {
        hit.uv = glm::vec2(0.0f);
        hit.dpdu = glm::vec3(0.0f);
        hit.dpdv = glm::vec3(0.0f);
        return;
    }
    const float angle = std::atan2(glm::dot(radial, bitangent_), glm::dot(radial, tangent_));
    hit.uv = {angle * glm::one_over_two_pi<float>() + 0.5f, std::clamp(1.0f + along / height_, 0.0f, 1.0f)};
    // (tangent, bitangent, axis) is right-handed, so the angle grows along axis x radial, and
    // dp/du = 2 pi (axis x radial): zero at the apex, where the frame falls back. Along v the point
    // runs from the rim (v = 0) to the apex (v = 1): dp/dv = height axis - radius radial / |radial|.
    const float radialLength = glm::length(radial);
    hit.dpdu = glm::two_pi<float>() * glm::cross(axis_, radial);
    hit.dpdv = height_ * axis_ - (radialLength > 0.0f ? (radius_ / radialLength) * radial : glm::vec3(0.0f));
}

AABB Cone::localBounds() const {
    // The base disk's box plus the apex: the disk extends r * sqrt(1 - a_i^2) along axis i.
    const glm::vec3 reach = radius_ * glm::sqrt(glm::max(glm::vec3(0.0f), 1.0f - axis_ * axis_));
    AABB box{baseCenter_ - reach, baseCenter_ + reach};
    box.grow(baseCenter_ + height_ * axis_);
    return box;
}

}  // namespace tessera
