#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace tessera {

// A ray origin + t * direction. In world space the direction has unit length; in an object's local
// space it is the world direction carried through the inverse transform and is NOT renormalized, so
// that a hit distance t means the same point in both spaces.
struct Ray {
    glm::vec3 origin{0.0f};
    glm::vec3 direction{0.0f, 0.0f, 1.0f};

    glm::vec3 at(float t) const { return origin + t * direction; }
};

// Moves a surface point off the surface so that a ray leaving from it cannot hit that surface again.
// Wächter and Binder 2019, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems,
// ch. 6: each coordinate is pushed along the normal by a fixed number of float ULPs of itself, which
// covers the rounding of a hit point computed to a few ULPs (tessera's are: interpolated on
// triangles, re-projected onto spheres, planes and cones); a coordinate too close to zero for ULPs to
// mean anything is pushed by a tiny fraction of the scene's size instead. The paper fixes that
// fraction for scenes of unit size; here it is relative to `sceneScale`, so a scene shrunk to 1e-4
// gets the same offsets, relative to itself, as one of unit size.
// Contract: `normal` has unit length and points to the side the new ray leaves toward; sceneScale > 0
// is the extent of the scene's geometry (Scene::scale()).
inline glm::vec3 offsetRayOrigin(const glm::vec3& point, const glm::vec3& normal, float sceneScale = 1.0f);

// The origin for a ray that leaves `point` in `direction`, offset to the side of `geometricNormal`
// that the direction points into.
inline glm::vec3 offsetRayOriginToward(const glm::vec3& point, const glm::vec3& geometricNormal,
                                       const glm::vec3& direction, float sceneScale = 1.0f);

// The two above are inline: the renderer calls them for every hit it shades, and out of line
// (src/core/Ray.cpp until 2026-12-25) they were 66.5 M of scenes/default.json's 1,230.0 M
// instructions at 200 x 200 (docs/performance.md, "The analytic shapes in packets").
namespace rayoffset {

inline std::int32_t floatBits(float value) {
    std::int32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return bits;
}

inline float bitsToFloat(std::int32_t bits) {
    float value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
}

// The constants of Wächter and Binder's Listing 6-1, for a scene of unit size: below `originRegion`
// in magnitude a coordinate has too few significant ULPs, so it moves by `floatScale` * normal
// instead; elsewhere it moves by `intScale` * normal ULPs of itself. The paper's intScale of 256
// allows for hit points computed as o + t d; tessera's hit points are projected back onto their
// surfaces (or interpolated from a triangle's corners), to a few ULPs, and 256 ULPs at coordinates
// near 1e5 are 2 world units, more than the objects of a unit-size scene placed there. 32 ULPs is the
// smallest power of two with which tests/geometry/StabilityTest.cpp finds no self-hit on any primitive, also
// under transforms (with 16, rays starting just inside a cone hit its side again: the cone's
// quadratic classifies a point a few ULPs inside less precisely than its hit points are placed).
// It still moves coordinates near 1e5 by 0.25 units, which is why a unit-size scene translated
// there loses some contact-shadow pixels (see that test).
constexpr float originRegion = 1.0f / 32.0f;
constexpr float floatScale = 1.0f / 65536.0f;
constexpr float intScale = 32.0f;

inline float offsetCoordinate(float coordinate, float normalComponent, float sceneScale) {
    const auto ulps = static_cast<std::int32_t>(intScale * normalComponent);
    const float byUlps = bitsToFloat(floatBits(coordinate) + (coordinate < 0.0f ? -ulps : ulps));
    return std::fabs(coordinate) < originRegion * sceneScale ? coordinate + floatScale * sceneScale * normalComponent
                                                             : byUlps;
}

}  // namespace rayoffset

inline glm::vec3 offsetRayOrigin(const glm::vec3& point, const glm::vec3& normal, float sceneScale) {
    return {rayoffset::offsetCoordinate(point.x, normal.x, sceneScale),
            rayoffset::offsetCoordinate(point.y, normal.y, sceneScale),
            rayoffset::offsetCoordinate(point.z, normal.z, sceneScale)};
}

inline glm::vec3 offsetRayOriginToward(const glm::vec3& point, const glm::vec3& geometricNormal,
                                       const glm::vec3& direction, float sceneScale) {
    return offsetRayOrigin(point, glm::dot(direction, geometricNormal) < 0.0f ? -geometricNormal : geometricNormal,
                           sceneScale);
}

}  // namespace tessera
