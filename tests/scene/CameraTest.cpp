// The pinhole camera's documented convention (Camera.hpp):
//   direction = normalize((2 sx / W - 1) a h right + (1 - 2 sy / H) h up + forward),
// a = W / H, h = tan(fov / 2), right = normalize(forward x up), up = right x forward.

#include "tessera/scene/Camera.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

using namespace tessera;

namespace {

constexpr double pi = 3.14159265358979323846;

// Camera directions are unit vectors built from a handful of float operations (a tangent, a
// normalization, three scaled sums): 1e-6 is about 16 ULPs of 1.
constexpr float tol = 1e-6f;

void expectVecNear(const glm::vec3& actual, const glm::vec3& expected, float tolerance) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

double angleBetween(const glm::vec3& a, const glm::vec3& b) {
    const glm::dvec3 da = glm::normalize(glm::dvec3(a));
    const glm::dvec3 db = glm::normalize(glm::dvec3(b));
    // atan2 of |cross| and dot keeps precision for small angles, unlike acos.
    return std::atan2(glm::length(glm::cross(da, db)), glm::dot(da, db));
}

CameraSettings settings(const glm::vec3& eye, const glm::vec3& lookAt, const glm::vec3& up, float fov) {
    CameraSettings s;
    s.eye = eye;
    s.lookAt = lookAt;
    s.up = up;
    s.fovDegrees = fov;
    return s;
}

}  // namespace

TEST(Camera, BasisOfTheDefaultViewIsRightUpBack) {
    // Looking from (0, 0, 5) at the origin with up +y: forward (0, 0, -1), right = forward x up =
    // (0, 0, -1) x (0, 1, 0) = (1, 0, 0), up = right x forward = (0, 1, 0).
    const Camera camera(CameraSettings{}, 64, 48);
    expectVecNear(camera.forward(), {0, 0, -1}, tol);
    expectVecNear(camera.right(), {1, 0, 0}, tol);
    expectVecNear(camera.up(), {0, 1, 0}, tol);
}

TEST(Camera, BasisIsRightHandedForOtherViews) {
    // Looking along +x with up +y: right = (1, 0, 0) x (0, 1, 0) = (0, 0, 1).
    const Camera camera(settings({0, 0, 0}, {10, 0, 0}, {0, 1, 0}, 60.0f), 10, 10);
    expectVecNear(camera.forward(), {1, 0, 0}, tol);
    expectVecNear(camera.right(), {0, 0, 1}, tol);
    expectVecNear(camera.up(), {0, 1, 0}, tol);
    // Looking straight down -y with up -z (a top view with -z at the top of the image):
    // right = (0, -1, 0) x (0, 0, -1) = (1, 0, 0).
    const Camera top(settings({0, 5, 0}, {0, 0, 0}, {0, 0, -1}, 60.0f), 10, 10);
    expectVecNear(top.right(), {1, 0, 0}, tol);
    expectVecNear(top.up(), {0, 0, -1}, tol);
}

TEST(Camera, CenterSamplePointsAlongForwardFromTheEye) {
    const glm::vec3 eye{1.0f, 2.0f, 3.0f};
    const glm::vec3 lookAt{4.0f, -2.0f, 7.0f};
    const std::pair<int, int> sizes[] = {{640, 480}, {101, 37}, {1, 1}, {3, 1000}};
    for (const auto& [w, h] : sizes) {
        const Camera camera(settings(eye, lookAt, {0, 1, 0}, 50.0f), w, h);
        const Ray ray = camera.generateRay(static_cast<float>(w) / 2.0f, static_cast<float>(h) / 2.0f);
        EXPECT_EQ(ray.origin, eye);
        expectVecNear(ray.direction, glm::normalize(lookAt - eye), tol);
        expectVecNear(camera.forward(), glm::normalize(lookAt - eye), tol);
    }
}

TEST(Camera, TopLeftCornerMatchesTheFormula) {
    // W = 200, H = 100, fov 90: a = 2, h = tan(45) = 1. Sample (0, 0) is the image's top-left corner:
    // normalize(-a h right + h up + forward) = normalize(-2, 1, -1) = (-2, 1, -1) / sqrt 6.
    const Camera camera(settings({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 90.0f), 200, 100);
    const float s6 = std::sqrt(6.0f);
    expectVecNear(camera.generateRay(0.0f, 0.0f).direction, glm::vec3(-2, 1, -1) / s6, tol);
    // The other corners: top-right (W, 0), bottom-left (0, H), bottom-right (W, H).
    expectVecNear(camera.generateRay(200.0f, 0.0f).direction, glm::vec3(2, 1, -1) / s6, tol);
    expectVecNear(camera.generateRay(0.0f, 100.0f).direction, glm::vec3(-2, -1, -1) / s6, tol);
    expectVecNear(camera.generateRay(200.0f, 100.0f).direction, glm::vec3(2, -1, -1) / s6, tol);
}

TEST(Camera, TopLeftCornerMatchesTheFormulaForAGeneralView) {
    const CameraSettings s = settings({-3, 1, 2}, {2, 0, -1}, {0.1f, 1.0f, 0.2f}, 37.0f);
    const int w = 320;
    const int h = 180;
    const Camera camera(s, w, h);
    const float a = static_cast<float>(w) / static_cast<float>(h);
    const float halfHeight = std::tan(static_cast<float>(37.0 * pi / 360.0));
    const glm::vec3 expected =
        glm::normalize(-a * halfHeight * camera.right() + halfHeight * camera.up() + camera.forward());
    expectVecNear(camera.generateRay(0.0f, 0.0f).direction, expected, tol);
}

TEST(Camera, XGrowsToTheRightAndYDownward) {
    const Camera camera(settings({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 60.0f), 100, 80);
    float previousRight = -2.0f;
    for (int x = 0; x <= 100; x += 10) {
        const glm::vec3 d = camera.generateRay(static_cast<float>(x), 40.0f).direction;
        const float alongRight = glm::dot(d, camera.right());
        EXPECT_GT(alongRight, previousRight) << x;
        EXPECT_NEAR(glm::dot(d, camera.up()), 0.0f, tol) << x;  // the middle row is level
        previousRight = alongRight;
    }
    float previousUp = 2.0f;
    for (int y = 0; y <= 80; y += 10) {
        const glm::vec3 d = camera.generateRay(50.0f, static_cast<float>(y)).direction;
        const float alongUp = glm::dot(d, camera.up());
        EXPECT_LT(alongUp, previousUp) << y;
        EXPECT_NEAR(glm::dot(d, camera.right()), 0.0f, tol) << y;
        previousUp = alongUp;
    }
    // The top row looks up, the left column looks left.
    EXPECT_GT(camera.generateRay(50.0f, 0.5f).direction.y, 0.0f);
    EXPECT_LT(camera.generateRay(0.5f, 40.0f).direction.x, 0.0f);
}

TEST(Camera, PixelCentersAreSymmetricAboutTheImageCenter) {
    // Pixel (x, y) has its center at (x + 0.5, y + 0.5); pixel (W - 1 - x, y) is its mirror image
    // across the vertical center line: the right component flips sign, the others stay.
    const int w = 7;
    const int h = 5;
    const Camera camera(settings({1, 1, 1}, {0, 0, 0}, {0, 1, 0}, 70.0f), w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const glm::vec3 d =
                camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f).direction;
            const glm::vec3 m =
                camera.generateRay(static_cast<float>(w - 1 - x) + 0.5f, static_cast<float>(y) + 0.5f).direction;
            const glm::vec3 v =
                camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(h - 1 - y) + 0.5f).direction;
            EXPECT_NEAR(glm::dot(d, camera.right()), -glm::dot(m, camera.right()), tol);
            EXPECT_NEAR(glm::dot(d, camera.up()), glm::dot(m, camera.up()), tol);
            EXPECT_NEAR(glm::dot(d, camera.up()), -glm::dot(v, camera.up()), tol);
            EXPECT_NEAR(glm::dot(d, camera.forward()), glm::dot(m, camera.forward()), tol);
        }
    }
    // The center pixel of an odd-sized image looks exactly forward.
    expectVecNear(camera.generateRay(3.5f, 2.5f).direction, camera.forward(), tol);
}

TEST(Camera, HorizontalExtentScalesWithAspect) {
    // Vertical fov 60 (h = tan 30 = 0.57735). A 3:1 image: the right edge of the middle row is at
    // tan(horizontal half-angle) = a h = 3 * 0.57735 = 1.73205, i.e. 60 degrees; a square image's at
    // 30 degrees. The vertical extent is the same for both.
    const Camera wide(settings({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 60.0f), 300, 100);
    const Camera square(settings({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 60.0f), 100, 100);
    EXPECT_NEAR(angleBetween(wide.generateRay(300.0f, 50.0f).direction, wide.forward()), pi / 3.0, 1e-6);
    EXPECT_NEAR(angleBetween(square.generateRay(100.0f, 50.0f).direction, square.forward()), pi / 6.0, 1e-6);
    EXPECT_NEAR(angleBetween(wide.generateRay(150.0f, 0.0f).direction, wide.forward()), pi / 6.0, 1e-6);
    EXPECT_NEAR(angleBetween(square.generateRay(50.0f, 0.0f).direction, square.forward()), pi / 6.0, 1e-6);
    // A tall image (1:2) narrows horizontally: tan = 0.5 h.
    const Camera tall(settings({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 60.0f), 50, 100);
    EXPECT_NEAR(angleBetween(tall.generateRay(50.0f, 50.0f).direction, tall.forward()),
                std::atan(0.5 * std::tan(pi / 6.0)), 1e-6);
}

TEST(Camera, VerticalAngleBetweenTopAndBottomEdgesEqualsFov) {
    for (float fov : {1.0f, 10.0f, 45.0f, 90.0f, 120.0f, 170.0f}) {
        const Camera camera(settings({0.5f, -1, 2}, {0, 0, 0}, {0, 1, 0}, fov), 160, 90);
        const glm::vec3 top = camera.generateRay(80.0f, 0.0f).direction;
        const glm::vec3 bottom = camera.generateRay(80.0f, 90.0f).direction;
        // Float tan and normalize of a unit-scale vector: 1e-5 rad is a few ULPs of the angle.
        EXPECT_NEAR(angleBetween(top, bottom), fov * pi / 180.0, 1e-5) << "fov " << fov;
    }
}

TEST(Camera, TiltedUpVectorIsOrthogonalized) {
    // The given up (0.3, 1, 0.4) is not perpendicular to forward; the camera's up is its component
    // perpendicular to forward, and right, up, forward form an orthonormal right-handed basis.
    const glm::vec3 givenUp{0.3f, 1.0f, 0.4f};
    const Camera camera(settings({2, 1, 4}, {-1, 0.5f, 0}, givenUp, 45.0f), 10, 10);
    const glm::vec3& r = camera.right();
    const glm::vec3& u = camera.up();
    const glm::vec3& f = camera.forward();
    EXPECT_NEAR(glm::length(r), 1.0f, tol);
    EXPECT_NEAR(glm::length(u), 1.0f, tol);
    EXPECT_NEAR(glm::length(f), 1.0f, tol);
    EXPECT_NEAR(glm::dot(r, u), 0.0f, tol);
    EXPECT_NEAR(glm::dot(r, f), 0.0f, tol);
    EXPECT_NEAR(glm::dot(u, f), 0.0f, tol);
    expectVecNear(glm::cross(r, u), -f, tol);  // right x up = backward: right-handed with forward = -z
    // The camera's up lies in the plane of the given up and forward, on the given up's side.
    const glm::vec3 expectedUp = glm::normalize(givenUp - glm::dot(givenUp, f) * f);
    expectVecNear(u, expectedUp, tol);
    EXPECT_NEAR(glm::dot(r, givenUp), 0.0f, tol);
}

TEST(Camera, UnnormalizedUpGivesTheSameCamera) {
    const Camera a(settings({1, 2, 3}, {0, 0, 0}, {0, 1, 0}, 45.0f), 20, 10);
    const Camera b(settings({1, 2, 3}, {0, 0, 0}, {0, 7, 0}, 45.0f), 20, 10);
    expectVecNear(a.right(), b.right(), tol);
    expectVecNear(a.up(), b.up(), tol);
    expectVecNear(a.generateRay(3.0f, 4.0f).direction, b.generateRay(3.0f, 4.0f).direction, tol);
}

TEST(Camera, AllDirectionsHaveUnitLength) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const Camera camera(settings({0.3f, 2, -4}, {1, 0, 1}, {0, 1, 0}, 100.0f), 1920, 1080);
    for (int i = 0; i < 1000; ++i) {
        const float sx = 1920.0f * unit(rng);
        const float sy = 1080.0f * unit(rng);
        const Ray ray = camera.generateRay(sx, sy);
        EXPECT_NEAR(glm::length(ray.direction), 1.0f, tol);
        EXPECT_GT(glm::dot(ray.direction, camera.forward()), 0.0f);  // always in front of the camera
    }
}

// A packet's camera rays, made many positions at a time, are generateRay's bit for bit: positions
// over the whole image and past its edges, for views that make every component of the direction
// nonzero, and counts that do not fill the loop's chunks.
TEST(Camera, GenerateRaysGivesEachPositionGenerateRaysRayBitForBit) {
    const auto bits = [](float value) {
        std::uint32_t b;
        std::memcpy(&b, &value, sizeof b);
        return b;
    };
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> unit(-0.1f, 1.1f);
    const Camera cameras[] = {Camera(settings({0.3f, 2, -4}, {1, 0, 1}, {0, 1, 0}, 100.0f), 1920, 1080),
                              Camera(settings({0, 3, 6}, {0, 3, 5}, {0, 1, 0}, 90.0f), 1000, 1000),
                              Camera(settings({1, -2, 0.5f}, {-3, 1, 2}, {0.2f, 0.3f, 1}, 20.0f), 37, 101)};
    for (const Camera& camera : cameras) {
        for (const int count : {1, 7, 64, 200}) {
            std::vector<glm::vec2> positions(static_cast<std::size_t>(count));
            for (glm::vec2& p : positions) {
                p = {1920.0f * unit(rng), 1080.0f * unit(rng)};
            }
            std::vector<Ray> rays(static_cast<std::size_t>(count));
            camera.generateRays(positions.data(), count, rays.data());
            for (std::size_t k = 0; k < positions.size(); ++k) {
                const Ray alone = camera.generateRay(positions[k].x, positions[k].y);
                for (int axis = 0; axis < 3; ++axis) {
                    ASSERT_EQ(bits(rays[k].direction[axis]), bits(alone.direction[axis])) << "position " << k;
                    ASSERT_EQ(bits(rays[k].origin[axis]), bits(alone.origin[axis]));
                }
            }
        }
    }
}
