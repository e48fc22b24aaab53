// AreaLights: points drawn uniformly by area on triangles, emitters chosen by power, and the
// irradiance estimate against closed forms (a point under a rectangle's corner, a point facing a
// sphere, both at once).
#include "tessera/appearance/AreaLight.hpp"

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace {

using namespace tessera;

constexpr double pi = 3.14159265358979323846;

// Calls visit(u) at the centers of an n x n grid over [0, 1)^2: a deterministic stratified set.
void forGrid(int n, const std::function<void(const glm::vec2&)>& visit) {
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            visit(glm::vec2((static_cast<float>(i) + 0.5f) / static_cast<float>(n),
                            (static_cast<float>(j) + 0.5f) / static_cast<float>(n)));
        }
    }
}

// The mean over the grid of irradiance * cos(theta at x) for a surface at x with unit normal n:
// the estimate of E(x) that a renderer averages.
glm::dvec3 estimateIrradiance(const AreaLights& lights, const glm::vec3& x, const glm::vec3& n, int side) {
    glm::dvec3 sum(0.0);
    forGrid(side, [&](const glm::vec2& u) {
        AreaLightSample s;
        if (lights.sample(x, u, s)) {
            sum += glm::dvec3(s.irradiance) * static_cast<double>(std::max(0.0f, glm::dot(n, s.direction)));
        }
    });
    return sum / static_cast<double>(side * side);
}

// Irradiance from a Lambertian rectangle a x b of radiance le, parallel to the surface at height h
// with one corner straight above it: pi * le * F, with F the form factor of a differential area to
// a parallel rectangle over its corner (Howell, "A Catalog of Radiation Heat Transfer Configuration
// Factors", B-3).
double cornerRectangleIrradiance(double a, double b, double h, double le) {
    const double x = a / h;
    const double y = b / h;
    const double sx = std::sqrt(1.0 + x * x);
    const double sy = std::sqrt(1.0 + y * y);
    const double f = (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2.0 * pi);
    return pi * le * f;
}

// The rectangle [0, a] x [0, b] at height h over the origin, emitting down, as two triangles.
void addRectangle(AreaLights& lights, float a, float b, float h, const glm::vec3& le) {
    const glm::vec3 p0(0.0f, h, 0.0f);
    const glm::vec3 p1(a, h, 0.0f);
    const glm::vec3 p2(a, h, b);
    const glm::vec3 p3(0.0f, h, b);
    // (p1 - p0) x (p2 - p0) = (a, 0, 0) x (a, 0, b) points down (-y).
    lights.addTriangle(p0, p1, p2, le);
    lights.addTriangle(p0, p2, p3, le);
}

TEST(AreaLightTest, TrianglePointsAreUniformByArea) {
    AreaLights lights;
    const glm::vec3 p0(0.0f, 1.0f, 0.0f);
    const glm::vec3 p1(3.0f, 1.0f, 0.0f);
    const glm::vec3 p2(0.5f, 1.0f, 2.0f);
    lights.addTriangle(p0, p1, p2, glm::vec3(1.0f));  // (p1 - p0) x (p2 - p0) points down, toward x
    const glm::vec3 x(1.0f, 0.0f, 0.5f);
    // The four triangles of the midpoint subdivision have a quarter of the area each.
    const glm::vec3 m01 = 0.5f * (p0 + p1);
    const glm::vec3 m12 = 0.5f * (p1 + p2);
    const glm::vec3 m20 = 0.5f * (p2 + p0);
    const auto inside = [](const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
        // In the plane y = 1: the signs of the 2D edge functions in (x, z).
        const auto edge = [](const glm::vec3& from, const glm::vec3& to, const glm::vec3& q) {
            return (to.x - from.x) * (q.z - from.z) - (to.z - from.z) * (q.x - from.x);
        };
        const float e0 = edge(a, b, p);
        const float e1 = edge(b, c, p);
        const float e2 = edge(c, a, p);
        return (e0 >= 0.0f && e1 >= 0.0f && e2 >= 0.0f) || (e0 <= 0.0f && e1 <= 0.0f && e2 <= 0.0f);
    };
    int counts[4] = {0, 0, 0, 0};
    int outside = 0;
    glm::dvec3 mean(0.0);
    const int side = 64;
    forGrid(side, [&](const glm::vec2& u) {
        AreaLightSample s;
        ASSERT_TRUE(lights.sample(x, u, s));
        EXPECT_FLOAT_EQ(s.point.y, 1.0f);
        mean += glm::dvec3(s.point);
        if (inside(s.point, p0, m01, m20)) {
            ++counts[0];
        } else if (inside(s.point, m01, p1, m12)) {
            ++counts[1];
        } else if (inside(s.point, m20, m12, p2)) {
            ++counts[2];
        } else if (inside(s.point, m01, m12, m20)) {
            ++counts[3];
        } else {
            ++outside;
        }
    });
    EXPECT_EQ(outside, 0);
    const int total = side * side;
    for (const int count : counts) {
        EXPECT_NEAR(static_cast<double>(count) / total, 0.25, 0.01);
    }
    const glm::dvec3 centroid = glm::dvec3(p0 + p1 + p2) / 3.0;
    EXPECT_NEAR(glm::length(mean / static_cast<double>(total) - centroid), 0.0, 1e-3);
}

TEST(AreaLightTest, RectangleIrradianceMatchesTheCornerFormFactor) {
    for (const float h : {0.5f, 1.0f, 3.0f}) {
        SCOPED_TRACE("height " + std::to_string(h));
        AreaLights lights;
        addRectangle(lights, 1.0f, 2.0f, h, glm::vec3(1.0f, 2.0f, 4.0f));
        // Cell centers of a 256 x 256 grid: a quadrature whose error falls as 1/n^2 (about 1e-2 at
        // n = 64 for h = 0.5, where the integrand peaks at the corner over x).
        const glm::dvec3 e = estimateIrradiance(lights, glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f), 256);
        const double expected = cornerRectangleIrradiance(1.0, 2.0, h, 1.0);
        EXPECT_NEAR(e.x / expected, 1.0, 2e-3);
        EXPECT_NEAR(e.y / expected, 2.0, 4e-3);
        EXPECT_NEAR(e.z / expected, 4.0, 8e-3);
    }
}

// A sphere of radius R whose center is at distance d along the normal gives E = pi * Le * (R/d)^2.
TEST(AreaLightTest, SphereIrradianceIsPiLeTimesRadiusOverDistanceSquared) {
    for (const float d : {1.5f, 4.0f, 1000.0f}) {
        SCOPED_TRACE("distance " + std::to_string(d));
        AreaLights lights;
        const float radius = 1.0f;
        lights.addSphere(glm::vec3(0.0f, d, 0.0f), radius, glm::vec3(3.0f));
        const glm::dvec3 e = estimateIrradiance(lights, glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f), 32);
        const double expected = pi * 3.0 * (radius / d) * (radius / d);
        EXPECT_NEAR(e.x / expected, 1.0, 1e-3);
    }
}

TEST(AreaLightTest, SpherePointsLieOnTheNearSideFacingThePoint) {
    AreaLights lights;
    const glm::vec3 center(0.0f, 2.0f, 0.0f);
    lights.addSphere(center, 0.5f, glm::vec3(1.0f));
    const glm::vec3 x(0.3f, -1.0f, 0.2f);
    forGrid(16, [&](const glm::vec2& u) {
        AreaLightSample s;
        ASSERT_TRUE(lights.sample(x, u, s));
        EXPECT_NEAR(glm::length(s.point - center), 0.5f, 1e-5f);
        EXPECT_GE(-glm::dot(s.normal, s.direction), 0.0f);  // the sphere faces x there
        EXPECT_NEAR(glm::length(x + s.distance * s.direction - s.point), 0.0f, 1e-5f);
    });
}

TEST(AreaLightTest, TwoEmittersTogetherGiveTheSumOfTheirIrradiance) {
    AreaLights lights;
    addRectangle(lights, 1.0f, 1.0f, 1.0f, glm::vec3(2.0f));
    lights.addSphere(glm::vec3(0.0f, 3.0f, 0.0f), 0.5f, glm::vec3(1.0f));
    // Powers 2 and pi: the rectangle gets 39% of the grid's columns.
    const glm::dvec3 e = estimateIrradiance(lights, glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f), 512);
    const double expected = cornerRectangleIrradiance(1.0, 1.0, 1.0, 2.0) + pi * 1.0 * (0.5 / 3.0) * (0.5 / 3.0);
    EXPECT_NEAR(e.x / expected, 1.0, 5e-3);
    EXPECT_EQ(lights.triangleCount(), 2u);
    EXPECT_EQ(lights.sphereCount(), 1u);
}

TEST(AreaLightTest, EmittersAreChosenInProportionToTheirPower) {
    AreaLights lights;
    // Two triangles of one area, far apart, one three times as bright.
    lights.addTriangle(glm::vec3(0, 1, 0), glm::vec3(1, 1, 0), glm::vec3(1, 1, 1), glm::vec3(1.0f));
    lights.addTriangle(glm::vec3(10, 1, 0), glm::vec3(11, 1, 0), glm::vec3(11, 1, 1), glm::vec3(3.0f));  // both emit down
    int bright = 0;
    const int side = 32;
    forGrid(side, [&](const glm::vec2& u) {
        AreaLightSample s;
        ASSERT_TRUE(lights.sample(glm::vec3(5.0f, 0.0f, 0.5f), u, s));
        bright += s.point.x > 5.0f ? 1 : 0;
    });
    EXPECT_NEAR(static_cast<double>(bright) / (side * side), 0.75, 1.0 / side);
}

TEST(AreaLightTest, NoLightReachesThePointBehindATriangleOrInsideASphere) {
    AreaLights down;
    addRectangle(down, 1.0f, 1.0f, 1.0f, glm::vec3(1.0f));
    AreaLights sphere;
    sphere.addSphere(glm::vec3(0.0f), 2.0f, glm::vec3(1.0f));
    forGrid(8, [&](const glm::vec2& u) {
        AreaLightSample s;
        EXPECT_FALSE(down.sample(glm::vec3(0.5f, 2.0f, 0.5f), u, s));  // above a light that emits down
        EXPECT_FALSE(sphere.sample(glm::vec3(0.5f, 0.0f, 0.0f), u, s));
    });
}

TEST(AreaLightTest, EmittersWithoutAreaOrRadianceAreLeftOut) {
    AreaLights lights;
    lights.addTriangle(glm::vec3(0.0f), glm::vec3(1.0f), glm::vec3(2.0f), glm::vec3(1.0f));  // collinear
    lights.addTriangle(glm::vec3(0, 1, 0), glm::vec3(1, 1, 1), glm::vec3(1, 1, 0), glm::vec3(0.0f));
    lights.addSphere(glm::vec3(0.0f), 1.0f, glm::vec3(0.0f));
    EXPECT_TRUE(lights.empty());
    AreaLightSample s;
    EXPECT_FALSE(lights.sample(glm::vec3(0.0f), glm::vec2(0.5f), s));
}

}  // namespace
