// offsetRayOrigin and offsetRayOriginToward (include/tessera/core/Ray.hpp) against the scalar form
// they replaced, kept here as the reference: where the header offsets the three coordinates in one
// SSE2 register, every output bit must equal the scalar form's, for random points and normals and for
// the hard cases (signed zeros, subnormals, coordinates at the near-zero region's edge and one ULP
// either side, huge and tiny scene scales, negative coordinates that the offset carries across zero).
// Without SSE2 the header is the scalar form itself and the comparison holds trivially.

#include "tessera/core/Ray.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace tessera {
namespace {

// The scalar form of Ray.hpp as of main 802cf69 (Wächter and Binder 2019, Listing 6-1, with tessera's
// constants and scene-relative near-zero region), but for one thing: that form adds the ULPs to the
// bits in int32 and does so before it selects a branch, so for -0 with a negative normal component,
// or the smallest negative subnormals with a positive one, it computes a signed overflow (undefined
// in C++, reported by UBSan) whose result the near-zero branch then discards. Here the add is done in
// uint32, whose wrap is defined and is what the scalar form's compiled add gives.
float referenceCoordinate(float coordinate, float normalComponent, float sceneScale) {
    const auto ulps = static_cast<std::int32_t>(rayoffset::intScale * normalComponent);
    const std::uint32_t offset = static_cast<std::uint32_t>(coordinate < 0.0f ? -ulps : ulps);
    const float byUlps = rayoffset::bitsToFloat(
        static_cast<std::int32_t>(static_cast<std::uint32_t>(rayoffset::floatBits(coordinate)) + offset));
    return std::fabs(coordinate) < rayoffset::originRegion * sceneScale
               ? coordinate + rayoffset::floatScale * sceneScale * normalComponent
               : byUlps;
}

glm::vec3 referenceOffset(const glm::vec3& point, const glm::vec3& normal, float sceneScale) {
    return {referenceCoordinate(point.x, normal.x, sceneScale), referenceCoordinate(point.y, normal.y, sceneScale),
            referenceCoordinate(point.z, normal.z, sceneScale)};
}

glm::vec3 referenceToward(const glm::vec3& point, const glm::vec3& geometricNormal, const glm::vec3& direction,
                          float sceneScale) {
    return referenceOffset(point, glm::dot(direction, geometricNormal) < 0.0f ? -geometricNormal : geometricNormal,
                           sceneScale);
}

std::array<std::uint32_t, 3> bitsOf(const glm::vec3& v) {
    const float values[3] = {v.x, v.y, v.z};
    std::array<std::uint32_t, 3> bits{};
    std::memcpy(bits.data(), values, sizeof values);
    return bits;
}

// Scene scales from tiny to huge. The smallest keeps originRegion * sceneScale at least 32 subnormal
// ULPs, below which the scalar form's integer add overflows (undefined in C++) for coordinates just
// outside the region; Scene::scale() of any scene tessera reads is far above it.
const std::vector<float> kScales{1.0f, 1e-4f, 1e4f, 1e-30f, 1e30f, std::numeric_limits<float>::min(), 3e38f};

// The coordinates that take each branch and its edges at one scene scale.
std::vector<float> hardCoordinates(float sceneScale) {
    const float region = rayoffset::originRegion * sceneScale;
    const float shift = rayoffset::floatScale * sceneScale;
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> base{0.0f,
                            std::numeric_limits<float>::denorm_min(),
                            std::numeric_limits<float>::min() / 4.0f,
                            std::numeric_limits<float>::min(),
                            region,
                            std::nextafter(region, 0.0f),
                            std::nextafter(region, inf),
                            0.5f * shift,
                            shift,
                            2.0f * shift,
                            1.0f,
                            1e5f,
                            std::numeric_limits<float>::max()};
    std::vector<float> coordinates;
    for (float c : base) {
        coordinates.push_back(c);
        coordinates.push_back(-c);
    }
    return coordinates;
}

// Normal components at the truncation's edges (intScale * n one ULP either side of an integer) and the
// signed zeros and subnormals; all within [-1, 1], as a unit normal's are.
std::vector<float> hardComponents() {
    const std::vector<float> base{0.0f,
                                  std::numeric_limits<float>::denorm_min(),
                                  std::numeric_limits<float>::min(),
                                  1.0f / 32.0f,
                                  std::nextafter(1.0f / 32.0f, 0.0f),
                                  std::nextafter(1.0f / 32.0f, 1.0f),
                                  0.5f,
                                  std::nextafter(1.0f, 0.0f),
                                  1.0f};
    std::vector<float> components;
    for (float n : base) {
        components.push_back(n);
        components.push_back(-n);
    }
    return components;
}

glm::vec3 randomUnit(std::mt19937& random) {
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    for (;;) {
        const glm::vec3 v(gauss(random), gauss(random), gauss(random));
        const float length = glm::length(v);
        if (length > 1e-3f) return v / length;
    }
}

// A magnitude spread over 10^-40 .. 10^38 (subnormals included), with either sign.
float randomCoordinate(std::mt19937& random) {
    std::uniform_real_distribution<float> exponent(-40.0f, 38.0f);
    std::bernoulli_distribution negative(0.5);
    const float magnitude = std::pow(10.0f, exponent(random));
    return negative(random) ? -magnitude : magnitude;
}

TEST(RayOffsetTest, HardCasesGiveTheScalarFormsBitsInEveryLane) {
    std::mt19937 random(21);
    const std::vector<float> components = hardComponents();
    int compared = 0;
    for (float sceneScale : kScales) {
        for (float c : hardCoordinates(sceneScale)) {
            for (float n : components) {
                for (int lane = 0; lane < 3; ++lane) {
                    glm::vec3 point(randomCoordinate(random), randomCoordinate(random), randomCoordinate(random));
                    glm::vec3 normal = randomUnit(random);
                    point[lane] = c;
                    normal[lane] = n;
                    ASSERT_EQ(bitsOf(offsetRayOrigin(point, normal, sceneScale)),
                              bitsOf(referenceOffset(point, normal, sceneScale)))
                        << "coordinate " << c << ", component " << n << ", lane " << lane << ", scale " << sceneScale;
                    ++compared;
                }
            }
        }
    }
    EXPECT_EQ(compared, 7 * 26 * 18 * 3);
}

TEST(RayOffsetTest, RandomPointsAndNormalsGiveTheScalarFormsBits) {
    std::mt19937 random(2019);
    std::uniform_int_distribution<std::size_t> pickScale(0, kScales.size() - 1);
    for (int k = 0; k < 200000; ++k) {
        const float sceneScale = kScales[pickScale(random)];
        const glm::vec3 point(randomCoordinate(random), randomCoordinate(random), randomCoordinate(random));
        const glm::vec3 normal = randomUnit(random);
        ASSERT_EQ(bitsOf(offsetRayOrigin(point, normal, sceneScale)), bitsOf(referenceOffset(point, normal, sceneScale)))
            << "draw " << k;
    }
}

// Points near zero in a unit scene, where the region's branch moves coordinates by a fraction of the
// scene and negative ones cross zero; and the side chosen by the direction, including directions
// perpendicular to the normal (dot product zero: not flipped).
TEST(RayOffsetTest, TowardGivesTheScalarFormsBitsOnBothSides) {
    std::mt19937 random(6);
    std::uniform_real_distribution<float> nearZero(-4.0f * rayoffset::floatScale, 4.0f * rayoffset::floatScale);
    for (int k = 0; k < 100000; ++k) {
        const glm::vec3 point = k % 2 == 0 ? glm::vec3(nearZero(random), nearZero(random), nearZero(random))
                                           : glm::vec3(randomCoordinate(random), randomCoordinate(random),
                                                       randomCoordinate(random));
        const glm::vec3 normal = randomUnit(random);
        const glm::vec3 direction = randomUnit(random);
        ASSERT_EQ(bitsOf(offsetRayOriginToward(point, normal, direction, 1.0f)),
                  bitsOf(referenceToward(point, normal, direction, 1.0f)))
            << "draw " << k;
    }
    const glm::vec3 point(-1e-7f, 0.0f, -0.0f);
    for (const glm::vec3& normal : {glm::vec3(0.0f, 0.0f, 1.0f), glm::vec3(0.0f, 0.0f, -1.0f)}) {
        const glm::vec3 perpendicular(1.0f, 0.0f, 0.0f);
        ASSERT_EQ(glm::dot(perpendicular, normal), 0.0f);
        EXPECT_EQ(bitsOf(offsetRayOriginToward(point, normal, perpendicular, 1.0f)),
                  bitsOf(referenceOffset(point, normal, 1.0f)));
        EXPECT_EQ(bitsOf(offsetRayOriginToward(point, normal, -normal, 1.0f)),
                  bitsOf(referenceOffset(point, -normal, 1.0f)));
    }
}

}  // namespace
}  // namespace tessera
