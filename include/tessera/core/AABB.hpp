#pragma once

#include "tessera/core/Ray.hpp"

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <limits>

namespace tessera {

// gamma(n) = n u / (1 - n u), the bound on the relative error of n floating-point operations with
// unit roundoff u (Higham, "Accuracy and Stability of Numerical Algorithms"; pbrt-v4 sec. 6.8.1).
constexpr float gamma(int n) {
    constexpr float u = std::numeric_limits<float>::epsilon() * 0.5f;
    return (static_cast<float>(n) * u) / (1.0f - static_cast<float>(n) * u);
}

// An axis-aligned bounding box. An empty box has min = +inf and max = -inf, so that growing it by any
// point gives that point.
struct AABB {
    glm::vec3 min{std::numeric_limits<float>::infinity()};
    glm::vec3 max{-std::numeric_limits<float>::infinity()};

    bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
    void grow(const glm::vec3& point) {
        min = glm::min(min, point);
        max = glm::max(max, point);
    }
    void grow(const AABB& box) {
        min = glm::min(min, box.min);
        max = glm::max(max, box.max);
    }
    glm::vec3 center() const { return 0.5f * (min + max); }
    glm::vec3 extent() const { return max - min; }
    int longestAxis() const;
    // 0 for an empty box.
    float surfaceArea() const {
        const glm::vec3 e = glm::max(max - min, glm::vec3(0.0f));
        return 2.0f * (e.x * e.y + e.y * e.z + e.z * e.x);
    }
    bool bounded() const;  // finite on every axis (a plane's box is not)

    // Slab test for the parameter range [0, tMax]; on a hit, tNear receives the entry distance.
    // `inverseDirection` is 1 / ray.direction per component, so a zero component gives an infinity
    // of its own sign. The entry plane of each slab is chosen by that sign (Williams, Barrus, Morley,
    // Shirley 2005, "An Efficient and Robust Ray-Box Intersection Algorithm", JGT 10(1)), and the
    // comparisons are written so that a NaN from 0 * inf (the origin on a slab plane, the direction
    // parallel to it, for +0 and -0 alike) leaves the interval unchanged: such a ray lies on the
    // boundary and counts as inside. The exit distance is enlarged by 1 + 2 gamma(3) as in pbrt-v4
    // (Pharr, Jakob, Humphreys, "Physically Based Rendering", 4th ed., sec. 6.8.2) so that rounding
    // never culls a box the ray touches.
    bool intersect(const Ray& ray, const glm::vec3& inverseDirection, float tMax, float& tNear) const {
        float enter = 0.0f;
        float exit = tMax;
        for (int axis = 0; axis < 3; ++axis) {
            const bool negative = std::signbit(inverseDirection[axis]);
            const float nearPlane = negative ? max[axis] : min[axis];
            const float farPlane = negative ? min[axis] : max[axis];
            const float near = (nearPlane - ray.origin[axis]) * inverseDirection[axis];
            const float far = (farPlane - ray.origin[axis]) * inverseDirection[axis] * exitEnlargement;
            enter = near > enter ? near : enter;
            exit = far < exit ? far : exit;
        }
        tNear = enter;
        return enter <= exit;
    }

    static constexpr float exitEnlargement = 1.0f + 2.0f * gamma(3);
};

}  // namespace tessera
