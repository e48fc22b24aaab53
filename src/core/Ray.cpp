#include "tessera/core/Ray.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace tessera {

namespace {

std::int32_t floatBits(float value) {
    std::int32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return bits;
}

float bitsToFloat(std::int32_t bits) {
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

float offsetCoordinate(float coordinate, float normalComponent, float sceneScale) {
    const auto ulps = static_cast<std::int32_t>(intScale * normalComponent);
    const float byUlps = bitsToFloat(floatBits(coordinate) + (coordinate < 0.0f ? -ulps : ulps));
    return std::fabs(coordinate) < originRegion * sceneScale ? coordinate + floatScale * sceneScale * normalComponent
                                                             : byUlps;
}

}  // namespace

glm::vec3 offsetRayOrigin(const glm::vec3& point, const glm::vec3& normal, float sceneScale) {
    return {offsetCoordinate(point.x, normal.x, sceneScale), offsetCoordinate(point.y, normal.y, sceneScale),
            offsetCoordinate(point.z, normal.z, sceneScale)};
}

glm::vec3 offsetRayOriginToward(const glm::vec3& point, const glm::vec3& geometricNormal,
                                const glm::vec3& direction, float sceneScale) {
    return offsetRayOrigin(point, glm::dot(direction, geometricNormal) < 0.0f ? -geometricNormal : geometricNormal,
                           sceneScale);
}

}  // namespace tessera
