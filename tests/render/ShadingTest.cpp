// Reflection, refraction, Fresnel reflectance, textures, material albedo and the ray-origin offset.

#include "tessera/appearance/Material.hpp"
#include "tessera/appearance/Texture.hpp"
#include "tessera/core/Ray.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

using namespace tessera;

namespace {

constexpr double pi = 3.14159265358979323846;

// Directions are unit vectors; float rounding of a unit vector is ~6e-8 per component, and each
// function below does a few dot products and a square root: 1e-6 is about 16 ULPs of 1.
constexpr float tol = 1e-6f;

void expectVecNear(const glm::vec3& actual, const glm::vec3& expected, float tolerance) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

// A unit direction arriving at the surface z = 0 (normal +z) from above at `theta` from the normal,
// travelling in the xz plane toward +x.
glm::vec3 incidentAt(double theta) {
    return {static_cast<float>(std::sin(theta)), 0.0f, static_cast<float>(-std::cos(theta))};
}

// Angle between a direction and the axis -normal (for refracted rays) in radians.
double angleFromAxis(const glm::vec3& direction, const glm::vec3& axis) {
    return std::acos(std::clamp(static_cast<double>(glm::dot(glm::normalize(direction), axis)), -1.0, 1.0));
}

// Exact unpolarized Fresnel reflectance in double: n1 sin(ti) = n2 sin(tt),
// rs = (n1 cos ti - n2 cos tt) / (n1 cos ti + n2 cos tt), rp = (n2 cos ti - n1 cos tt) / (...).
double fresnelReference(double cosI, double n1, double n2) {
    const double sinT = n1 / n2 * std::sqrt(std::max(0.0, 1.0 - cosI * cosI));
    if (sinT >= 1.0) {
        return 1.0;
    }
    const double cosT = std::sqrt(1.0 - sinT * sinT);
    const double rs = (n1 * cosI - n2 * cosT) / (n1 * cosI + n2 * cosT);
    const double rp = (n2 * cosI - n1 * cosT) / (n2 * cosI + n1 * cosT);
    return 0.5 * (rs * rs + rp * rp);
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// reflect
// ------------------------------------------------------------------------------------------------

TEST(ShadingReflect, MirrorsAboutTheNormal) {
    const glm::vec3 n{0, 1, 0};
    // (1, -1, 0) / sqrt 2 arriving on a floor leaves as (1, 1, 0) / sqrt 2.
    const glm::vec3 in = glm::normalize(glm::vec3{1, -1, 0});
    expectVecNear(reflect(in, n), glm::normalize(glm::vec3{1, 1, 0}), tol);
    // Head-on comes straight back.
    expectVecNear(reflect({0, -1, 0}, n), {0, 1, 0}, 0.0f);
    // A direction in the surface is unchanged.
    expectVecNear(reflect({1, 0, 0}, n), {1, 0, 0}, 0.0f);
}

TEST(ShadingReflect, PreservesLengthAndAngleAndIsAnInvolution) {
    std::mt19937 rng(1);
    std::normal_distribution<float> gaussian(0.0f, 1.0f);
    for (int i = 0; i < 200; ++i) {
        const glm::vec3 n = glm::normalize(glm::vec3{gaussian(rng), gaussian(rng), gaussian(rng)});
        const glm::vec3 d = glm::normalize(glm::vec3{gaussian(rng), gaussian(rng), gaussian(rng)});
        const glm::vec3 r = reflect(d, n);
        EXPECT_NEAR(glm::length(r), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(r, n), -glm::dot(d, n), 1e-5f);  // equal angles, opposite side
        // The tangential part is kept.
        expectVecNear(r - glm::dot(r, n) * n, d - glm::dot(d, n) * n, 1e-5f);
        expectVecNear(reflect(r, n), d, 1e-5f);
    }
}

// ------------------------------------------------------------------------------------------------
// refract
// ------------------------------------------------------------------------------------------------

TEST(ShadingRefract, NormalIncidencePassesStraightThrough) {
    glm::vec3 out;
    ASSERT_TRUE(refract({0, 0, -1}, {0, 0, 1}, 1.0f / 1.5f, out));
    expectVecNear(out, {0, 0, -1}, tol);
    ASSERT_TRUE(refract({0, 0, -1}, {0, 0, 1}, 1.5f, out));
    expectVecNear(out, {0, 0, -1}, tol);
}

TEST(ShadingRefract, EnteringGlassObeysSnellAndBendsTowardNormal) {
    const glm::vec3 n{0, 0, 1};
    const float eta = 1.0f / 1.5f;
    for (double degrees : {5.0, 20.0, 30.0, 45.0, 60.0, 80.0, 89.0}) {
        SCOPED_TRACE(degrees);
        const double thetaI = degrees * pi / 180.0;
        const glm::vec3 in = incidentAt(thetaI);
        glm::vec3 out;
        ASSERT_TRUE(refract(in, n, eta, out));  // going into a denser medium never reflects totally
        EXPECT_NEAR(glm::length(out), 1.0f, tol);
        const double thetaT = angleFromAxis(out, -n);
        // Snell: sin(theta_t) / sin(theta_i) = n1 / n2 = 1 / 1.5.
        EXPECT_NEAR(std::sin(thetaT) / std::sin(thetaI), 1.0 / 1.5, 1e-5);
        EXPECT_LT(thetaT, thetaI);  // toward the normal
        EXPECT_LT(out.z, 0.0f);     // through the surface
        EXPECT_GT(out.x, 0.0f);     // keeps going the same way along the surface
        EXPECT_NEAR(out.y, 0.0f, tol);  // stays in the plane of incidence
    }
    // 30 degrees: sin(theta_t) = 0.5 / 1.5 = 1/3, theta_t = 19.4712 degrees.
    glm::vec3 out;
    ASSERT_TRUE(refract(incidentAt(pi / 6.0), n, eta, out));
    expectVecNear(out, {1.0f / 3.0f, 0.0f, -std::sqrt(8.0f) / 3.0f}, tol);
}

TEST(ShadingRefract, LeavingGlassBendsAwayFromNormal) {
    // Inside glass, the shading normal faces the incoming ray (dot < 0), eta = 1.5 / 1.
    const glm::vec3 n{0, 0, 1};
    for (double degrees : {5.0, 20.0, 30.0, 40.0, 41.5}) {
        SCOPED_TRACE(degrees);
        const double thetaI = degrees * pi / 180.0;
        glm::vec3 out;
        ASSERT_TRUE(refract(incidentAt(thetaI), n, 1.5f, out));
        const double thetaT = angleFromAxis(out, -n);
        EXPECT_NEAR(std::sin(thetaT) / std::sin(thetaI), 1.5, 1e-4);
        EXPECT_GT(thetaT, thetaI);  // away from the normal
        EXPECT_NEAR(glm::length(out), 1.0f, tol);
    }
}

TEST(ShadingRefract, RefractionIsReversible) {
    // Refracting the transmitted ray back through the surface (from the other side) restores the
    // original direction: Snell's law is symmetric.
    const glm::vec3 n{0, 0, 1};
    for (double degrees : {10.0, 35.0, 70.0}) {
        const glm::vec3 in = incidentAt(degrees * pi / 180.0);
        glm::vec3 out;
        ASSERT_TRUE(refract(in, n, 1.0f / 1.5f, out));
        glm::vec3 back;
        ASSERT_TRUE(refract(-out, -n, 1.5f, back));
        expectVecNear(back, -in, 1e-5f);
    }
}

TEST(ShadingRefract, TotalInternalReflectionBeyondCriticalAngle) {
    const glm::vec3 n{0, 0, 1};
    // Critical angle from glass to air: asin(1 / 1.5) = 41.8103 degrees. 1e-3 rad either side moves
    // eta^2 sin^2 by about 2e-3, far beyond float rounding (1e-7).
    const double critical = std::asin(1.0 / 1.5);
    glm::vec3 out{7.0f};
    EXPECT_TRUE(refract(incidentAt(critical - 1e-3), n, 1.5f, out));
    // Just below the critical angle the transmitted ray skims the surface (theta_t near 90 degrees).
    EXPECT_GT(angleFromAxis(out, -n), 80.0 * pi / 180.0);
    EXPECT_FALSE(refract(incidentAt(critical + 1e-3), n, 1.5f, out));
    EXPECT_FALSE(refract(incidentAt(60.0 * pi / 180.0), n, 1.5f, out));
    EXPECT_FALSE(refract(incidentAt(89.0 * pi / 180.0), n, 1.5f, out));
    // Diamond (n = 2.4): critical angle asin(1 / 2.4) = 24.62 degrees.
    EXPECT_TRUE(refract(incidentAt(24.0 * pi / 180.0), n, 2.4f, out));
    EXPECT_FALSE(refract(incidentAt(25.5 * pi / 180.0), n, 2.4f, out));
}

// ------------------------------------------------------------------------------------------------
// fresnelDielectric
// ------------------------------------------------------------------------------------------------

TEST(ShadingFresnel, NormalIncidenceIsSquaredIndexContrast) {
    // ((n1 - n2) / (n1 + n2))^2 = (0.5 / 2.5)^2 = 0.04 for air to glass, the same from glass to air.
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f / 1.5f), 0.04f, 1e-6f);
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.5f), 0.04f, 1e-6f);
    // Diamond: (1.4 / 3.4)^2 = 0.169550.
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f / 2.4f), 0.1695502f, 1e-6f);
    // Matched indices reflect nothing.
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f), 0.0f, 1e-7f);
    EXPECT_NEAR(fresnelDielectric(0.5f, 1.0f), 0.0f, 1e-6f);
}

TEST(ShadingFresnel, IsOneUnderTotalInternalReflection) {
    const double critical = std::asin(1.0 / 1.5);
    EXPECT_EQ(fresnelDielectric(static_cast<float>(std::cos(critical + 1e-3)), 1.5f), 1.0f);
    EXPECT_EQ(fresnelDielectric(static_cast<float>(std::cos(1.2)), 1.5f), 1.0f);
    EXPECT_EQ(fresnelDielectric(0.0f, 1.5f), 1.0f);
    EXPECT_LT(fresnelDielectric(static_cast<float>(std::cos(critical - 1e-2)), 1.5f), 1.0f);
}

TEST(ShadingFresnel, TendsToOneAtGrazingIncidence) {
    // At cos = 0 both rs and rp are -1 exactly.
    EXPECT_NEAR(fresnelDielectric(0.0f, 1.0f / 1.5f), 1.0f, 1e-6f);
    // Monotone increase toward grazing (above Brewster's angle), approaching 1.
    float previous = fresnelDielectric(std::cos(1.0f), 1.0f / 1.5f);
    for (float cosI : {0.3f, 0.1f, 0.03f, 0.01f, 0.001f}) {
        const float f = fresnelDielectric(cosI, 1.0f / 1.5f);
        EXPECT_GT(f, previous) << cosI;
        previous = f;
    }
    EXPECT_GT(previous, 0.99f);
}

TEST(ShadingFresnel, MatchesExactFormulaAndBrewsterAngle) {
    for (int i = 0; i <= 100; ++i) {
        const double cosI = i / 100.0;
        EXPECT_NEAR(fresnelDielectric(static_cast<float>(cosI), 1.0f / 1.5f), fresnelReference(cosI, 1.0, 1.5), 1e-5)
            << cosI;
        EXPECT_NEAR(fresnelDielectric(static_cast<float>(cosI), 1.5f), fresnelReference(cosI, 1.5, 1.0), 1e-5)
            << cosI;
    }
    // Brewster's angle atan(1.5) = 56.31 degrees: rp = 0, so F = rs^2 / 2 with
    // rs = (cos ti - 1.5 cos tt) / (cos ti + 1.5 cos tt), cos ti = 0.5547, cos tt = 0.83205:
    // rs = -0.384615, F = 0.0739645.
    const float cosBrewster = static_cast<float>(std::cos(std::atan(1.5)));
    EXPECT_NEAR(fresnelDielectric(cosBrewster, 1.0f / 1.5f), 0.0739645f, 1e-5f);
}

TEST(ShadingFresnel, ReciprocalAcrossTheInterface) {
    // Stokes reciprocity: the reflectance for light entering at theta_i equals that for light leaving
    // at the refracted angle theta_t.
    for (double degrees = 0.0; degrees < 89.0; degrees += 7.0) {
        const double thetaI = degrees * pi / 180.0;
        const double thetaT = std::asin(std::sin(thetaI) / 1.5);
        EXPECT_NEAR(fresnelDielectric(static_cast<float>(std::cos(thetaI)), 1.0f / 1.5f),
                    fresnelDielectric(static_cast<float>(std::cos(thetaT)), 1.5f), 1e-5f)
            << degrees;
    }
}

TEST(ShadingFresnel, StaysInUnitIntervalAndFiniteOverAngleSweep) {
    for (float eta : {1.0f / 1.5f, 1.5f, 1.0f / 2.4f, 1.0f}) {
        for (int i = 0; i <= 1000; ++i) {
            const float cosI = static_cast<float>(i) / 1000.0f;
            const float f = fresnelDielectric(cosI, eta);
            ASSERT_TRUE(std::isfinite(f)) << "eta " << eta << " cos " << cosI;
            EXPECT_GE(f, 0.0f) << "eta " << eta << " cos " << cosI;
            EXPECT_LE(f, 1.0f) << "eta " << eta << " cos " << cosI;
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Textures and materials
// ------------------------------------------------------------------------------------------------

namespace {
const glm::vec3 kEven{1.0f, 1.0f, 1.0f};
const glm::vec3 kOdd{0.0f, 0.0f, 0.0f};

bool isEven(const CheckerboardTexture& texture, float u, float v) {
    return texture.evaluate({u, v}) == kEven;
}
}  // namespace

TEST(ShadingCheckerboard, SquaresAlternateAcrossZeroWithoutMirroring) {
    const CheckerboardTexture texture(1.0f, kEven, kOdd);
    // Square indices floor(u) + floor(v): at v = 0.5 (floor 0), u = -2.5 .. 2.5 gives
    // -3, -2, -1, 0, 1, 2: odd, even, odd, even, odd, even. A mirrored version (abs of a truncated
    // modulus) would repeat a color on both sides of u = 0.
    const float us[] = {-2.5f, -1.5f, -0.5f, 0.5f, 1.5f, 2.5f};
    const bool expected[] = {false, true, false, true, false, true};
    for (int i = 0; i < 6; ++i) {
        EXPECT_EQ(isEven(texture, us[i], 0.5f), expected[i]) << "u = " << us[i];
        EXPECT_EQ(isEven(texture, 0.5f, us[i]), expected[i]) << "v = " << us[i];
    }
    // Just either side of zero: squares -1 and 0.
    EXPECT_NE(isEven(texture, -1e-4f, 0.5f), isEven(texture, 1e-4f, 0.5f));
    // Both negative: floor(-0.5) + floor(-0.5) = -2, even.
    EXPECT_TRUE(isEven(texture, -0.5f, -0.5f));
    EXPECT_FALSE(isEven(texture, -1.5f, -0.5f));
}

TEST(ShadingCheckerboard, ExactIntegersBelongToTheSquareTheyStart) {
    const CheckerboardTexture texture(1.0f, kEven, kOdd);
    // floor(1) = 1: u = 1 starts square 1 (odd); floor(-1) = -1 (odd); 0 starts square 0 (even).
    EXPECT_TRUE(isEven(texture, 0.0f, 0.0f));
    EXPECT_FALSE(isEven(texture, 1.0f, 0.0f));
    EXPECT_FALSE(isEven(texture, -1.0f, 0.0f));
    EXPECT_TRUE(isEven(texture, 2.0f, 0.0f));
    EXPECT_TRUE(isEven(texture, -2.0f, 0.0f));
    EXPECT_TRUE(isEven(texture, 1.0f, 1.0f));
    EXPECT_TRUE(isEven(texture, -1.0f, -1.0f));
    EXPECT_TRUE(isEven(texture, -0.0f, 0.0f));  // -0 is square 0
}

TEST(ShadingCheckerboard, LargeCoordinatesKeepTheirParity) {
    const CheckerboardTexture texture(1.0f, kEven, kOdd);
    // 1e6 + 0.5 is exact in float (ULP 0.0625 there): square 1000000, even; one more is odd.
    EXPECT_TRUE(isEven(texture, 1e6f + 0.5f, 0.5f));
    EXPECT_FALSE(isEven(texture, 1e6f + 1.5f, 0.5f));
    EXPECT_FALSE(isEven(texture, -1e6f - 0.5f, 0.5f));  // square -1000001, odd
    // Scale 2 doubles the square count: 2 * (1e6 + 0.5) = 2000001, odd.
    const CheckerboardTexture fine(2.0f, kEven, kOdd);
    EXPECT_FALSE(isEven(fine, 1e6f + 0.5f, 0.0f));
}

TEST(ShadingCheckerboard, ScaleIsSquaresPerUnit) {
    const CheckerboardTexture texture(4.0f, kEven, kOdd);
    // floor(4 * 0.3) + floor(4 * 0.1) = 1 + 0 = 1: odd; floor(4 * 0.3) + floor(4 * 0.3) = 2: even.
    EXPECT_FALSE(isEven(texture, 0.3f, 0.1f));
    EXPECT_TRUE(isEven(texture, 0.3f, 0.3f));
    // A quarter-unit step always changes the color.
    for (float u = -2.0f + 0.125f; u < 2.0f; u += 0.25f) {
        EXPECT_NE(isEven(texture, u, 0.125f), isEven(texture, u + 0.25f, 0.125f)) << u;
    }
}

TEST(ShadingCheckerboard, ReturnsExactlyTheTwoColors) {
    const glm::vec3 a{0.2f, 0.4f, 0.6f};
    const glm::vec3 b{0.9f, 0.1f, 0.3f};
    const CheckerboardTexture texture(1.0f, a, b);
    EXPECT_EQ(texture.evaluate({0.5f, 0.5f}), a);
    EXPECT_EQ(texture.evaluate({1.5f, 0.5f}), b);
}

TEST(ShadingMaterial, AlbedoUsesTextureWhenSetAndDiffuseOtherwise) {
    Material material;
    material.diffuse = {0.1f, 0.2f, 0.3f};
    EXPECT_EQ(material.albedo({0.5f, 0.5f}), glm::vec3(0.1f, 0.2f, 0.3f));
    material.texture = std::make_shared<ConstantTexture>(glm::vec3{0.7f, 0.8f, 0.9f});
    EXPECT_EQ(material.albedo({0.5f, 0.5f}), glm::vec3(0.7f, 0.8f, 0.9f));
    material.texture = std::make_shared<CheckerboardTexture>(1.0f, kEven, kOdd);
    EXPECT_EQ(material.albedo({0.5f, 0.5f}), kEven);
    EXPECT_EQ(material.albedo({1.5f, 0.5f}), kOdd);
    material.texture.reset();
    EXPECT_EQ(material.albedo({1.5f, 0.5f}), glm::vec3(0.1f, 0.2f, 0.3f));
}

// ------------------------------------------------------------------------------------------------
// offsetRayOrigin
// ------------------------------------------------------------------------------------------------

namespace {

std::vector<glm::vec3> testNormals() {
    std::vector<glm::vec3> normals = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    std::mt19937 rng(2024);
    std::normal_distribution<float> gaussian(0.0f, 1.0f);
    for (int i = 0; i < 20; ++i) {
        normals.push_back(glm::normalize(glm::vec3{gaussian(rng), gaussian(rng), gaussian(rng)}));
    }
    normals.push_back(glm::normalize(glm::vec3{1, 1, 1}));
    normals.push_back(glm::normalize(glm::vec3{-1, 0.001f, 0}));  // a nearly axis-aligned one
    return normals;
}

std::vector<glm::vec3> testPoints(float magnitude) {
    std::vector<glm::vec3> points = {glm::vec3(magnitude), glm::vec3(-magnitude),
                                     {magnitude, -magnitude, 0.5f * magnitude},
                                     {magnitude, 0.0f, 0.0f}};
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    for (int i = 0; i < 10; ++i) {
        points.push_back(magnitude * glm::vec3{unit(rng), unit(rng), unit(rng)});
    }
    return points;
}

// Signed distance of `q` from the plane through `p` with normal `n`, in double so the test itself
// does not round the (tiny) offset away.
double sideOf(const glm::vec3& q, const glm::vec3& p, const glm::vec3& n) {
    return (static_cast<double>(q.x) - p.x) * n.x + (static_cast<double>(q.y) - p.y) * n.y +
           (static_cast<double>(q.z) - p.z) * n.z;
}

}  // namespace

TEST(ShadingOffsetRayOrigin, MovesStrictlyToTheNormalSideByATinyAmount) {
    for (float magnitude : {1e-6f, 1.0f, 1e4f, 1e7f}) {
        for (const glm::vec3& p : testPoints(magnitude)) {
            for (const glm::vec3& n : testNormals()) {
                const glm::vec3 q = offsetRayOrigin(p, n);
                const double side = sideOf(q, p, n);
                EXPECT_GT(side, 0.0) << "magnitude " << magnitude << " point " << p.x << "," << p.y << "," << p.z
                                     << " normal " << n.x << "," << n.y << "," << n.z;
                // Tiny relative to the point, or (near the origin, where Wächter and Binder move by a
                // fixed 1/65536 instead) relative to their 1/32 origin region: 256 ULPs is 3e-5
                // relative and 1/65536 is 5e-4 of 1/32, both under 1e-3.
                const double scale = std::max(static_cast<double>(glm::length(p)), 1.0 / 32.0);
                const double moved = glm::length(glm::dvec3(q) - glm::dvec3(p));
                EXPECT_LT(moved, 1e-3 * scale) << "magnitude " << magnitude;
                EXPECT_GT(moved, 0.0);
            }
        }
    }
}

TEST(ShadingOffsetRayOrigin, ClearsTheRoundingErrorOfAComputedHitPoint) {
    // At magnitude 1e4 a float has ULP 2^-10 ~ 1e-3; a point computed with a few ULPs of error must
    // still end up on the normal side after the offset (the offset is 256 * normal ULPs per axis).
    const glm::vec3 p{1e4f, -3e3f, 7e3f};
    const glm::vec3 n = glm::normalize(glm::vec3{0.3f, 0.8f, -0.5f});
    for (int ulps = -8; ulps <= 8; ++ulps) {
        glm::vec3 noisy = p;
        noisy.y = std::nextafter(noisy.y, ulps < 0 ? -1e9f : 1e9f);
        for (int k = 1; k < std::abs(ulps); ++k) {
            noisy.y = std::nextafter(noisy.y, ulps < 0 ? -1e9f : 1e9f);
        }
        EXPECT_GT(sideOf(offsetRayOrigin(noisy, n), p, n), 0.0) << ulps;
    }
}

TEST(ShadingOffsetRayOrigin, TowardPicksTheSideOfTheDirection) {
    const glm::vec3 p{1.0f, 2.0f, 3.0f};
    const glm::vec3 n{0, 0, 1};
    // Leaving along +z-ish: offset to the +z side; along -z-ish (a transmitted ray): the -z side.
    const glm::vec3 up = offsetRayOriginToward(p, n, glm::normalize(glm::vec3{0.3f, 0, 1}));
    const glm::vec3 down = offsetRayOriginToward(p, n, glm::normalize(glm::vec3{0.3f, 0, -1}));
    EXPECT_GT(up.z, p.z);
    EXPECT_LT(down.z, p.z);
    EXPECT_EQ(up, offsetRayOrigin(p, n));
    EXPECT_EQ(down, offsetRayOrigin(p, -n));
    // The sign of the given normal does not matter, only the direction.
    EXPECT_EQ(offsetRayOriginToward(p, -n, glm::vec3{0, 0, 1}), up);
    // In-plane x and y are untouched for an axis normal.
    EXPECT_EQ(up.x, p.x);
    EXPECT_EQ(up.y, p.y);
}

TEST(ShadingOffsetRayOrigin, TowardWorksForRandomConfigurations) {
    std::mt19937 rng(3);
    std::normal_distribution<float> gaussian(0.0f, 1.0f);
    for (int i = 0; i < 500; ++i) {
        const glm::vec3 p = 10.0f * glm::vec3{gaussian(rng), gaussian(rng), gaussian(rng)};
        const glm::vec3 n = glm::normalize(glm::vec3{gaussian(rng), gaussian(rng), gaussian(rng)});
        const glm::vec3 d = glm::normalize(glm::vec3{gaussian(rng), gaussian(rng), gaussian(rng)});
        const glm::vec3 q = offsetRayOriginToward(p, n, d);
        const double side = sideOf(q, p, n);
        if (glm::dot(d, n) < 0.0f) {
            EXPECT_LT(side, 0.0);
        } else {
            EXPECT_GT(side, 0.0);
        }
    }
}
