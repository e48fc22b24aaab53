// Ray/primitive intersection, bounding boxes, the AABBoxTree and object transforms, against
// hand-computed answers and (for the tree) against a brute-force loop over every triangle.

#include "tessera/core/AABB.hpp"
#include "tessera/core/Transform.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Cone.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/Object.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/geometry/WideTree.hpp"

#include "support/FloatBits.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace tessera;
using tessera::testing::bits;

namespace {

constexpr float inf = std::numeric_limits<float>::infinity();

// The hand-built scenes below span about 10 units. A float ULP at 10 is about 1e-6 and every answer
// passes through a handful of operations (a dot product, a square root, a division), so 1e-5 allows
// roughly ten ULPs of the scene scale while still catching any wrong formula.
constexpr float tol = 1e-5f;

Ray makeRay(const glm::vec3& origin, const glm::vec3& direction) {
    return {origin, glm::normalize(direction)};
}

void expectVecNear(const glm::vec3& actual, const glm::vec3& expected, float tolerance) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

void expectUnit(const glm::vec3& v) {
    EXPECT_NEAR(glm::length(v), 1.0f, 1e-6f);
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Sphere
// ------------------------------------------------------------------------------------------------

TEST(PrimitiveSphere, HitFromOutsideGivesNearRootPointNormalAndUv) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    SurfaceHit hit;
    // From z = 5 straight down -z: roots at t = 4 and t = 6; the near one is the hit, at (0, 0, 1).
    ASSERT_TRUE(sphere.intersect(makeRay({0, 0, 5}, {0, 0, -1}), inf, hit));
    EXPECT_NEAR(hit.t, 4.0f, tol);
    expectVecNear(hit.point, {0, 0, 1}, tol);
    expectVecNear(hit.geometricNormal, {0, 0, 1}, tol);
    expectVecNear(hit.shadingNormal, {0, 0, 1}, tol);
    EXPECT_TRUE(hit.frontFace);
    // u = atan2(-1, 0) / 2pi + 0.5 = -0.25 + 0.5 = 0.25; v = acos(0) / pi = 0.5.
    EXPECT_NEAR(hit.uv.x, 0.25f, tol);
    EXPECT_NEAR(hit.uv.y, 0.5f, tol);
}

TEST(PrimitiveSphere, OffCenterHitFromOutside) {
    const Sphere sphere({1.0f, 2.0f, 3.0f}, 2.0f);
    SurfaceHit hit;
    // Ray along +x at height y = 3 (1 above the center) and z = 3: the chord is at distance 1 from
    // the center, half-length sqrt(4 - 1) = sqrt(3); entry at x = 1 - sqrt(3), from x = -10:
    // t = 11 - sqrt(3) = 9.267949. Outward normal (-sqrt(3), 1, 0) / 2.
    ASSERT_TRUE(sphere.intersect(makeRay({-10, 3, 3}, {1, 0, 0}), inf, hit));
    const float s3 = std::sqrt(3.0f);
    EXPECT_NEAR(hit.t, 11.0f - s3, tol);
    expectVecNear(hit.point, {1.0f - s3, 3.0f, 3.0f}, tol);
    expectVecNear(hit.geometricNormal, {-s3 / 2.0f, 0.5f, 0.0f}, tol);
    expectUnit(hit.geometricNormal);
    EXPECT_TRUE(hit.frontFace);
}

TEST(PrimitiveSphere, HitFromInsideReturnsFarRootWithFlippedNormal) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    SurfaceHit hit;
    // From the center along +x: roots at t = -1 and t = 1; only the far root t = 1 is ahead.
    ASSERT_TRUE(sphere.intersect(makeRay({0, 0, 0}, {1, 0, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 1.0f, tol);
    expectVecNear(hit.point, {1, 0, 0}, tol);
    EXPECT_FALSE(hit.frontFace);
    // Outward (1, 0, 0), flipped to face the ray.
    expectVecNear(hit.geometricNormal, {-1, 0, 0}, tol);
    expectVecNear(hit.shadingNormal, {-1, 0, 0}, tol);
    // uv still describe the outward point (1, 0, 0): u = atan2(-0, 1) / 2pi + 0.5 = 0.5, v = 0.5.
    EXPECT_NEAR(hit.uv.x, 0.5f, tol);
    EXPECT_NEAR(hit.uv.y, 0.5f, tol);
}

TEST(PrimitiveSphere, HitFromInsideOffCenterReturnsFarRoot) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 2.0f);
    SurfaceHit hit;
    // From (0, 1, 0) along -y: roots at y = +2 (t = -1) and y = -2 (t = 3).
    ASSERT_TRUE(sphere.intersect(makeRay({0, 1, 0}, {0, -1, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 3.0f, tol);
    expectVecNear(hit.point, {0, -2, 0}, tol);
    expectVecNear(hit.geometricNormal, {0, 1, 0}, tol);
    EXPECT_FALSE(hit.frontFace);
    // South pole: v = 1 - acos(-1) / pi = 0.
    EXPECT_NEAR(hit.uv.y, 0.0f, tol);
}

TEST(PrimitiveSphere, TangentRayTouchesAtTheTangentPoint) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    SurfaceHit hit;
    // Ray along +x at y = 1 grazes the top of the sphere: closest point (0, 1, 0) at distance exactly
    // r, so the discriminant is exactly 0 (every intermediate value is a small integer) and both roots
    // are t = 5.
    ASSERT_TRUE(sphere.intersect(makeRay({-5, 1, 0}, {1, 0, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 5.0f, tol);
    expectVecNear(hit.point, {0, 1, 0}, tol);
    // The ray is perpendicular to the normal there (dot = 0), so which side it "came from" is a tie;
    // the normal is +-y either way.
    EXPECT_NEAR(std::fabs(hit.geometricNormal.y), 1.0f, tol);
    EXPECT_NEAR(hit.geometricNormal.x, 0.0f, tol);
    // North pole: v = 1.
    EXPECT_NEAR(hit.uv.y, 1.0f, tol);
}

TEST(PrimitiveSphere, RayJustPastTangentMisses) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    SurfaceHit hit;
    // 1e-4 above the sphere (100x float resolution at 1): the discriminant r^2 - |closest|^2 < 0.
    EXPECT_FALSE(sphere.intersect(makeRay({-5, 1.0001f, 0}, {1, 0, 0}), inf, hit));
    EXPECT_FALSE(sphere.occluded(makeRay({-5, 1.0001f, 0}, {1, 0, 0}), inf));
}

TEST(PrimitiveSphere, RayPointingAwayMisses) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    SurfaceHit hit;
    // Both roots (t = -6 and t = -4) are behind the origin.
    EXPECT_FALSE(sphere.intersect(makeRay({0, 0, 5}, {0, 0, 1}), inf, hit));
    EXPECT_FALSE(sphere.occluded(makeRay({0, 0, 5}, {0, 0, 1}), inf));
}

TEST(PrimitiveSphere, ClearMissReturnsFalse) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    SurfaceHit hit;
    EXPECT_FALSE(sphere.intersect(makeRay({3, 0, 5}, {0, 0, -1}), inf, hit));
}

TEST(PrimitiveSphere, HitBeyondTMaxIsNotReported) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    const Ray ray = makeRay({0, 0, 5}, {0, 0, -1});  // hit at t = 4
    SurfaceHit hit;
    EXPECT_FALSE(sphere.intersect(ray, 3.9f, hit));
    EXPECT_FALSE(sphere.occluded(ray, 3.9f));
    EXPECT_TRUE(sphere.intersect(ray, 4.1f, hit));
    EXPECT_TRUE(sphere.occluded(ray, 4.1f));
    // tMax between the roots: the near root t = 4, not the far one t = 6.
    ASSERT_TRUE(sphere.intersect(ray, 5.0f, hit));
    EXPECT_NEAR(hit.t, 4.0f, tol);
}

TEST(PrimitiveSphere, FarRootBeyondTMaxFromInsideIsNotReported) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    SurfaceHit hit;
    // From the center the only root ahead is t = 1.
    EXPECT_FALSE(sphere.intersect(makeRay({0, 0, 0}, {0, 1, 0}), 0.99f, hit));
    EXPECT_FALSE(sphere.occluded(makeRay({0, 0, 0}, {0, 1, 0}), 0.99f));
}

TEST(PrimitiveSphere, UvFollowsDocumentedConvention) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    SurfaceHit hit;
    // Rays from outside toward the center hit the point opposite their direction.
    // +z point: u = atan2(-1, 0) / 2pi + 0.5 = 0.25.
    // -z point: u = atan2(1, 0) / 2pi + 0.5 = 0.75.
    // +x point: u = 0.5. North pole (0, 1, 0): v = 1.
    struct Case {
        glm::vec3 origin;
        float u;
        float v;
    };
    const Case cases[] = {{{0, 0, 5}, 0.25f, 0.5f}, {{0, 0, -5}, 0.75f, 0.5f}, {{5, 0, 0}, 0.5f, 0.5f}};
    for (const Case& c : cases) {
        ASSERT_TRUE(sphere.intersect(makeRay(c.origin, -c.origin), inf, hit));
        EXPECT_NEAR(hit.uv.x, c.u, tol) << c.origin.x << " " << c.origin.z;
        EXPECT_NEAR(hit.uv.y, c.v, tol);
    }
    // Top point at polar angle 45 degrees toward +x: v = 1 - 0.25.
    ASSERT_TRUE(sphere.intersect(makeRay({5, 5, 0}, {-1, -1, 0}), inf, hit));
    EXPECT_NEAR(hit.uv.y, 0.75f, tol);
}

TEST(PrimitiveSphere, SmallDistantSphereIsHitDespiteCancellation) {
    // A sphere of radius 0.01 at distance 1000, the ray passing 0.005 from its center. The textbook
    // discriminant b^2 - c subtracts two numbers near 1e6, whose float ULP (0.0625) is larger than
    // the true value (r^2 - 0.005^2 = 7.5e-5); the robust form of Haines et al. keeps it.
    const Sphere sphere({0.0f, 0.0f, -1000.0f}, 0.01f);
    SurfaceHit hit;
    const Ray ray = makeRay({0, 0, 0}, {0.005f, 0.0f, -1000.0f});
    ASSERT_TRUE(sphere.intersect(ray, inf, hit));
    // Half chord sqrt(1e-4 - 2.5e-5) = 0.0086603; t = 1000 - 0.0086603 (to 1e-8).
    // Float resolution at 1000 is 6e-5, so 3e-4 is a few ULPs.
    EXPECT_NEAR(hit.t, 1000.0f - 0.0086603f, 3e-4f);
    // The reported point is re-projected onto the surface: |p - c| = r to float precision at 1000.
    EXPECT_NEAR(glm::length(hit.point - sphere.center()), 0.01f, 2e-4f);
    EXPECT_TRUE(hit.frontFace);
    // 0.011 from the center passes outside.
    EXPECT_FALSE(sphere.intersect(makeRay({0, 0, 0}, {0.011f, 0.0f, -1000.0f}), inf, hit));
}

TEST(PrimitiveSphere, WorldBoundsAreCenterPlusMinusRadius) {
    const Sphere sphere({1.0f, -2.0f, 3.0f}, 0.5f);
    const AABB box = sphere.worldBounds();
    expectVecNear(box.min, {0.5f, -2.5f, 2.5f}, 0.0f);
    expectVecNear(box.max, {1.5f, -1.5f, 3.5f}, 0.0f);
}

TEST(PrimitiveObject, MaterialIndexOfShapeComesFromObject) {
    Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    sphere.setMaterialIndex(7);
    SurfaceHit hit;
    ASSERT_TRUE(sphere.intersect(makeRay({0, 0, 5}, {0, 0, -1}), inf, hit));
    EXPECT_EQ(hit.materialIndex, 7);
}

TEST(PrimitiveSurfaceHit, SetFaceNormalsFlipsBothNormalsForBackFace) {
    SurfaceHit hit;
    const glm::vec3 ng{0, 0, 1};
    const glm::vec3 ns = glm::normalize(glm::vec3{0.1f, 0.0f, 1.0f});
    hit.setFaceNormals({0, 0, -1}, ng, ns);  // arriving against the outward normal: front face
    EXPECT_TRUE(hit.frontFace);
    expectVecNear(hit.geometricNormal, ng, 0.0f);
    expectVecNear(hit.shadingNormal, ns, 0.0f);
    hit.setFaceNormals({0, 0, 1}, ng, ns);  // arriving from behind
    EXPECT_FALSE(hit.frontFace);
    expectVecNear(hit.geometricNormal, -ng, 0.0f);
    expectVecNear(hit.shadingNormal, -ns, 0.0f);
}

// ------------------------------------------------------------------------------------------------
// Plane
// ------------------------------------------------------------------------------------------------

TEST(PrimitivePlane, HitFromFrontGivesPointNormalAndFrontFace) {
    const Plane plane({0.0f, -1.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    SurfaceHit hit;
    // From (1, 2, 3) along -y: the plane y = -1 is 3 away.
    ASSERT_TRUE(plane.intersect(makeRay({1, 2, 3}, {0, -1, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 3.0f, tol);
    expectVecNear(hit.point, {1, -1, 3}, tol);
    expectVecNear(hit.geometricNormal, {0, 1, 0}, tol);
    expectVecNear(hit.shadingNormal, {0, 1, 0}, tol);
    EXPECT_TRUE(hit.frontFace);
}

TEST(PrimitivePlane, ObliqueHitPointLiesExactlyOnPlane) {
    const Plane plane({0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
    SurfaceHit hit;
    // From (0, 0, 2) toward (3, 4, -2): half way, t = |(3, 4, -2) - (0, 0, 2)| / 2 = sqrt(41) / 2,
    // point (1.5, 2, 0).
    ASSERT_TRUE(plane.intersect(makeRay({0, 0, 2}, {3, 4, -4}), inf, hit));
    EXPECT_NEAR(hit.t, std::sqrt(41.0f) / 2.0f, tol);
    expectVecNear(hit.point, {1.5f, 2.0f, 0.0f}, tol);
    EXPECT_EQ(hit.point.z, 0.0f);  // projected onto the plane: no error along the normal
}

TEST(PrimitivePlane, HitFromBehindFlipsNormal) {
    const Plane plane({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    SurfaceHit hit;
    ASSERT_TRUE(plane.intersect(makeRay({0, -2, 0}, {0, 1, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 2.0f, tol);
    EXPECT_FALSE(hit.frontFace);
    expectVecNear(hit.geometricNormal, {0, -1, 0}, tol);
    expectVecNear(hit.shadingNormal, {0, -1, 0}, tol);
}

TEST(PrimitivePlane, ParallelRayMisses) {
    const Plane plane({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    SurfaceHit hit;
    EXPECT_FALSE(plane.intersect(makeRay({0, 1, 0}, {1, 0, 0}), inf, hit));
    EXPECT_FALSE(plane.occluded(makeRay({0, 1, 0}, {1, 0, 0}), inf));
}

TEST(PrimitivePlane, RayLyingInPlaneMisses) {
    const Plane plane({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    SurfaceHit hit;
    // dot(d, n) == 0 and dot(p - o, n) == 0: 0 / 0 would be NaN; the plane reports no hit.
    EXPECT_FALSE(plane.intersect(makeRay({0, 0, 0}, {1, 0, 1}), inf, hit));
    EXPECT_FALSE(plane.occluded(makeRay({5, 0, -3}, {0, 0, 1}), inf));
}

TEST(PrimitivePlane, RayPointingAwayMisses) {
    const Plane plane({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    SurfaceHit hit;
    EXPECT_FALSE(plane.intersect(makeRay({0, 1, 0}, {0, 1, 0}), inf, hit));
    EXPECT_FALSE(plane.intersect(makeRay({0, -1, 0}, {0.3f, -1.0f, 0.0f}), inf, hit));
}

TEST(PrimitivePlane, HitBeyondTMaxIsNotReported) {
    const Plane plane({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    const Ray ray = makeRay({0, 2, 0}, {0, -1, 0});  // t = 2
    SurfaceHit hit;
    EXPECT_FALSE(plane.intersect(ray, 1.99f, hit));
    EXPECT_FALSE(plane.occluded(ray, 1.99f));
    EXPECT_TRUE(plane.intersect(ray, 2.01f, hit));
    EXPECT_TRUE(plane.occluded(ray, 2.01f));
}

TEST(PrimitivePlane, UnnormalizedNormalIsNormalized) {
    const Plane plane({0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 7.0f});
    SurfaceHit hit;
    ASSERT_TRUE(plane.intersect(makeRay({0, 0, 3}, {0, 0, -1}), inf, hit));
    EXPECT_NEAR(hit.t, 3.0f, tol);
    expectVecNear(hit.geometricNormal, {0, 0, 1}, tol);
}

TEST(PrimitivePlane, UvAreWorldUnitCoordinatesAlongTangents) {
    const Plane plane({1.0f, 0.0f, 1.0f}, {0.0f, 1.0f, 0.0f});
    SurfaceHit hit;
    // For n = (0, 1, 0) the Duff et al. basis is tangent = (1, 0, 0), bitangent = (0, 0, -1)
    // (sign = 1, a = -1, b = 0), so uv = (x - 1, -(z - 1)). At (3, 0, -2): uv = (2, 3).
    ASSERT_TRUE(plane.intersect(makeRay({3, 5, -2}, {0, -1, 0}), inf, hit));
    EXPECT_NEAR(hit.uv.x, 2.0f, tol);
    EXPECT_NEAR(hit.uv.y, 3.0f, tol);

    // On a tilted plane uv are still an isometry of the plane: the uv distance between two hit
    // points equals their world distance, and the plane's own point has uv (0, 0).
    const glm::vec3 origin{0.5f, -0.25f, 2.0f};
    const Plane tilted(origin, glm::normalize(glm::vec3{1.0f, 2.0f, 3.0f}));
    SurfaceHit a;
    SurfaceHit b;
    SurfaceHit c;
    ASSERT_TRUE(tilted.intersect(makeRay({5, 5, 5}, {-1, -1.2f, -1.1f}), inf, a));
    ASSERT_TRUE(tilted.intersect(makeRay({5, 5, 5}, {-1.3f, -0.9f, -1.0f}), inf, b));
    ASSERT_TRUE(tilted.intersect(makeRay(origin + glm::vec3(1, 2, 3), {-1, -2, -3}), inf, c));
    EXPECT_NEAR(glm::length(a.uv - b.uv), glm::length(a.point - b.point), 1e-4f);
    EXPECT_NEAR(c.uv.x, 0.0f, tol);
    EXPECT_NEAR(c.uv.y, 0.0f, tol);
}

TEST(PrimitivePlane, WorldBoundsAreUnbounded) {
    const Plane plane({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    EXPECT_FALSE(plane.worldBounds().bounded());
    EXPECT_FALSE(plane.worldBounds().empty());
}

// ------------------------------------------------------------------------------------------------
// Cone
// ------------------------------------------------------------------------------------------------
// Most cases use base center (0, 0, 0), axis +y, radius 1, height 2 (apex (0, 2, 0); the radius at
// height y is 1 - y / 2, slope k = R / H = 0.5) or radius = height = 1 (a 45-degree cone).

TEST(PrimitiveCone, SideHitFromOutside) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // Along -x at y = 1: the radius there is 0.5, so the ray from x = 5 enters at x = 0.5, t = 4.5.
    ASSERT_TRUE(cone.intersect(makeRay({5, 1, 0}, {-1, 0, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 4.5f, tol);
    expectVecNear(hit.point, {0.5f, 1.0f, 0.0f}, tol);
    // Outward normal: radial (0.5, 0, 0) minus k^2 * along * axis = (0.5, 0.25, 0) ~ (2, 1, 0) / sqrt 5.
    expectVecNear(hit.geometricNormal, glm::vec3(2, 1, 0) / std::sqrt(5.0f), tol);
    expectUnit(hit.geometricNormal);
    EXPECT_TRUE(hit.frontFace);
    // v = height fraction = 0.5. For axis (0, 1, 0) the tangent is (1, 0, 0): angle 0, u = 0.5.
    EXPECT_NEAR(hit.uv.x, 0.5f, tol);
    EXPECT_NEAR(hit.uv.y, 0.5f, tol);
}

TEST(PrimitiveCone, SideNormalIsPerpendicularToTheSlantLine) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // Along +z at height 0.5 and x = 0.3: any side point's normal is orthogonal to the line from the
    // apex through it, and points away from the axis.
    ASSERT_TRUE(cone.intersect(makeRay({0.3f, 0.5f, -5.0f}, {0, 0, 1}), inf, hit));
    const glm::vec3 apex{0, 2, 0};
    EXPECT_NEAR(glm::dot(hit.geometricNormal, glm::normalize(hit.point - apex)), 0.0f, tol);
    // Radius at y = 0.5 is 0.75; z = -sqrt(0.75^2 - 0.3^2) = -0.687386.
    EXPECT_NEAR(hit.point.z, -std::sqrt(0.75f * 0.75f - 0.09f), tol);
    EXPECT_LT(hit.geometricNormal.z, 0.0f);
    EXPECT_GT(hit.geometricNormal.y, 0.0f);
}

TEST(PrimitiveCone, BaseCapHitHasNormalMinusAxis) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // Straight up from below at (0.3, _, 0.2): the cap y = 0 at t = 5 comes before the side
    // (which this line meets at y = 2 (1 - sqrt(0.13)) = 1.279).
    ASSERT_TRUE(cone.intersect(makeRay({0.3f, -5.0f, 0.2f}, {0, 1, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 5.0f, tol);
    expectVecNear(hit.point, {0.3f, 0.0f, 0.2f}, tol);
    expectVecNear(hit.geometricNormal, {0, -1, 0}, tol);
    expectVecNear(hit.shadingNormal, {0, -1, 0}, tol);
    EXPECT_TRUE(hit.frontFace);
    // Cap uv: 0.5 + 0.5 * (p - c).tangent / R with tangent (1, 0, 0) and bitangent (0, 0, -1):
    // (0.5 + 0.15, 0.5 - 0.1) = (0.65, 0.4).
    EXPECT_NEAR(hit.uv.x, 0.65f, tol);
    EXPECT_NEAR(hit.uv.y, 0.4f, tol);
}

TEST(PrimitiveCone, CapMissOutsideRadius) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // Vertical line at radius 1.1 > R: misses the cap and, going up, the side only narrows.
    EXPECT_FALSE(cone.intersect(makeRay({1.1f, -5.0f, 0.0f}, {0, 1, 0}), inf, hit));
}

TEST(PrimitiveCone, RayDownTheAxisHitsTheApexWithAxisNormal) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // From (0, 5, 0) along -y: the apex at t = 3. Here A = 1 - 1.25 = -0.25, B = 0.75, C = -2.25,
    // so the discriminant is exactly 0 (double root at the apex); the normal, whose gradient
    // vanishes at the apex, falls back to the axis.
    ASSERT_TRUE(cone.intersect(makeRay({0, 5, 0}, {0, -1, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 3.0f, tol);
    expectVecNear(hit.point, {0, 2, 0}, tol);
    expectVecNear(hit.geometricNormal, {0, 1, 0}, tol);
    EXPECT_TRUE(hit.frontFace);
    EXPECT_NEAR(hit.uv.y, 1.0f, tol);  // v = 1 at the apex
}

TEST(PrimitiveCone, RayUpTheAxisFromInsideHitsTheApex) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // From (0, 1, 0), inside, along +y: leaves through the apex at t = 1.
    ASSERT_TRUE(cone.intersect(makeRay({0, 1, 0}, {0, 1, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 1.0f, tol);
    expectVecNear(hit.point, {0, 2, 0}, tol);
    // The fallback normal is the axis (outward at the apex); the ray leaves along it: back face.
    EXPECT_FALSE(hit.frontFace);
    expectVecNear(hit.geometricNormal, {0, -1, 0}, tol);
}

TEST(PrimitiveCone, ObliqueRayThroughApexHitsAtTheApex) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // From (0.5, 5, 0) toward the apex (0, 2, 0): the direction (-0.5, -3, 0) is steeper than the
    // side (slope 1/6 < 1/2), so the line touches the surface only at the apex (a double root) and
    // then runs inside to the cap. Distance to the apex sqrt(0.25 + 9) = 3.041381.
    const glm::vec3 origin{0.5f, 5.0f, 0.0f};
    const Ray ray = makeRay(origin, glm::vec3{0, 2, 0} - origin);
    ASSERT_TRUE(cone.intersect(ray, inf, hit));
    EXPECT_NEAR(hit.t, std::sqrt(9.25f), 1e-3f) << "point " << hit.point.x << " " << hit.point.y;
    expectVecNear(hit.point, {0, 2, 0}, 1e-3f);
    expectUnit(hit.geometricNormal);
    EXPECT_LE(glm::dot(hit.geometricNormal, ray.direction), 0.0f);
}

TEST(PrimitiveCone, RayParallelToSideHitsOnce) {
    // A 45-degree cone (R = H = 1): the side lines have direction (+-1, -1, 0) / sqrt 2. With
    // d = (1, -1, 0) / sqrt 2, d.d and 2 (d.a)^2 round identically, so A = d.d - 2 (d.a)^2 is exactly
    // 0 and the quadratic degenerates into the linear equation 2 B t + C = 0.
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 1.0f);
    SurfaceHit hit;
    // From (-0.5, 1, 0): the points (-0.5 + s, 1 - s, 0) meet the x < 0 side |x| = 1 - y at s = 0.25,
    // (-0.25, 0.75, 0), t = 0.25 sqrt 2; they never meet the parallel x > 0 side.
    const Ray ray = makeRay({-0.5f, 1.0f, 0.0f}, {1, -1, 0});
    ASSERT_TRUE(cone.intersect(ray, inf, hit));
    EXPECT_NEAR(hit.t, 0.25f * std::sqrt(2.0f), tol);
    expectVecNear(hit.point, {-0.25f, 0.75f, 0.0f}, tol);
    expectVecNear(hit.geometricNormal, glm::vec3(-1, 1, 0) / std::sqrt(2.0f), tol);
    EXPECT_TRUE(hit.frontFace);

    // After entering, it runs inside parallel to the far side and leaves through the cap at
    // s = 1, (0.5, 0, 0): t = sqrt 2.
    SurfaceHit exit;
    const glm::vec3 inside = ray.at(hit.t + 0.01f);
    ASSERT_TRUE(cone.intersect({inside, ray.direction}, inf, exit));
    expectVecNear(exit.point, {0.5f, 0.0f, 0.0f}, tol);
    expectVecNear(exit.geometricNormal, {0, 1, 0}, tol);  // cap normal -axis, flipped toward the ray
    EXPECT_FALSE(exit.frontFace);
}

TEST(PrimitiveCone, RayParallelToSideOutsideMisses) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 1.0f);
    SurfaceHit hit;
    // Parallel to the x > 0 side, shifted outward by 1 in x: (1.5 + s, 1 - s, 0) never meets the cone
    // (for y in [0, 1] the cone spans |x| <= 1 - y < 1.5 + s).
    EXPECT_FALSE(cone.intersect(makeRay({1.5f, 1.0f, 0.0f}, {1, -1, 0}), inf, hit));
}

TEST(PrimitiveCone, RayFromInsideExitsThroughSideWithFlippedNormal) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 1.0f);
    SurfaceHit hit;
    // From (0, 0.25, 0) along +x: the radius at y = 0.25 is 0.75, so t = 0.75.
    ASSERT_TRUE(cone.intersect(makeRay({0, 0.25f, 0}, {1, 0, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 0.75f, tol);
    expectVecNear(hit.point, {0.75f, 0.25f, 0.0f}, tol);
    EXPECT_FALSE(hit.frontFace);
    // Outward (1, 1, 0) / sqrt 2, flipped toward the ray.
    expectVecNear(hit.geometricNormal, glm::vec3(-1, -1, 0) / std::sqrt(2.0f), tol);
    expectVecNear(hit.shadingNormal, glm::vec3(-1, -1, 0) / std::sqrt(2.0f), tol);
}

TEST(PrimitiveCone, RayFromInsideExitsThroughCap) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    ASSERT_TRUE(cone.intersect(makeRay({0.2f, 0.5f, 0.0f}, {0, -1, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 0.5f, tol);
    expectVecNear(hit.point, {0.2f, 0.0f, 0.0f}, tol);
    EXPECT_FALSE(hit.frontFace);
    expectVecNear(hit.geometricNormal, {0, 1, 0}, tol);
}

TEST(PrimitiveCone, UpperNappeAboveApexIsNotPartOfTheCone) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // At y = 2.5 the infinite double cone has radius 0.25 (the mirrored nappe); the finite cone
    // ends at the apex y = 2, so a horizontal ray there must miss.
    EXPECT_FALSE(cone.intersect(makeRay({5, 2.5f, 0}, {-1, 0, 0}), inf, hit));
    EXPECT_FALSE(cone.occluded(makeRay({5, 2.5f, 0}, {-1, 0, 0}), inf));
}

TEST(PrimitiveCone, BelowTheBaseIsNotPartOfTheCone) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    // Below the base the infinite cone keeps widening (radius 1.25 at y = -0.5); the finite one ends.
    EXPECT_FALSE(cone.intersect(makeRay({5, -0.5f, 0}, {-1, 0, 0}), inf, hit));
}

TEST(PrimitiveCone, HitBeyondTMaxIsNotReported) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    const Ray ray = makeRay({5, 1, 0}, {-1, 0, 0});  // side at t = 4.5, far side at t = 5.5
    SurfaceHit hit;
    EXPECT_FALSE(cone.intersect(ray, 4.4f, hit));
    EXPECT_FALSE(cone.occluded(ray, 4.4f));
    ASSERT_TRUE(cone.intersect(ray, 4.6f, hit));
    EXPECT_NEAR(hit.t, 4.5f, tol);
}

TEST(PrimitiveCone, RayPointingAwayMisses) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    EXPECT_FALSE(cone.intersect(makeRay({5, 1, 0}, {1, 0, 0}), inf, hit));
    EXPECT_FALSE(cone.intersect(makeRay({0, -1, 0}, {0, -1, 0}), inf, hit));
}

TEST(PrimitiveCone, TiltedAxisMatchesRotatedConeAnswers) {
    // Axis +x (given unnormalized): the same cone as the +y one, turned. The side hit from
    // (1, 5, 0) along -y is at the radius 0.5 point (1, 0.5, 0), t = 4.5, normal (1, 2, 0) / sqrt 5.
    const Cone cone({0.0f, 0.0f, 0.0f}, {3.0f, 0.0f, 0.0f}, 1.0f, 2.0f);
    SurfaceHit hit;
    ASSERT_TRUE(cone.intersect(makeRay({1, 5, 0}, {0, -1, 0}), inf, hit));
    EXPECT_NEAR(hit.t, 4.5f, tol);
    expectVecNear(hit.point, {1.0f, 0.5f, 0.0f}, tol);
    expectVecNear(hit.geometricNormal, glm::vec3(1, 2, 0) / std::sqrt(5.0f), tol);
}

TEST(PrimitiveCone, WorldBoundsContainBaseDiskAndApex) {
    const Cone cone({0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 1.0f, 2.0f);
    const AABB box = cone.worldBounds();
    // Disk of radius 1 in y = 0 plus the apex (0, 2, 0).
    expectVecNear(box.min, {-1, 0, -1}, tol);
    expectVecNear(box.max, {1, 2, 1}, tol);
}

// ------------------------------------------------------------------------------------------------
// Triangle (Möller-Trumbore)
// ------------------------------------------------------------------------------------------------

namespace {
const glm::vec3 P0{0, 0, 0};
const glm::vec3 P1{1, 0, 0};
const glm::vec3 P2{0, 1, 0};
}  // namespace

TEST(PrimitiveTriangle, MollerTrumboreHitGivesDistanceAndBarycentrics) {
    float t = 0, b1 = 0, b2 = 0;
    // Down onto (0.25, 0.5, 0) from z = 2: t = 2, b1 (weight of p1) = x = 0.25, b2 = y = 0.5.
    ASSERT_TRUE(intersectMollerTrumbore(makeRay({0.25f, 0.5f, 2.0f}, {0, 0, -1}), P0, P1, P2, inf, t, b1, b2));
    EXPECT_NEAR(t, 2.0f, tol);
    EXPECT_NEAR(b1, 0.25f, tol);
    EXPECT_NEAR(b2, 0.5f, tol);
}

TEST(PrimitiveTriangle, MollerTrumboreHitsBothSides) {
    float t = 0, b1 = 0, b2 = 0;
    // No back-face culling: from below the same point is hit.
    ASSERT_TRUE(intersectMollerTrumbore(makeRay({0.25f, 0.25f, -3.0f}, {0, 0, 1}), P0, P1, P2, inf, t, b1, b2));
    EXPECT_NEAR(t, 3.0f, tol);
    EXPECT_NEAR(b1, 0.25f, tol);
    EXPECT_NEAR(b2, 0.25f, tol);
}

TEST(PrimitiveTriangle, MollerTrumboreObliqueHit) {
    float t = 0, b1 = 0, b2 = 0;
    // From (1, 1, 1) toward (0.2, 0.3, 0): t = |(-0.8, -0.7, -1)| = sqrt(0.64 + 0.49 + 1) = sqrt(2.13).
    ASSERT_TRUE(intersectMollerTrumbore(makeRay({1, 1, 1}, {-0.8f, -0.7f, -1.0f}), P0, P1, P2, inf, t, b1, b2));
    EXPECT_NEAR(t, std::sqrt(2.13f), tol);
    EXPECT_NEAR(b1, 0.2f, tol);
    EXPECT_NEAR(b2, 0.3f, tol);
}

TEST(PrimitiveTriangle, RayInTrianglePlaneMisses) {
    float t = 0, b1 = 0, b2 = 0;
    // Along +x inside the z = 0 plane, crossing the triangle: determinant edge1 . (d x edge2) = 0.
    EXPECT_FALSE(intersectMollerTrumbore(makeRay({-1, 0.25f, 0}, {1, 0, 0}), P0, P1, P2, inf, t, b1, b2));
    EXPECT_FALSE(intersectMollerTrumbore(makeRay({-1, -1, 0}, {1, 1, 0}), P0, P1, P2, inf, t, b1, b2));
}

TEST(PrimitiveTriangle, MissesOutsideEachEdge) {
    float t = 0, b1 = 0, b2 = 0;
    const glm::vec3 down{0, 0, -1};
    EXPECT_FALSE(intersectMollerTrumbore(makeRay({-0.1f, 0.5f, 1}, down), P0, P1, P2, inf, t, b1, b2));  // b1 < 0
    EXPECT_FALSE(intersectMollerTrumbore(makeRay({0.5f, -0.1f, 1}, down), P0, P1, P2, inf, t, b1, b2));  // b2 < 0
    EXPECT_FALSE(intersectMollerTrumbore(makeRay({0.6f, 0.6f, 1}, down), P0, P1, P2, inf, t, b1, b2));   // b1 + b2 > 1
    EXPECT_FALSE(intersectMollerTrumbore(makeRay({1.5f, 0.1f, 1}, down), P0, P1, P2, inf, t, b1, b2));   // b1 > 1
}

TEST(PrimitiveTriangle, HitBeyondTMaxOrBehindIsNotReported) {
    float t = 0, b1 = 0, b2 = 0;
    const Ray ray = makeRay({0.25f, 0.25f, 2.0f}, {0, 0, -1});  // t = 2
    EXPECT_FALSE(intersectMollerTrumbore(ray, P0, P1, P2, 1.99f, t, b1, b2));
    EXPECT_FALSE(intersectMollerTrumbore(ray, P0, P1, P2, 2.0f, t, b1, b2));  // tMax is exclusive
    EXPECT_TRUE(intersectMollerTrumbore(ray, P0, P1, P2, 2.01f, t, b1, b2));
    EXPECT_FALSE(intersectMollerTrumbore(makeRay({0.25f, 0.25f, 2.0f}, {0, 0, 1}), P0, P1, P2, inf, t, b1, b2));
}

TEST(PrimitiveTriangle, DegenerateTriangleNeverHits) {
    float t = 0, b1 = 0, b2 = 0;
    const Ray ray = makeRay({0.5f, 0.0f, 1.0f}, {0, 0, -1});
    // Collinear vertices along x (the ray passes through the segment) and a single point.
    EXPECT_FALSE(intersectMollerTrumbore(ray, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}, inf, t, b1, b2));
    EXPECT_FALSE(intersectMollerTrumbore(ray, {0.5f, 0, 0}, {0.5f, 0, 0}, {0.5f, 0, 0}, inf, t, b1, b2));
}

TEST(PrimitiveTriangle, GeometricNormalIsCrossOfEdgesAndCentroidIsMean) {
    Triangle tri{};
    tri.p[0] = {0, 0, 0};
    tri.p[1] = {2, 0, 0};
    tri.p[2] = {0, 3, 0};
    // (2, 0, 0) x (0, 3, 0) = (0, 0, 6): counter-clockwise seen from +z, length twice the area.
    expectVecNear(tri.geometricNormal(), {0, 0, 6}, 0.0f);
    expectVecNear(tri.centroid(), {2.0f / 3.0f, 1.0f, 0.0f}, 1e-6f);
}

// ------------------------------------------------------------------------------------------------
// TriangleSoup and AABBoxTree
// ------------------------------------------------------------------------------------------------

namespace {

using Builder = AABBoxTree::Builder;
constexpr Builder kBuilders[] = {Builder::midpoint, Builder::sah};

const char* builderName(Builder builder) {
    return builder == Builder::midpoint ? "midpoint" : "sah";
}

TreeSettings treeSettings(int maxLeafSize, Builder builder = Builder::sah) {
    TreeSettings settings;
    settings.maxLeafSize = maxLeafSize;
    settings.builder = builder;
    return settings;
}

Triangle makeTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, int material) {
    Triangle tri{};
    tri.p[0] = a;
    tri.p[1] = b;
    tri.p[2] = c;
    const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
    tri.n[0] = tri.n[1] = tri.n[2] = n;
    tri.uv[0] = {0, 0};
    tri.uv[1] = {1, 0};
    tri.uv[2] = {0, 1};
    tri.materialIndex = material;
    return tri;
}

// Triangles of size about 0.3 scattered in [-1, 1]^3; materialIndex = input index identifies them.
std::vector<Triangle> randomSoup(std::size_t count, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> center(-1.0f, 1.0f);
    std::uniform_real_distribution<float> offset(-0.3f, 0.3f);
    std::vector<Triangle> soup;
    for (std::size_t i = 0; i < count; ++i) {
        const glm::vec3 c{center(rng), center(rng), center(rng)};
        glm::vec3 v[3];
        for (glm::vec3& p : v) {
            p = c + glm::vec3{offset(rng), offset(rng), offset(rng)};
        }
        soup.push_back(makeTriangle(v[0], v[1], v[2], static_cast<int>(i)));
    }
    return soup;
}

struct BruteHit {
    bool hit = false;
    float t = inf;
    int index = -1;
};

// One triangle through the test a soup uses.
bool intersectWith(TriangleTest test, const Ray& ray, const Triangle& tri, float tMax, float& t, float& b1, float& b2) {
    return test == TriangleTest::watertight ? intersectWatertight(ray, tri.p[0], tri.p[1], tri.p[2], tMax, t, b1, b2)
                                            : intersectMollerTrumbore(ray, tri.p[0], tri.p[1], tri.p[2], tMax, t, b1, b2);
}

// Closest hit over every triangle in input order, with the same strict 0 < t < tMax as the tree.
BruteHit bruteForce(const std::vector<Triangle>& soup, const Ray& ray, float tMax,
                    TriangleTest test = TriangleTest::watertight) {
    BruteHit best;
    best.t = tMax;
    for (std::size_t i = 0; i < soup.size(); ++i) {
        float t, b1, b2;
        if (intersectWith(test, ray, soup[i], best.t, t, b1, b2)) {
            best.hit = true;
            best.t = t;
            best.index = static_cast<int>(i);
        }
    }
    return best;
}

// Rays from a sphere of radius 4 aimed into the soup's cube, and rays starting inside the cube in
// random directions.
std::vector<Ray> randomRays(std::size_t count, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> gaussian(0.0f, 1.0f);
    std::uniform_real_distribution<float> box(-1.2f, 1.2f);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < count; ++i) {
        const glm::vec3 g{gaussian(rng), gaussian(rng), gaussian(rng)};
        const glm::vec3 target{box(rng), box(rng), box(rng)};
        if (i % 4 == 3) {
            rays.push_back(makeRay(target, g));
        } else {
            const glm::vec3 origin = 4.0f * glm::normalize(g);
            rays.push_back(makeRay(origin, target - origin));
        }
    }
    return rays;
}

std::vector<AABB> triangleBounds(const std::vector<Triangle>& soup) {
    std::vector<AABB> bounds(soup.size());
    for (std::size_t i = 0; i < soup.size(); ++i) {
        for (const glm::vec3& p : soup[i].p) {
            bounds[i].grow(p);
        }
    }
    return bounds;
}

bool contains(const glm::vec3& outerMin, const glm::vec3& outerMax, const glm::vec3& innerMin,
              const glm::vec3& innerMax) {
    return outerMin.x <= innerMin.x && outerMin.y <= innerMin.y && outerMin.z <= innerMin.z &&
           outerMax.x >= innerMax.x && outerMax.y >= innerMax.y && outerMax.z >= innerMax.z;
}

// Checks the tree's structure and gives its depth (a single leaf has depth 1).
void checkTreeInvariants(const AABBoxTree& tree, const std::vector<AABB>& primitiveBounds, int maxLeafSize,
                         int& depth) {
    const auto& nodes = tree.nodes();
    const auto& order = tree.primitiveOrder();
    const std::size_t n = primitiveBounds.size();

    // primitiveOrder is a permutation of 0 .. n-1.
    std::vector<std::uint32_t> sorted(order);
    std::sort(sorted.begin(), sorted.end());
    std::vector<std::uint32_t> identity(n);
    std::iota(identity.begin(), identity.end(), 0u);
    EXPECT_EQ(sorted, identity);
    if (n == 0) {
        EXPECT_TRUE(nodes.empty());
        EXPECT_TRUE(tree.bounds().empty());
        depth = 0;
        return;
    }

    std::vector<int> covered(n, 0);
    std::vector<int> visited(nodes.size(), 0);
    depth = 0;
    struct Item {
        std::uint32_t node;
        int depth;
    };
    std::vector<Item> stack{{0, 1}};
    while (!stack.empty()) {
        const Item item = stack.back();
        stack.pop_back();
        if (item.node >= nodes.size()) {
            ADD_FAILURE() << "node index " << item.node << " out of range " << nodes.size();
            continue;
        }
        ++visited[item.node];
        depth = std::max(depth, item.depth);
        const AABBoxTree::Node& node = nodes[item.node];
        if (node.isLeaf()) {
            EXPECT_LE(node.primitiveCount, static_cast<std::uint32_t>(maxLeafSize));
            EXPECT_LE(static_cast<std::size_t>(node.firstChildOrPrimitive) + node.primitiveCount, n);
            for (std::uint32_t i = node.firstChildOrPrimitive;
                 i < node.firstChildOrPrimitive + node.primitiveCount && i < n; ++i) {
                ++covered[i];
                const AABB& box = primitiveBounds[order[i]];
                EXPECT_TRUE(contains(node.boundsMin, node.boundsMax, box.min, box.max))
                    << "leaf " << item.node << " does not contain primitive " << order[i];
            }
        } else {
            const std::uint32_t left = node.firstChildOrPrimitive;
            ASSERT_LT(static_cast<std::size_t>(left) + 1, nodes.size());
            for (std::uint32_t child : {left, left + 1}) {
                EXPECT_TRUE(contains(node.boundsMin, node.boundsMax, nodes[child].boundsMin, nodes[child].boundsMax))
                    << "node " << item.node << " does not contain child " << child;
                stack.push_back({child, item.depth + 1});
            }
        }
    }
    // Every primitive lies in exactly one leaf, and every node is reachable exactly once.
    for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(covered[i], 1) << "tree position " << i;
    }
    // Every node but the padding after the root is reachable exactly once; every pair of children
    // starts at an even index, so that it fills one 64-byte line of the aligned array.
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        EXPECT_EQ(visited[i], i == AABBoxTree::paddingNode ? 0 : 1) << "node " << i;
        if (!nodes[i].isLeaf() && i != AABBoxTree::paddingNode) {
            EXPECT_EQ(nodes[i].firstChildOrPrimitive % 2, 0u) << "node " << i;
        }
    }
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(nodes.data()) % 64, 0u);
    // The root box is exactly the union of the primitives' boxes.
    AABB all;
    for (const AABB& box : primitiveBounds) {
        all.grow(box);
    }
    expectVecNear(tree.bounds().min, all.min, 0.0f);
    expectVecNear(tree.bounds().max, all.max, 0.0f);
}

int expectTreeInvariants(const AABBoxTree& tree, const std::vector<AABB>& primitiveBounds, int maxLeafSize) {
    int depth = 0;
    checkTreeInvariants(tree, primitiveBounds, maxLeafSize, depth);
    return depth;
}

// The soup keeps only the wide tree collapsed from its binary tree, whose primitive order it used
// for its own triangle storage; the binary tree is recovered by building the same (deterministic)
// tree again from the same boxes, for the same wide leaves. Checks that the soup's wide tree is the
// collapse of that tree and of the whole binary tree, built without stopping at the wide leaves (the
// same boxes, counts and inner children, and every leaf referring to its first triangle), that the
// whole tree satisfies the invariants, and that the soup stores the triangles in the first one's
// order; returns the whole tree's depth.
template <int W>
void expectCollapseOf(const AABBoxTree& reference, const BlockedTriangles<W>& mine) {
    WideTree<W> theirs;
    theirs.build(reference, static_cast<std::uint32_t>(W), [](std::uint32_t first, std::uint32_t) { return first; });
    EXPECT_EQ(mine.tree.rootCount(), theirs.rootCount());
    if (theirs.rootCount() != 0) {
        EXPECT_EQ(mine.tree.rootReference(), theirs.rootReference());
    }
    ASSERT_EQ(mine.tree.nodes().size(), theirs.nodes().size());
    for (std::size_t i = 0; i < theirs.nodes().size(); ++i) {
        const auto& a = mine.tree.nodes()[i];
        const auto& b = theirs.nodes()[i];
        for (int lane = 0; lane < W; ++lane) {
            for (int axis = 0; axis < 3; ++axis) {
                EXPECT_EQ(bits(a.lower[axis][lane]), bits(b.lower[axis][lane])) << "node " << i << " lane " << lane;
                EXPECT_EQ(bits(a.upper[axis][lane]), bits(b.upper[axis][lane])) << "node " << i << " lane " << lane;
            }
            EXPECT_EQ(a.count[lane], b.count[lane]) << "node " << i << " lane " << lane;
            EXPECT_EQ(a.reference[lane], b.reference[lane]) << "node " << i << " lane " << lane;
        }
    }
}

int expectSoupTree(const TriangleSoup& soup, const std::vector<Triangle>& input, int maxLeafSize,
                   Builder builder) {
    const std::vector<AABB> bounds = triangleBounds(input);
    AABBoxTree reference;
    reference.build(bounds, maxLeafSize, builder);
    const int depth = expectTreeInvariants(reference, bounds, maxLeafSize);
    // The soup's binary tree stops at its wide leaves (AABBoxTree::build's wideLeafSize); the wide
    // tree is the collapse of that one and of the whole one alike.
    AABBoxTree collapsed;
    collapsed.build(bounds, maxLeafSize, builder, nullptr, static_cast<std::uint32_t>(treeWidth(soup.isa())));
    for (const AABBoxTree* binary : {&reference, &collapsed}) {
        if (treeWidth(soup.isa()) == 8) {
            expectCollapseOf(*binary, soup.parts().wide);
        } else {
            expectCollapseOf(*binary, soup.parts().narrow);
        }
    }
    EXPECT_EQ(soup.triangleCount(), input.size());
    const auto& order = collapsed.primitiveOrder();
    for (std::size_t i = 0; i < std::min(order.size(), soup.triangleCount()); ++i) {
        const Triangle stored = soup.triangle(i);
        const Triangle& original = input[order[i]];
        EXPECT_EQ(stored.materialIndex, original.materialIndex) << "tree position " << i;
        for (int corner = 0; corner < 3; ++corner) {
            EXPECT_EQ(stored.p[corner], original.p[corner]) << "tree position " << i;
            EXPECT_EQ(stored.n[corner], original.n[corner]) << "tree position " << i;
            EXPECT_EQ(stored.uv[corner], original.uv[corner]) << "tree position " << i;
        }
    }
    return depth;
}

// Compares closest hits and occlusion with the brute-force loop. `exactTriangle`: require the same
// triangle (false for soups with exactly coincident triangles, where the closest is a tie).
// Counts the rays that hit in `hits`.
void checkMatchesBruteForce(const TriangleSoup& soup, const std::vector<Triangle>& input,
                            const std::vector<Ray>& rays, bool exactTriangle, int& hits) {
    hits = 0;
    for (std::size_t r = 0; r < rays.size(); ++r) {
        const Ray& ray = rays[r];
        const BruteHit expected = bruteForce(input, ray, inf, soup.triangleTest());
        SurfaceHit hit;
        const bool found = soup.intersect(ray, inf, hit);
        ASSERT_EQ(found, expected.hit) << "ray " << r;
        EXPECT_EQ(soup.occluded(ray, inf), expected.hit) << "ray " << r;
        if (!found) {
            continue;
        }
        ++hits;
        // The same triangle through the same function gives the same rounding: t agrees to a few ULPs.
        EXPECT_FLOAT_EQ(hit.t, expected.t) << "ray " << r;
        ASSERT_GE(hit.materialIndex, 0);
        ASSERT_LT(hit.materialIndex, static_cast<int>(input.size()));
        const Triangle& tri = input[static_cast<std::size_t>(hit.materialIndex)];
        if (exactTriangle) {
            EXPECT_EQ(hit.materialIndex, expected.index) << "ray " << r;
        }
        // The reported triangle really is hit at the reported t, and the point lies on the ray.
        float t, b1, b2;
        ASSERT_TRUE(intersectWith(soup.triangleTest(), ray, tri, inf, t, b1, b2)) << "ray " << r;
        EXPECT_FLOAT_EQ(t, hit.t);
        const float scale = std::max(1.0f, glm::length(ray.origin) + hit.t);
        expectVecNear(hit.point, ray.at(hit.t), 1e-5f * scale);
        // Normal: the triangle's unit geometric normal, turned toward the ray.
        const glm::vec3 n = glm::normalize(tri.geometricNormal());
        const glm::vec3 facing = glm::dot(n, ray.direction) < 0.0f ? n : -n;
        expectVecNear(hit.geometricNormal, facing, 1e-5f);
        EXPECT_EQ(hit.frontFace, glm::dot(n, ray.direction) < 0.0f);
        // No hit at or before the closest one; a hit just beyond it.
        EXPECT_FALSE(soup.occluded(ray, expected.t)) << "ray " << r;
        SurfaceHit ignored;
        EXPECT_FALSE(soup.intersect(ray, expected.t, ignored)) << "ray " << r;
        EXPECT_TRUE(soup.occluded(ray, expected.t * (1.0f + 1e-5f))) << "ray " << r;
    }
}

int expectMatchesBruteForce(const TriangleSoup& soup, const std::vector<Triangle>& input,
                            const std::vector<Ray>& rays, bool exactTriangle) {
    int hits = 0;
    checkMatchesBruteForce(soup, input, rays, exactTriangle, hits);
    return hits;
}

}  // namespace

TEST(PrimitiveTriangleSoup, HitReportsInterpolatedPointNormalUvAndMaterial) {
    Triangle tri = makeTriangle({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 5);
    // Vertex normals tilted so that interpolation is visible; uv (0,0), (1,0), (0,1).
    tri.n[0] = {0, 0, 1};
    tri.n[1] = glm::normalize(glm::vec3{1, 0, 1});
    tri.n[2] = glm::normalize(glm::vec3{0, 1, 1});
    const TriangleSoup soup(std::vector<Triangle>{tri}, treeSettings(4));
    SurfaceHit hit;
    // Hit (0.5, 0.5, 0) from z = 1: barycentrics b1 = 0.25, b2 = 0.25, b0 = 0.5.
    ASSERT_TRUE(soup.intersect(makeRay({0.5f, 0.5f, 1.0f}, {0, 0, -1}), inf, hit));
    EXPECT_NEAR(hit.t, 1.0f, tol);
    expectVecNear(hit.point, {0.5f, 0.5f, 0.0f}, tol);
    expectVecNear(hit.geometricNormal, {0, 0, 1}, tol);
    const glm::vec3 shading = glm::normalize(0.5f * tri.n[0] + 0.25f * tri.n[1] + 0.25f * tri.n[2]);
    expectVecNear(hit.shadingNormal, shading, tol);
    EXPECT_NEAR(hit.uv.x, 0.25f, tol);
    EXPECT_NEAR(hit.uv.y, 0.25f, tol);
    EXPECT_EQ(hit.materialIndex, 5);
    EXPECT_TRUE(hit.frontFace);
}

TEST(PrimitiveTriangleSoup, BackFaceHitFlipsBothNormals) {
    Triangle tri = makeTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0);
    const TriangleSoup soup(std::vector<Triangle>{tri}, treeSettings(1));
    SurfaceHit hit;
    ASSERT_TRUE(soup.intersect(makeRay({0.2f, 0.2f, -1.0f}, {0, 0, 1}), inf, hit));
    EXPECT_FALSE(hit.frontFace);
    expectVecNear(hit.geometricNormal, {0, 0, -1}, tol);
    expectVecNear(hit.shadingNormal, {0, 0, -1}, tol);
}

TEST(PrimitiveTriangleSoup, ZeroVertexNormalsFallBackToGeometricNormal) {
    Triangle tri = makeTriangle({0, 0, 0}, {0, 1, 0}, {1, 0, 0}, 0);  // clockwise from +z: normal -z
    tri.n[0] = tri.n[1] = tri.n[2] = glm::vec3(0.0f);
    const TriangleSoup soup(std::vector<Triangle>{tri}, treeSettings(1));
    SurfaceHit hit;
    ASSERT_TRUE(soup.intersect(makeRay({0.2f, 0.2f, 1.0f}, {0, 0, -1}), inf, hit));
    EXPECT_FALSE(hit.frontFace);  // arriving on the -z-facing triangle's back
    expectVecNear(hit.shadingNormal, {0, 0, 1}, tol);
    expectVecNear(hit.geometricNormal, {0, 0, 1}, tol);
}

TEST(PrimitiveTriangleSoup, TrianglesAreStoredInTreeOrder) {
    const std::vector<Triangle> input = randomSoup(50, 7);
    for (Builder builder : kBuilders) {
        SCOPED_TRACE(builderName(builder));
        const TriangleSoup soup(input, treeSettings(2, builder));
        expectSoupTree(soup, input, 2, builder);
    }
}

TEST(PrimitiveTriangleSoup, GeometricNormalTurnsToTheVertexNormalsSide) {
    // Wound clockwise seen from +z ((p1 - p0) x (p2 - p0) = -z) but with file normals +z: the normals
    // say which side is outside, so a ray from +z arrives on the front.
    Triangle tri = makeTriangle({0, 0, 0}, {0, 1, 0}, {1, 0, 0}, 0);
    tri.n[0] = tri.n[1] = tri.n[2] = glm::vec3{0, 0, 1};
    const TriangleSoup soup(std::vector<Triangle>{tri}, treeSettings(1));
    SurfaceHit hit;
    ASSERT_TRUE(soup.intersect(makeRay({0.2f, 0.2f, 1.0f}, {0, 0, -1}), inf, hit));
    EXPECT_TRUE(hit.frontFace);
    expectVecNear(hit.geometricNormal, {0, 0, 1}, tol);
    expectVecNear(hit.shadingNormal, {0, 0, 1}, tol);
    ASSERT_TRUE(soup.intersect(makeRay({0.2f, 0.2f, -1.0f}, {0, 0, 1}), inf, hit));
    EXPECT_FALSE(hit.frontFace);
    expectVecNear(hit.geometricNormal, {0, 0, -1}, tol);
}

TEST(PrimitiveTriangleSoup, BackfaceCullingHidesTrianglesSeenFromBehind) {
    // Counter-clockwise from +z: the front faces +z.
    const std::vector<Triangle> input{makeTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0)};
    const TriangleSoup culled(input, treeSettings(1), true);
    const TriangleSoup plain(input, treeSettings(1), false);
    const Ray fromFront = makeRay({0.2f, 0.2f, 1.0f}, {0, 0, -1});
    const Ray fromBack = makeRay({0.2f, 0.2f, -1.0f}, {0, 0, 1});
    SurfaceHit hit;
    EXPECT_TRUE(culled.intersect(fromFront, inf, hit));
    EXPECT_TRUE(culled.occluded(fromFront, inf));
    EXPECT_FALSE(culled.intersect(fromBack, inf, hit));
    EXPECT_FALSE(culled.occluded(fromBack, inf));
    EXPECT_TRUE(plain.intersect(fromBack, inf, hit));
    EXPECT_TRUE(plain.occluded(fromBack, inf));
}

TEST(PrimitiveTriangleSoup, IndexedMeshWithoutNormalsOrUvs) {
    // The unit square in z = 0 as two triangles sharing the diagonal (0, 0)-(1, 1), materials 3 and 4.
    Mesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    mesh.materials = {3, 4};
    const TriangleSoup soup(mesh, treeSettings(1));
    EXPECT_EQ(soup.triangleCount(), 2u);
    SurfaceHit hit;
    // (0.25, 0.75) lies above the diagonal: the second triangle.
    ASSERT_TRUE(soup.intersect(makeRay({0.25f, 0.75f, 2.0f}, {0, 0, -1}), inf, hit));
    EXPECT_EQ(hit.materialIndex, 4);
    EXPECT_NEAR(hit.t, 2.0f, tol);
    expectVecNear(hit.geometricNormal, {0, 0, 1}, tol);
    expectVecNear(hit.shadingNormal, {0, 0, 1}, tol);  // no file normals: the geometric one
    EXPECT_TRUE(hit.frontFace);
    ASSERT_TRUE(soup.intersect(makeRay({0.75f, 0.25f, 2.0f}, {0, 0, -1}), inf, hit));
    EXPECT_EQ(hit.materialIndex, 3);
    EXPECT_FALSE(soup.intersect(makeRay({1.25f, 0.25f, 2.0f}, {0, 0, -1}), inf, hit));
}

TEST(PrimitiveTriangleSoup, MatchesBruteForceOnRandomSoupForEveryLeafSize) {
    const std::vector<Triangle> input = randomSoup(500, 12345);
    const std::vector<Ray> rays = randomRays(400, 777);
    for (Builder builder : kBuilders) {
        for (int leafSize : {1, 2, 4, 8, 64, 256}) {
            for (TriangleTest test : {TriangleTest::watertight, TriangleTest::mollerTrumbore}) {
                SCOPED_TRACE(std::string(builderName(builder)) + " maxLeafSize " + std::to_string(leafSize) +
                             (test == TriangleTest::watertight ? " watertight" : " Moller-Trumbore"));
                const TriangleSoup soup(input, treeSettings(leafSize, builder), false, test);
                expectSoupTree(soup, input, leafSize, builder);
                const int hits = expectMatchesBruteForce(soup, input, rays, true);
                // The rays aim into a cube dense with triangles: most hit, so the comparison is not vacuous.
                EXPECT_GT(hits, 200);
            }
        }
    }
}

TEST(PrimitiveTriangleSoup, EmptySoupNeverHitsAndTerminates) {
    const TriangleSoup soup(std::vector<Triangle>{}, treeSettings(4));
    SurfaceHit hit;
    EXPECT_EQ(soup.triangleCount(), 0u);
    EXPECT_TRUE(soup.parts().narrow.tree.nodes().empty());
    EXPECT_TRUE(soup.parts().wide.tree.nodes().empty());
    EXPECT_EQ(soup.parts().narrow.tree.rootCount() + soup.parts().wide.tree.rootCount(), 0u);
    EXPECT_TRUE(soup.worldBounds().empty());
    for (const Ray& ray : randomRays(20, 3)) {
        EXPECT_FALSE(soup.intersect(ray, inf, hit));
        EXPECT_FALSE(soup.occluded(ray, inf));
    }
}

TEST(PrimitiveTriangleSoup, SingleTriangleSoup) {
    const std::vector<Triangle> input{makeTriangle({-1, -1, 0}, {1, -1, 0}, {0, 1, 0}, 0)};
    for (int leafSize : {1, 4}) {
        const TriangleSoup soup(input, treeSettings(leafSize, Builder::sah));
        expectSoupTree(soup, input, leafSize, Builder::sah);
        // The binary root is a leaf, so the wide tree has no node: its root is that leaf.
        EXPECT_TRUE(soup.parts().narrow.tree.nodes().empty());
        EXPECT_TRUE(soup.parts().wide.tree.nodes().empty());
        EXPECT_EQ(soup.parts().narrow.tree.rootCount() + soup.parts().wide.tree.rootCount(), 1u);
        SurfaceHit hit;
        ASSERT_TRUE(soup.intersect(makeRay({0, 0, 3}, {0, 0, -1}), inf, hit));
        EXPECT_NEAR(hit.t, 3.0f, tol);
        EXPECT_FALSE(soup.intersect(makeRay({0.9f, 0.9f, 3}, {0, 0, -1}), inf, hit));
        expectMatchesBruteForce(soup, input, randomRays(100, 11), true);
    }
}

TEST(PrimitiveTriangleSoup, IdenticalTrianglesTerminateAndHit) {
    // 100 copies of one triangle: every centroid coincides, so the midpoint split cannot separate
    // them and the builder must fall back to halving the range.
    std::vector<Triangle> input;
    for (int i = 0; i < 100; ++i) {
        input.push_back(makeTriangle({-1, -1, 0.5f}, {1, -1, 0.5f}, {0, 1, 0.5f}, i));
    }
    for (Builder builder : kBuilders) {
      for (int leafSize : {1, 2, 4, 8, 64, 256}) {
        SCOPED_TRACE(std::string(builderName(builder)) + " maxLeafSize " + std::to_string(leafSize));
        const TriangleSoup soup(input, treeSettings(leafSize, builder));
        const int depth = expectSoupTree(soup, input, leafSize, builder);
        // Halving 100 down to leaves of 1 needs ceil(log2 100) + 1 = 8 levels; never a list.
        EXPECT_LE(depth, 8);
        SurfaceHit hit;
        ASSERT_TRUE(soup.intersect(makeRay({0, 0, 2}, {0, 0, -1}), inf, hit));
        EXPECT_NEAR(hit.t, 1.5f, tol);
        EXPECT_TRUE(soup.occluded(makeRay({0, 0, 2}, {0, 0, -1}), inf));
        EXPECT_FALSE(soup.occluded(makeRay({0, 0, 2}, {0, 0, -1}), 1.4f));
        EXPECT_FALSE(soup.intersect(makeRay({0, 0, 2}, {0, 0, 1}), inf, hit));
        expectMatchesBruteForce(soup, input, randomRays(100, 5), false);
      }
    }
}

TEST(PrimitiveTriangleSoup, DistinctTrianglesWithSharedBoxCenterMatchBruteForce) {
    // Different triangles whose boxes are all exactly [-1, 1]^3 (so all box centers, which the
    // builder splits on, coincide): p0 = (-1, -1, a), p1 = (1, b, -1), p2 = (c, 1, 1).
    std::mt19937 rng(99);
    std::uniform_real_distribution<float> coordinate(-1.0f, 1.0f);
    std::vector<Triangle> input;
    for (int i = 0; i < 100; ++i) {
        const float a = coordinate(rng);
        const float b = coordinate(rng);
        const float c = coordinate(rng);
        input.push_back(makeTriangle({-1, -1, a}, {1, b, -1}, {c, 1, 1}, i));
    }
    for (Builder builder : kBuilders) {
        for (int leafSize : {1, 3, 8}) {
            SCOPED_TRACE(std::string(builderName(builder)) + " maxLeafSize " + std::to_string(leafSize));
            const TriangleSoup soup(input, treeSettings(leafSize, builder));
            expectSoupTree(soup, input, leafSize, builder);
            EXPECT_GT(expectMatchesBruteForce(soup, input, randomRays(200, 21), true), 50);
        }
    }
}

TEST(PrimitiveTriangleSoup, FlatAxisAlignedSoupMatchesBruteForce) {
    // A 20 x 20 grid of cells in the plane z = 0.5, two triangles per cell: every box has zero
    // thickness in z, so the slab test divides a zero-width interval.
    std::vector<Triangle> input;
    int index = 0;
    for (int j = 0; j < 20; ++j) {
        for (int i = 0; i < 20; ++i) {
            const float x0 = -1.0f + 0.1f * static_cast<float>(i);
            const float y0 = -1.0f + 0.1f * static_cast<float>(j);
            const float x1 = x0 + 0.1f;
            const float y1 = y0 + 0.1f;
            input.push_back(makeTriangle({x0, y0, 0.5f}, {x1, y0, 0.5f}, {x1, y1, 0.5f}, index++));
            input.push_back(makeTriangle({x0, y0, 0.5f}, {x1, y1, 0.5f}, {x0, y1, 0.5f}, index++));
        }
    }
    const std::vector<Ray> rays = randomRays(300, 31);
    for (const auto& [builder, leafSize] : std::vector<std::pair<Builder, int>>{
             {Builder::midpoint, 1}, {Builder::midpoint, 2}, {Builder::midpoint, 4}, {Builder::midpoint, 8},
             {Builder::midpoint, 64}, {Builder::midpoint, 256}, {Builder::sah, 1}, {Builder::sah, 4},
             {Builder::sah, 256}}) {
        SCOPED_TRACE(std::string(builderName(builder)) + " maxLeafSize " + std::to_string(leafSize));
        const TriangleSoup soup(input, treeSettings(leafSize, builder));
        expectSoupTree(soup, input, leafSize, builder);
        // Neighbouring triangles share edges, so a ray exactly on an edge could tie; random rays
        // don't, but the check stays on "a triangle that is really hit at the closest t".
        EXPECT_GT(expectMatchesBruteForce(soup, input, rays, false), 50);
        // Rays lying in the soup's plane (d.z = +0 or -0, origin on the plane) hit nothing and end.
        SurfaceHit hit;
        EXPECT_FALSE(soup.intersect(makeRay({-2, 0.03f, 0.5f}, {1, 0.1f, 0}), inf, hit));
        EXPECT_FALSE(soup.intersect(makeRay({2, 0.03f, 0.5f}, {-1, 0.1f, -0.0f}), inf, hit));
        EXPECT_FALSE(soup.occluded(makeRay({0, 0, 0.5f}, {0, 1, 0}), inf));
        // A vertical ray through a cell interior hits at exactly the plane.
        ASSERT_TRUE(soup.intersect(makeRay({0.33f, 0.27f, 2.0f}, {0, 0, -1}), inf, hit));
        EXPECT_NEAR(hit.t, 1.5f, tol);
    }
}

TEST(PrimitiveTriangleSoup, DeepTreeSpillsTraversalStackAndStaysCorrect) {
    // Triangles in the planes x = 2.1^k, k = 0 .. 79: the centroid box's midpoint always separates
    // only the farthest one, so the midpoint builder makes a chain 80 levels deep, deeper than
    // the traversal's fixed 64-entry stack. All but the last triangle are the half z <= y of the
    // square [-1, 1]^2 in (y, z); the last is the other half. A ray along +x at (y, z) = (-0.5, 0.5)
    // enters every box (pushing the far sibling at every level), misses every triangle but the last.
    std::vector<Triangle> input;
    const int count = 80;
    for (int k = 0; k < count; ++k) {
        const float x = static_cast<float>(std::pow(2.1, k));
        if (k + 1 < count) {
            input.push_back(makeTriangle({x, -1, -1}, {x, 1, -1}, {x, 1, 1}, k));
        } else {
            input.push_back(makeTriangle({x, -1, -1}, {x, 1, 1}, {x, -1, 1}, k));
        }
    }
    const TriangleSoup soup(input, treeSettings(1, Builder::midpoint));
    const int depth = expectSoupTree(soup, input, 1, Builder::midpoint);
    ASSERT_GT(depth, 64) << "the soup no longer builds a deep tree; the test would not reach the overflow";

    const Ray farRay = makeRay({-1, -0.5f, 0.5f}, {1, 0, 0});
    const BruteHit expectedFar = bruteForce(input, farRay, inf);
    ASSERT_TRUE(expectedFar.hit);
    ASSERT_EQ(expectedFar.index, count - 1);
    SurfaceHit hit;
    ASSERT_TRUE(soup.intersect(farRay, inf, hit));
    EXPECT_EQ(hit.materialIndex, count - 1);
    EXPECT_FLOAT_EQ(hit.t, expectedFar.t);
    EXPECT_TRUE(soup.occluded(farRay, inf));

    // In the other half every triangle is hit; the closest is the first plane x = 1, t = 2.
    const Ray nearRay = makeRay({-1, 0.5f, -0.5f}, {1, 0, 0});
    ASSERT_TRUE(soup.intersect(nearRay, inf, hit));
    EXPECT_EQ(hit.materialIndex, 0);
    EXPECT_NEAR(hit.t, 2.0f, tol);
}

TEST(PrimitiveAABBoxTree, InvariantsHoldForRandomBoxes) {
    std::mt19937 rng(4242);
    std::uniform_real_distribution<float> coordinate(-10.0f, 10.0f);
    std::uniform_real_distribution<float> size(0.0f, 2.0f);
    std::vector<AABB> boxes;
    for (int i = 0; i < 1000; ++i) {
        const glm::vec3 lo{coordinate(rng), coordinate(rng), coordinate(rng)};
        boxes.push_back({lo, lo + glm::vec3{size(rng), size(rng), size(rng)}});
    }
    for (Builder builder : kBuilders) {
      for (int leafSize : {1, 2, 4, 8, 64, 256, 2000}) {
        SCOPED_TRACE(std::string(builderName(builder)) + " maxLeafSize " + std::to_string(leafSize));
        AABBoxTree tree;
        tree.build(boxes, leafSize, builder);
        const int depth = expectTreeInvariants(tree, boxes, leafSize);
        EXPECT_LE(depth, 40);  // uniformly spread boxes give a roughly balanced tree
        // Inner nodes hold exactly two children, so the node count is 2 * leaves - 1, plus the
        // padding node.
        std::size_t leaves = 0;
        for (const auto& node : tree.nodes()) {
            leaves += node.isLeaf() ? 1 : 0;
        }
        EXPECT_EQ(tree.nodes().size(), 2 * leaves);
      }
    }
}

TEST(PrimitiveAABBoxTree, SahCostOfHandBuiltTrees) {
    constexpr float traversal = AABBoxTree::traversalCost;
    constexpr float intersection = AABBoxTree::intersectionCost;
    // One box: a single leaf, cost = area / root area * count * intersection = intersection.
    AABBoxTree single;
    single.build({AABB{glm::vec3(0.0f), glm::vec3(1.0f)}}, 4);
    EXPECT_NEAR(single.sahCost(), intersection, 1e-6f);
    // Unit cubes at x = 0 and x = 9 with leaves of one: the root [0, 10] x [0, 1]^2 has area
    // 2 (10 + 1 + 10) = 42 and each leaf 6, so cost = traversal (root) + intersection * 2 * 6 / 42.
    const std::vector<AABB> two{AABB{{0, 0, 0}, {1, 1, 1}}, AABB{{9, 0, 0}, {10, 1, 1}}};
    const float splitCost = traversal + intersection * 12.0f / 42.0f;
    for (Builder builder : kBuilders) {
        AABBoxTree tree;
        tree.build(two, 1, builder);
        ASSERT_EQ(tree.nodes().size(), 4u);  // root, padding, two leaves
        EXPECT_NEAR(tree.sahCost(), splitCost, 1e-6f);
    }
    // With room for both in one leaf, SAH splits them exactly when the split is cheaper than a
    // leaf of two.
    AABBoxTree sah;
    sah.build(two, 4, Builder::sah);
    const float leafCost = 2.0f * intersection;
    EXPECT_EQ(sah.nodes().size(), splitCost < leafCost ? 4u : 2u);
    EXPECT_NEAR(sah.sahCost(), std::min(splitCost, leafCost), 1e-6f);
}

namespace {

// The primitives under `node`: its own count for a leaf, its children's sum otherwise.
std::uint32_t subtreePrimitives(const AABBoxTree& tree, std::uint32_t node) {
    const AABBoxTree::Node& n = tree.nodes()[node];
    return n.isLeaf() ? n.primitiveCount
                      : subtreePrimitives(tree, n.firstChildOrPrimitive) + subtreePrimitives(tree, n.firstChildOrPrimitive + 1);
}

}  // namespace

// Every split the SAH builder made is the one its sweep priced: the cost recomputed from the built
// children (their boxes and the primitives under them) equals the cost the sweep predicted for the
// chosen bin boundary. A partition that put a bin on the wrong side, or children built from other
// primitives than the ones the sweep counted, gives children of another area or count.
TEST(PrimitiveAABBoxTree, EverySahSplitHasTheChildrenItsSweepPriced) {
    constexpr float traversal = AABBoxTree::traversalCost;
    constexpr float intersection = AABBoxTree::intersectionCost;
    std::mt19937 rng(1907);
    std::uniform_real_distribution<float> coordinate(-10.0f, 10.0f);
    std::uniform_real_distribution<float> size(0.0f, 1.5f);
    std::uniform_int_distribution<int> cluster(0, 3);
    const auto boxesOf = [&](int count) {
        std::vector<AABB> boxes;
        for (int i = 0; i < count; ++i) {
            // Four clusters of different spread, so that the best boundaries fall in different bins.
            const float spread = 0.2f + 0.3f * static_cast<float>(cluster(rng));
            const glm::vec3 lo = spread * glm::vec3{coordinate(rng), coordinate(rng), coordinate(rng)};
            boxes.push_back({lo, lo + glm::vec3{size(rng), size(rng), size(rng)}});
        }
        return boxes;
    };
    // 20000 boxes also take the builder's parallel (OpenMP task) path.
    for (const int count : {2, 3, 17, 500, 20000}) {
        const std::vector<AABB> boxes = boxesOf(count);
        for (const int leafSize : {1, 4, 8}) {
            SCOPED_TRACE(std::to_string(count) + " boxes, maxLeafSize " + std::to_string(leafSize));
            AABBoxTree tree;
            std::vector<float> predicted;
            tree.build(boxes, leafSize, Builder::sah, &predicted);
            ASSERT_EQ(predicted.size(), tree.nodes().size());
            std::size_t inner = 0;
            std::size_t priced = 0;
            for (std::uint32_t i = 0; i < tree.nodes().size(); ++i) {
                const AABBoxTree::Node& node = tree.nodes()[i];
                if (i == AABBoxTree::paddingNode || node.isLeaf()) {
                    EXPECT_TRUE(std::isnan(predicted[i])) << "node " << i;
                    continue;
                }
                ++inner;
                if (std::isnan(predicted[i])) {
                    continue;  // halved by count: no sweep priced it
                }
                ++priced;
                const auto area = [&](std::uint32_t n) {
                    return AABB{tree.nodes()[n].boundsMin, tree.nodes()[n].boundsMax}.surfaceArea();
                };
                const std::uint32_t left = node.firstChildOrPrimitive;
                const double built =
                    traversal + intersection *
                                    (static_cast<double>(area(left)) * subtreePrimitives(tree, left) +
                                     static_cast<double>(area(left + 1)) * subtreePrimitives(tree, left + 1)) /
                                    static_cast<double>(area(i));
                EXPECT_NEAR(built, predicted[i], 1e-5 * built) << "node " << i;
            }
            // Random boxes have distinct centroids: the sweep chose every split.
            EXPECT_EQ(priced, inner);
            if (count > leafSize) {
                EXPECT_GT(inner, 0u);
            }
        }
    }
    // The midpoint builder has no sweep: nothing is priced.
    AABBoxTree midpoint;
    std::vector<float> predicted;
    midpoint.build(boxesOf(100), 4, Builder::midpoint, &predicted);
    ASSERT_EQ(predicted.size(), midpoint.nodes().size());
    EXPECT_TRUE(std::all_of(predicted.begin(), predicted.end(), [](float c) { return std::isnan(c); }));
}

// The leaf size is a cap, not a target: a node that would fit in one leaf is still split when the
// SAH prices a split below the leaf. Eight unit cubes 10 apart along x, with room for all eight in
// one leaf: the leaf costs 8 * intersectionCost = 4, while halving them costs
// 1 + 0.5 * (126 * 4 + 126 * 4) / 286 = 2.76 (box areas 2 (31 + 31 + 1) and 2 (71 + 71 + 1)).
TEST(PrimitiveAABBoxTree, SahSplitsANodeThatFitsInALeafWhenASplitIsCheaper) {
    std::vector<AABB> cubes;
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 lo(10.0f * static_cast<float>(i), 0.0f, 0.0f);
        cubes.push_back({lo, lo + glm::vec3(1.0f)});
    }
    AABBoxTree tree;
    std::vector<float> predicted;
    tree.build(cubes, 8, Builder::sah, &predicted);
    ASSERT_FALSE(tree.nodes()[0].isLeaf()) << "eight far-apart cubes were kept in one leaf";
    const float leafCost = 8.0f * AABBoxTree::intersectionCost;
    EXPECT_LT(predicted[0], leafCost);
    EXPECT_LE(predicted[0], 1.0f + 0.5f * (126.0f * 4.0f + 126.0f * 4.0f) / 286.0f + 1e-5f);
    EXPECT_LT(tree.sahCost(), leafCost);
}

TEST(PrimitiveAABBoxTree, SahBeatsMidpointOnClusteredBoxes) {
    // Two dense clusters and one far outlier: the midpoint plane of the centroid bounds falls in
    // empty space near the outlier, while SAH cuts between the clusters.
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> jitter(0.0f, 1.0f);
    std::vector<AABB> boxes;
    for (int i = 0; i < 400; ++i) {
        const float base = i % 2 == 0 ? 0.0f : 5.0f;
        const glm::vec3 lo{base + jitter(rng), jitter(rng), jitter(rng)};
        boxes.push_back({lo, lo + glm::vec3(0.05f)});
    }
    boxes.push_back({glm::vec3{100, 0, 0}, glm::vec3{100.05f, 0.05f, 0.05f}});
    AABBoxTree midpoint;
    AABBoxTree sah;
    midpoint.build(boxes, 4, Builder::midpoint);
    sah.build(boxes, 4, Builder::sah);
    expectTreeInvariants(midpoint, boxes, 4);
    expectTreeInvariants(sah, boxes, 4);
    EXPECT_LT(sah.sahCost(), midpoint.sahCost());
}

TEST(PrimitiveAABBoxTree, RebuildReplacesPreviousTree) {
    AABBoxTree tree;
    std::vector<AABB> boxes(10, AABB{glm::vec3(0.0f), glm::vec3(1.0f)});
    tree.build(boxes, 1);
    tree.build({}, 1);
    EXPECT_TRUE(tree.nodes().empty());
    EXPECT_TRUE(tree.primitiveOrder().empty());
    tree.build({boxes[0]}, 1);
    EXPECT_EQ(tree.nodes().size(), 2u);
}

// ------------------------------------------------------------------------------------------------
// AABB
// ------------------------------------------------------------------------------------------------

namespace {
bool boxHit(const AABB& box, const Ray& ray, float tMax, float& tNear) {
    return box.intersect(ray, 1.0f / ray.direction, tMax, tNear);
}
}  // namespace

TEST(PrimitiveAABB, DefaultIsEmptyAndGrowingByAPointGivesThePoint) {
    AABB box;
    EXPECT_TRUE(box.empty());
    EXPECT_FALSE(box.bounded());
    EXPECT_EQ(box.surfaceArea(), 0.0f);
    box.grow(glm::vec3{1, 2, 3});
    EXPECT_FALSE(box.empty());
    EXPECT_TRUE(box.bounded());
    expectVecNear(box.min, {1, 2, 3}, 0.0f);
    expectVecNear(box.max, {1, 2, 3}, 0.0f);
    box.grow(AABB{});  // growing by an empty box changes nothing
    expectVecNear(box.min, {1, 2, 3}, 0.0f);
    expectVecNear(box.max, {1, 2, 3}, 0.0f);
}

TEST(PrimitiveAABB, ExtentSurfaceAreaCenterAndLongestAxis) {
    const AABB box{{0, 0, 0}, {1, 3, 2}};
    expectVecNear(box.extent(), {1, 3, 2}, 0.0f);
    expectVecNear(box.center(), {0.5f, 1.5f, 1.0f}, 0.0f);
    EXPECT_EQ(box.surfaceArea(), 2.0f * (3.0f + 6.0f + 2.0f));  // 2 (xy + yz + zx) = 22
    EXPECT_EQ(box.longestAxis(), 1);
    EXPECT_EQ((AABB{{0, 0, 0}, {1, 1, 5}}).longestAxis(), 2);
    EXPECT_EQ((AABB{{0, 0, 0}, {4, 1, 1}}).longestAxis(), 0);
}

TEST(PrimitiveAABB, IntersectGivesEntryDistance) {
    const AABB box{{-1, -1, -1}, {1, 1, 1}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, makeRay({-5, 0, 0}, {1, 0, 0}), inf, tNear));
    EXPECT_NEAR(tNear, 4.0f, tol);
    // Diagonal into the corner region: entry at x = -1 after 4 units of x, t = 4 sqrt 3 ... but y, z
    // enter at the same time; from (-5, -5, -5) along (1, 1, 1) / sqrt 3, t = 4 sqrt 3.
    ASSERT_TRUE(boxHit(box, makeRay({-5, -5, -5}, {1, 1, 1}), inf, tNear));
    EXPECT_NEAR(tNear, 4.0f * std::sqrt(3.0f), 1e-4f);
}

TEST(PrimitiveAABB, IntersectFromInsideGivesZeroEntry) {
    const AABB box{{-1, -1, -1}, {1, 1, 1}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, makeRay({0.2f, 0.3f, 0.4f}, {0.3f, -1.0f, 0.2f}), inf, tNear));
    EXPECT_EQ(tNear, 0.0f);
}

TEST(PrimitiveAABB, IntersectRespectsTMaxAndMissesBehind) {
    const AABB box{{-1, -1, -1}, {1, 1, 1}};
    float tNear = 0.0f;
    EXPECT_FALSE(boxHit(box, makeRay({-5, 0, 0}, {1, 0, 0}), 3.9f, tNear));
    EXPECT_TRUE(boxHit(box, makeRay({-5, 0, 0}, {1, 0, 0}), 4.1f, tNear));
    EXPECT_FALSE(boxHit(box, makeRay({-5, 0, 0}, {-1, 0, 0}), inf, tNear));
    EXPECT_FALSE(boxHit(box, makeRay({-5, 2, 0}, {1, 0, 0}), inf, tNear));  // passes above
}

TEST(PrimitiveAABB, ZeroDirectionComponentOutsideSlabMisses) {
    const AABB box{{0, 0, 0}, {1, 1, 1}};
    float tNear = 0.0f;
    // d.x = 0 with origin x = 2 outside [0, 1]: the x slab is (-inf, -inf) after 1/0 = inf.
    EXPECT_FALSE(boxHit(box, {{2.0f, 0.5f, -1.0f}, {0.0f, 0.0f, 1.0f}}, inf, tNear));
    EXPECT_FALSE(boxHit(box, {{-0.5f, 0.5f, -1.0f}, {-0.0f, 0.0f, 1.0f}}, inf, tNear));
}

TEST(PrimitiveAABB, ZeroDirectionComponentInsideSlabHits) {
    const AABB box{{0, 0, 0}, {1, 1, 1}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, {{0.5f, 0.5f, -1.0f}, {0.0f, 0.0f, 1.0f}}, inf, tNear));
    EXPECT_NEAR(tNear, 1.0f, tol);
    ASSERT_TRUE(boxHit(box, {{0.5f, 0.5f, -1.0f}, {-0.0f, -0.0f, 1.0f}}, inf, tNear));
    EXPECT_NEAR(tNear, 1.0f, tol);
}

// A ray whose direction has a zero component and whose origin lies exactly on one of the box's
// planes for that axis runs along a face of the box: it lies in the closed slab for every t and must
// not be culled by that axis. Each ray below runs in a face (or edge) and enters through z = 0 at t = 1.

TEST(PrimitiveAABB, OriginOnMinFaceWithPositiveZeroDirectionIsNoFalseMiss) {
    const AABB box{{0, 0, 0}, {1, 1, 1}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, {{0.0f, 0.5f, -1.0f}, {0.0f, 0.0f, 1.0f}}, inf, tNear));
    EXPECT_FALSE(std::isnan(tNear));
    EXPECT_NEAR(tNear, 1.0f, tol);
}

TEST(PrimitiveAABB, OriginOnMaxFaceWithNegativeZeroDirectionIsNoFalseMiss) {
    const AABB box{{0, 0, 0}, {1, 1, 1}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, {{1.0f, 0.5f, -1.0f}, {-0.0f, 0.0f, 1.0f}}, inf, tNear));
    EXPECT_FALSE(std::isnan(tNear));
    EXPECT_NEAR(tNear, 1.0f, tol);
}

TEST(PrimitiveAABB, OriginOnMaxFaceWithPositiveZeroDirectionIsNoFalseMiss) {
    const AABB box{{0, 0, 0}, {1, 1, 1}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, {{1.0f, 0.5f, -1.0f}, {0.0f, 0.0f, 1.0f}}, inf, tNear));
    EXPECT_NEAR(tNear, 1.0f, tol);
    // On an edge (x on max, y on min).
    ASSERT_TRUE(boxHit(box, {{1.0f, 0.0f, -1.0f}, {0.0f, 0.0f, 1.0f}}, inf, tNear));
    EXPECT_NEAR(tNear, 1.0f, tol);
}

TEST(PrimitiveAABB, OriginOnMinFaceWithNegativeZeroDirectionIsNoFalseMiss) {
    // d.x = -0.0 is what a negated or reflected direction easily produces.
    const AABB box{{0, 0, 0}, {1, 1, 1}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, {{0.0f, 0.5f, -1.0f}, {-0.0f, 0.0f, 1.0f}}, inf, tNear));
    EXPECT_NEAR(tNear, 1.0f, tol);
}

TEST(PrimitiveAABB, RayInPlaneOfFlatBoxIsNoFalseMiss) {
    const AABB box{{0, 0, 0.5f}, {1, 1, 0.5f}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, {{-1.0f, 0.5f, 0.5f}, {1.0f, 0.0f, 0.0f}}, inf, tNear));
    EXPECT_NEAR(tNear, 1.0f, tol);
}

TEST(PrimitiveTriangleSoup, RayAlongBoxFaceFindsTheEdgeHitMollerTrumboreReports) {
    // The triangle (1, -1, 0), (1, 1, 0), (0, 0, 1) has its edge p0-p1 in the plane x = 1, the max
    // face of its box. The ray from (1, 0, -1) along +z (d.x = +0) crosses that edge at (1, 0, 0):
    // Möller-Trumbore gives u = 0.5, v = 0 exactly (edges are inclusive), t = 1.
    const std::vector<Triangle> input{makeTriangle({1, -1, 0}, {1, 1, 0}, {0, 0, 1}, 0)};
    const Ray ray{{1.0f, 0.0f, -1.0f}, {0.0f, 0.0f, 1.0f}};
    float t = 0, b1 = 0, b2 = 0;
    ASSERT_TRUE(intersectMollerTrumbore(ray, input[0].p[0], input[0].p[1], input[0].p[2], inf, t, b1, b2));
    EXPECT_EQ(t, 1.0f);
    const TriangleSoup soup(input, treeSettings(1));
    SurfaceHit hit;
    ASSERT_TRUE(soup.intersect(ray, inf, hit));
    EXPECT_EQ(hit.t, 1.0f);
    EXPECT_TRUE(soup.occluded(ray, inf));
}

TEST(PrimitiveAABB, RandomRaysAgreeWithPointSampling) {
    // A ray the slab test accepts really passes through the box at tNear (to rounding), and a ray
    // whose midpoint of a found segment is inside the box is never rejected.
    const AABB box{{-1.0f, -0.5f, 0.25f}, {2.0f, 0.5f, 1.5f}};
    std::mt19937 rng(6);
    std::normal_distribution<float> gaussian(0.0f, 1.0f);
    std::uniform_real_distribution<float> inside(0.0f, 1.0f);
    for (int i = 0; i < 1000; ++i) {
        const glm::vec3 target = box.min + box.extent() * glm::vec3{inside(rng), inside(rng), inside(rng)};
        const glm::vec3 origin = 5.0f * glm::vec3{gaussian(rng), gaussian(rng), gaussian(rng)};
        const Ray ray = makeRay(origin, target - origin);
        float tNear = -1.0f;
        // The ray passes through `target`, inside the box: it must be accepted, entering before it.
        ASSERT_TRUE(boxHit(box, ray, inf, tNear)) << i;
        EXPECT_LE(tNear, glm::length(target - origin) * (1.0f + 1e-5f)) << i;
        const glm::vec3 entry = ray.at(tNear);
        const float slack = 1e-4f;  // ~10 ULPs at the scene scale of 10
        EXPECT_TRUE(entry.x >= box.min.x - slack && entry.x <= box.max.x + slack &&
                    entry.y >= box.min.y - slack && entry.y <= box.max.y + slack &&
                    entry.z >= box.min.z - slack && entry.z <= box.max.z + slack)
            << i;
    }
}

TEST(PrimitiveAABB, FlatBoxIsHitByCrossingRay) {
    // Zero thickness in z, as the box of an axis-aligned triangle.
    const AABB box{{0, 0, 0.5f}, {1, 1, 0.5f}};
    float tNear = -1.0f;
    ASSERT_TRUE(boxHit(box, makeRay({0.5f, 0.5f, 2.0f}, {0, 0, -1}), inf, tNear));
    EXPECT_NEAR(tNear, 1.5f, tol);
    ASSERT_TRUE(boxHit(box, makeRay({-1.0f, 0.25f, 1.5f}, {1.5f, 0.0f, -1.0f}), inf, tNear));
    EXPECT_NEAR(tNear, std::sqrt(1.5f * 1.5f + 1.0f), tol);  // reaches (0.5, 0.25, 0.5)
    // Crossing the plane beside the box misses.
    EXPECT_FALSE(boxHit(box, makeRay({1.5f, 0.5f, 2.0f}, {0, 0, -1}), inf, tNear));
}

// ------------------------------------------------------------------------------------------------
// Transform
// ------------------------------------------------------------------------------------------------

namespace {

// Rays from a sphere of radius `distance` around `center` aimed at points within `spread` of it.
std::vector<Ray> raysToward(const glm::vec3& center, float distance, float spread, std::size_t count,
                            std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> gaussian(0.0f, 1.0f);
    std::uniform_real_distribution<float> offset(-spread, spread);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < count; ++i) {
        const glm::vec3 away{gaussian(rng), gaussian(rng), gaussian(rng)};
        const glm::vec3 origin = center + distance * glm::normalize(away);
        const glm::vec3 target = center + glm::vec3{offset(rng), offset(rng), offset(rng)};
        rays.push_back(makeRay(origin, target - origin));
    }
    return rays;
}

void expectSameHits(const Object& transformed, const Object& reference, const std::vector<Ray>& rays,
                    float tolerance) {
    int hits = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        SurfaceHit a;
        SurfaceHit b;
        const bool hitA = transformed.intersect(rays[i], inf, a);
        const bool hitB = reference.intersect(rays[i], inf, b);
        // Random rays graze within rounding of the silhouette with negligible probability.
        ASSERT_EQ(hitA, hitB) << "ray " << i;
        EXPECT_EQ(transformed.occluded(rays[i], inf), hitB) << "ray " << i;
        if (!hitA) {
            continue;
        }
        ++hits;
        EXPECT_NEAR(a.t, b.t, tolerance) << "ray " << i;
        expectVecNear(a.point, b.point, tolerance);
        expectVecNear(a.geometricNormal, b.geometricNormal, tolerance);
        expectVecNear(a.shadingNormal, b.shadingNormal, tolerance);
        EXPECT_EQ(a.frontFace, b.frontFace);
    }
    EXPECT_GT(hits, static_cast<int>(rays.size()) / 4);
}

}  // namespace

TEST(PrimitiveTransform, TranslatedUniformlyScaledSphereMatchesEquivalentSphere) {
    // Unit sphere scaled by 2.5 and moved to (1, -2, 3) is the sphere of radius 2.5 at (1, -2, 3).
    Sphere transformed({0.0f, 0.0f, 0.0f}, 1.0f);
    transformed.setTransform(Transform::fromComponents({1, -2, 3}, {0, 0, 0}, glm::vec3(2.5f)));
    const Sphere reference({1.0f, -2.0f, 3.0f}, 2.5f);
    // Scene scale ~10 (ray origins 8 from the center): 1e-4 is about 10 ULPs at 10 through the
    // inverse matrix, the local intersection and the forward matrix.
    expectSameHits(transformed, reference, raysToward({1, -2, 3}, 8.0f, 2.0f, 200, 1), 1e-4f);
    // And from inside (far root, back face).
    expectSameHits(transformed, reference, raysToward({1, -2, 3}, 1.0f, 0.5f, 50, 2), 1e-4f);
}

TEST(PrimitiveTransform, RotatedSphereMatchesUnrotatedSphere) {
    // A rotation about the center leaves a sphere's hits (not its uv) unchanged.
    Sphere transformed({0.0f, 0.0f, 0.0f}, 1.5f);
    transformed.setTransform(Transform::fromComponents({0.5f, 0.5f, 0.5f}, {30, 45, 60}, glm::vec3(1.0f)));
    const Sphere reference({0.5f, 0.5f, 0.5f}, 1.5f);
    expectSameHits(transformed, reference, raysToward({0.5f, 0.5f, 0.5f}, 6.0f, 1.5f, 200, 3), 1e-4f);
}

TEST(PrimitiveTransform, HitDistanceIsInWorldUnitsAndTMaxIsWorld) {
    // Scaled by 2 the unit sphere has world radius 2: from z = 10 the hit is at world t = 8 (local
    // space sees a ray of speed 0.5 and the same t).
    Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    sphere.setTransform(Transform::fromComponents({0, 0, 0}, {0, 0, 0}, glm::vec3(2.0f)));
    const Ray ray = makeRay({0, 0, 10}, {0, 0, -1});
    SurfaceHit hit;
    ASSERT_TRUE(sphere.intersect(ray, inf, hit));
    EXPECT_NEAR(hit.t, 8.0f, tol);
    expectVecNear(hit.point, {0, 0, 2}, tol);
    expectUnit(hit.geometricNormal);
    EXPECT_FALSE(sphere.intersect(ray, 7.9f, hit));
    EXPECT_FALSE(sphere.occluded(ray, 7.9f));
    EXPECT_TRUE(sphere.occluded(ray, 8.1f));
}

TEST(PrimitiveTransform, NonUniformScaleUsesInverseTransposeNormal) {
    // Scale (2, 1, 1): the ellipsoid x^2 / 4 + y^2 + z^2 = 1. From (1, 0, 5) along -z it is hit at
    // z = sqrt(1 - 1/4) = 0.8660254, t = 5 - 0.8660254 = 4.1339746. The analytic normal is the
    // gradient (x / 4, y, z) = (0.25, 0, 0.8660254), normalized (0.2773501, 0, 0.9607689). (Carrying
    // the local normal (0.5, 0, 0.866) forward by the matrix would give (0.756, 0, 0.655) instead.)
    Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    sphere.setTransform(Transform::fromComponents({0, 0, 0}, {0, 0, 0}, {2, 1, 1}));
    SurfaceHit hit;
    ASSERT_TRUE(sphere.intersect(makeRay({1, 0, 5}, {0, 0, -1}), inf, hit));
    const float z = std::sqrt(0.75f);
    EXPECT_NEAR(hit.t, 5.0f - z, tol);
    expectVecNear(hit.point, {1.0f, 0.0f, z}, tol);
    expectVecNear(hit.geometricNormal, glm::normalize(glm::vec3{0.25f, 0.0f, z}), tol);
    expectVecNear(hit.shadingNormal, glm::normalize(glm::vec3{0.25f, 0.0f, z}), tol);
    expectUnit(hit.geometricNormal);
}

namespace {

void expectSameBits(const glm::vec3& a, const glm::vec3& b, const std::string& what) {
    for (int axis = 0; axis < 3; ++axis) {
        EXPECT_EQ(bits(a[axis]), bits(b[axis])) << what << ", axis " << axis << ": " << a[axis] << " against " << b[axis];
    }
}

}  // namespace

TEST(PrimitiveTransform, MapsGiveTheBitsOfGlmsProducts) {
    // Transform's inline maps write GLM's matrix products out coordinate by coordinate; each must round
    // as GLM's product does (signed zeros included), or a transformed mesh's rays and hits would
    // change. The first transform is Cornell-Water's (translate and uniform scale, so the matrices
    // hold exact zeros), the others random; every fourth vector has an exact -0 and +0 component.
    Random random(2026, 15);
    const auto uniform = [&](float low, float high) { return low + (high - low) * random.nextFloat(); };
    for (int k = 0; k < 40; ++k) {
        const glm::vec3 translate = k == 0 ? glm::vec3(0.0f, 1.0f, 0.0f) : tessera::testing::randomPoint(random, 10.0f);
        const glm::vec3 rotate = k == 0 ? glm::vec3(0.0f) : tessera::testing::randomPoint(random, 180.0f);
        const glm::vec3 scale = k == 0 ? glm::vec3(2.0f)
                                       : glm::vec3(uniform(0.25f, 4.0f), uniform(0.25f, 4.0f), -uniform(0.25f, 4.0f));
        const Transform transform = Transform::fromComponents(translate, rotate, scale);
        ASSERT_FALSE(transform.isIdentity());
        const glm::mat4& m = transform.worldFromLocal();
        const glm::mat4 inverse = glm::inverse(m);
        const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(m)));
        for (int i = 0; i < 25; ++i) {
            const glm::vec3 p = tessera::testing::randomPoint(random, 5.0f);
            glm::vec3 v = tessera::testing::randomPoint(random, 1.0f);
            if (i % 4 == 0) {
                v.x = -0.0f;
                v.z = 0.0f;
            }
            const std::string where = "transform " + std::to_string(k) + ", vector " + std::to_string(i);
            expectSameBits(transform.pointToWorld(p), glm::vec3(m * glm::vec4(p, 1.0f)), "pointToWorld, " + where);
            expectSameBits(transform.vectorToWorld(v), glm::mat3(m) * v, "vectorToWorld, " + where);
            expectSameBits(transform.normalToWorld(v), glm::normalize(normalMatrix * v), "normalToWorld, " + where);
            const Ray local = transform.toLocal({p, v});
            expectSameBits(local.origin, glm::vec3(inverse * glm::vec4(p, 1.0f)), "toLocal origin, " + where);
            expectSameBits(local.direction, glm::mat3(inverse) * v, "toLocal direction, " + where);
        }
    }
    // The identity returns its argument, -0 included (GLM's product would give +0 there).
    const Transform identity;
    const glm::vec3 signedZeros(-0.0f, 0.0f, -0.0f);
    expectSameBits(identity.pointToWorld(signedZeros), signedZeros, "identity pointToWorld");
    expectSameBits(identity.vectorToWorld(signedZeros), signedZeros, "identity vectorToWorld");
    expectSameBits(identity.toLocal({signedZeros, {0.0f, -0.0f, 1.0f}}).direction, {0.0f, -0.0f, 1.0f},
                   "identity toLocal");
}

namespace {

// Rotation matrices written out by hand (right-handed, angles in degrees), in double.
using Mat3d = std::array<std::array<double, 3>, 3>;

Mat3d multiply(const Mat3d& a, const Mat3d& b) {
    Mat3d c{};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            for (int k = 0; k < 3; ++k) {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    return c;
}

Mat3d rotation(int axis, double degrees) {
    const double r = degrees * 3.14159265358979323846 / 180.0;
    const double c = std::cos(r);
    const double s = std::sin(r);
    if (axis == 0) {
        return {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    }
    if (axis == 1) {
        return {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    }
    return {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}

}  // namespace

TEST(PrimitiveTransform, RotatedNonUniformEllipsoidMatchesAnalyticQuadric) {
    // World from local = T Rz Ry Rx S. A world point p is on the ellipsoid when
    // q = S^-1 R^T (p - T) has |q| = 1; along the ray q(t) = q0 + t qd, a quadratic solved in double.
    // The outward normal is the gradient of |q|^2: R S^-1 q.
    const glm::dvec3 translate{1.0, -2.0, 3.0};
    const glm::dvec3 rotate{30.0, 45.0, 60.0};
    const glm::dvec3 scale{2.0, 1.0, 0.5};
    Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    sphere.setTransform(Transform::fromComponents(glm::vec3(translate), glm::vec3(rotate), glm::vec3(scale)));
    const Mat3d R = multiply(rotation(2, rotate.z), multiply(rotation(1, rotate.y), rotation(0, rotate.x)));
    const auto toQ = [&](const glm::dvec3& v) {  // S^-1 R^T v
        glm::dvec3 q;
        for (int i = 0; i < 3; ++i) {
            q[i] = (R[0][i] * v.x + R[1][i] * v.y + R[2][i] * v.z) / scale[i];
        }
        return q;
    };
    int hits = 0;
    for (const Ray& ray : raysToward(glm::vec3(translate), 8.0f, 1.5f, 200, 17)) {
        const glm::dvec3 o(ray.origin);
        const glm::dvec3 d(ray.direction);
        const glm::dvec3 q0 = toQ(o - translate);
        const glm::dvec3 qd = toQ(d);
        const double a = glm::dot(qd, qd);
        const double b = glm::dot(q0, qd);
        const double c = glm::dot(q0, q0) - 1.0;
        const double disc = b * b - a * c;
        SurfaceHit hit;
        const bool found = sphere.intersect(ray, inf, hit);
        if (std::fabs(disc) < 1e-3 * a) {
            continue;  // grazing: float may round either way
        }
        ASSERT_EQ(found, disc > 0.0);
        if (!found) {
            continue;
        }
        ++hits;
        const double t = (-b - std::sqrt(disc)) / a;  // origins are outside: the near root
        const glm::dvec3 p = o + t * d;
        const glm::dvec3 q = toQ(p - translate);
        glm::dvec3 normal;
        for (int i = 0; i < 3; ++i) {
            normal[i] = R[i][0] * q.x / scale.x + R[i][1] * q.y / scale.y + R[i][2] * q.z / scale.z;
        }
        normal = glm::normalize(normal);
        // Scene scale ~10; 1e-4 absolute is about 10 float ULPs there.
        EXPECT_NEAR(hit.t, t, 1e-4);
        expectVecNear(hit.point, glm::vec3(p), 1e-4f);
        // The normal's direction is sensitive near the flattened z axis (scale 0.5): 1e-4 still
        // separates it from every wrong formula by orders of magnitude.
        expectVecNear(hit.geometricNormal, glm::vec3(normal), 1e-4f);
        EXPECT_TRUE(hit.frontFace);
    }
    EXPECT_GT(hits, 50);
}

TEST(PrimitiveTransform, ComponentsApplyScaleThenRotateXYZThenTranslate) {
    // A small sphere at local (1, 0, 0); its world bounds' center tells where the transform puts it.
    const auto worldCenter = [](const glm::vec3& t, const glm::vec3& r, const glm::vec3& s) {
        Sphere probe({1.0f, 0.0f, 0.0f}, 0.1f);
        probe.setTransform(Transform::fromComponents(t, r, s));
        return probe.worldBounds().center();
    };
    // Rx(90) leaves (1, 0, 0); then Ry(90) takes it to (0, 0, -1). (Rx applied after Ry would give
    // (0, 1, 0).)
    expectVecNear(worldCenter({0, 0, 0}, {90, 90, 0}, glm::vec3(1.0f)), {0, 0, -1}, tol);
    // Scale (2, 1, 1) first: (2, 0, 0); Rz(90): (0, 2, 0); translate (5, 0, 0): (5, 2, 0).
    // (Rotating before scaling would give (5, 1, 0).)
    expectVecNear(worldCenter({5, 0, 0}, {0, 0, 90}, {2, 1, 1}), {5, 2, 0}, tol);
    // Rotation sense is right-handed: Rz(90) takes +x to +y.
    expectVecNear(worldCenter({0, 0, 0}, {0, 0, 90}, glm::vec3(1.0f)), {0, 1, 0}, tol);
}

TEST(PrimitiveTransform, TransformedSoupMatchesTransformedVertices) {
    // A triangle soup moved by a rigid transform hits like the soup with its vertices moved.
    const std::vector<Triangle> local = randomSoup(100, 55);
    const Transform transform = Transform::fromComponents({0.5f, -1, 2}, {10, 20, 30}, glm::vec3(1.0f));
    std::vector<Triangle> world = local;
    for (Triangle& tri : world) {
        for (glm::vec3& p : tri.p) {
            p = transform.pointToWorld(p);
        }
    }
    TriangleSoup moved(local, treeSettings(4));
    moved.setTransform(transform);
    const TriangleSoup reference(world, treeSettings(4));
    int hits = 0;
    for (const Ray& ray : raysToward({0.5f, -1, 2}, 4.0f, 1.0f, 200, 56)) {
        SurfaceHit a;
        SurfaceHit b;
        const bool hitA = moved.intersect(ray, inf, a);
        const bool hitB = reference.intersect(ray, inf, b);
        ASSERT_EQ(hitA, hitB);
        if (!hitA) {
            continue;
        }
        ++hits;
        EXPECT_EQ(a.materialIndex, b.materialIndex);
        EXPECT_NEAR(a.t, b.t, 1e-4f);
        expectVecNear(a.point, b.point, 1e-4f);
        expectVecNear(a.geometricNormal, b.geometricNormal, 1e-4f);
    }
    EXPECT_GT(hits, 50);
}
