// The sphere's and the plane's packet tests (Sphere::findLocalPacket and occludedLocalPacket, the
// same for Plane) give each lane exactly what the single-ray test gives its ray: the same hit or
// miss, the same t and root bits, the same shadow answer, and the records of the other lanes left as
// they were. Checked over random rays and the hard cases of the single tests, with limits on both
// sides of the hit, in packets of every size (odd ones too: the tests across lanes take two or four
// lanes at a time). The lanes found are then described as a packet (Object::describe of a
// packet's lanes: the plane's own loop for the identity), with and without their uv, and each
// lane's world hit is the single ray's description to the bit.

#include "tessera/core/Random.hpp"
#include "tessera/core/Transform.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/RayPacket.hpp"
#include "tessera/geometry/Sphere.hpp"

#include "support/FloatBits.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace tessera;
using tessera::testing::randomPoint;

namespace {

constexpr float inf = std::numeric_limits<float>::infinity();
using Mask = RayPacket::Mask;

glm::vec3 randomDirection(Random& random) {
    glm::vec3 d(0.0f);
    while (glm::dot(d, d) < 1e-4f) {
        d = randomPoint(random, 1.0f);
    }
    return glm::normalize(d);
}

struct Case {
    Ray ray;
    float tMax;
};

// A record no query writes: each field a pattern that a hit would overwrite.
HitRecord untouched() {
    HitRecord record;
    std::memset(&record, 0xA5, sizeof record);
    return record;
}

bool sameRecord(const HitRecord& x, const HitRecord& y) { return std::memcmp(&x, &y, sizeof x) == 0; }

using tessera::testing::bits;

bool sameBits(const glm::vec3& x, const glm::vec3& y) {
    return bits(x.x) == bits(y.x) && bits(x.y) == bits(y.y) && bits(x.z) == bits(y.z);
}

// Every field of two world hits, float by float to the bit (SurfaceHit has padding after frontFace:
// no memcmp).
void expectSameHit(const SurfaceHit& x, const SurfaceHit& y, const std::string& where) {
    EXPECT_EQ(bits(x.t), bits(y.t)) << where;
    EXPECT_TRUE(sameBits(x.point, y.point)) << where << ": point";
    EXPECT_TRUE(sameBits(x.geometricNormal, y.geometricNormal)) << where << ": geometric normal";
    EXPECT_TRUE(sameBits(x.shadingNormal, y.shadingNormal)) << where << ": shading normal";
    EXPECT_EQ(bits(x.uv.x), bits(y.uv.x)) << where << ": u";
    EXPECT_EQ(bits(x.uv.y), bits(y.uv.y)) << where << ": v";
    EXPECT_TRUE(sameBits(x.dpdu, y.dpdu)) << where << ": dp/du";
    EXPECT_TRUE(sameBits(x.dpdv, y.dpdv)) << where << ": dp/dv";
    EXPECT_EQ(x.frontFace, y.frontFace) << where;
    EXPECT_EQ(x.materialIndex, y.materialIndex) << where;
}

// Packs the cases into packets of every size up to the capacity, with some lanes inactive, and
// compares every lane with the single-ray queries. Returns how many lanes hit (so that a test can
// check that its cases reach both outcomes).
int compareLanes(const Object& object, const std::vector<Case>& cases, Random& random, const std::string& what) {
    int hits = 0;
    std::size_t next = 0;
    int size = 1;
    while (next < cases.size()) {
        RayPacket packet;
        for (int i = 0; i < size && next < cases.size(); ++i, ++next) {
            packet.add(cases[next].ray, cases[next].tMax);
        }
        // About one lane in eight inactive, as rays that left the packet are.
        for (int i = 0; i < packet.size; ++i) {
            if (random.nextFloat() < 0.125f) {
                packet.active &= ~(Mask{1} << i);
            }
        }
        HitRecord records[RayPacket::capacity];
        for (HitRecord& record : records) {
            record = untouched();
        }
        const Mask found = object.closestHits(packet, records);
        const Mask blocked = object.occluded(packet);
        EXPECT_EQ(found & ~packet.active, 0u) << what;
        SurfaceHit described[RayPacket::capacity];
        SurfaceHit skipped[RayPacket::capacity];
        object.describe(packet, found, records, described);
        object.describe(packet, found, records, skipped, Uv::skippable);
        for (int i = 0; i < packet.size; ++i) {
            const bool active = (packet.active >> i & 1) != 0;
            HitRecord single = untouched();
            const bool singleHit = object.closestHit(packet.ray[i], packet.tMax[i], single);
            const bool laneHit = (found >> i & 1) != 0;
            const std::string lane = what + ", packet of " + std::to_string(packet.size) + ", lane " + std::to_string(i);
            if (!active) {
                EXPECT_TRUE(sameRecord(records[i], untouched())) << lane << ": an inactive lane's record was written";
                EXPECT_EQ(blocked >> i & 1, 0u) << lane;
                continue;
            }
            EXPECT_EQ(laneHit, singleHit) << lane;
            EXPECT_TRUE(sameRecord(records[i], single)) << lane << ": t " << records[i].t << " vs " << single.t;
            EXPECT_EQ((blocked >> i & 1) != 0, object.occluded(packet.ray[i], packet.tMax[i])) << lane;
            if (laneHit && singleHit) {
                for (const Uv uv : {Uv::described, Uv::skippable}) {
                    SurfaceHit alone;
                    object.describe(packet.ray[i], single, alone, uv);
                    expectSameHit(uv == Uv::described ? described[i] : skipped[i], alone,
                                  lane + (uv == Uv::described ? ", described" : ", uv skipped"));
                }
            }
            hits += singleHit ? 1 : 0;
        }
        size = size % RayPacket::capacity + 1;
    }
    return hits;
}

// Rays from random points around `center` (within `extent`) toward random points near the sphere of
// `radius` about it, with random limits, some infinite and some short of the sphere.
std::vector<Case> randomRays(Random& random, const glm::vec3& center, float radius, float extent, int count) {
    std::vector<Case> cases;
    for (int k = 0; k < count; ++k) {
        const glm::vec3 origin = center + randomPoint(random, extent);
        const glm::vec3 target = center + randomPoint(random, 1.5f * radius);
        const float length = glm::length(target - origin);
        const glm::vec3 direction = length > 0.0f ? (target - origin) / length : randomDirection(random);
        const float tMax = random.nextFloat() < 0.3f ? inf : 2.0f * extent * random.nextFloat();
        cases.push_back({{origin, direction}, tMax});
    }
    return cases;
}

// For each case the single test hits, two more: its limit exactly at the hit's t (0 < t < tMax
// fails: a miss) and one float above it (a hit), so that the packet tests' comparison with the limit
// is checked on both sides of its edge.
void addLimitsAtTheHit(const Object& object, std::vector<Case>& cases) {
    const std::size_t count = cases.size();
    for (std::size_t k = 0; k < count; ++k) {
        HitRecord record;
        if (object.closestHit(cases[k].ray, cases[k].tMax, record)) {
            cases.push_back({cases[k].ray, record.t});
            cases.push_back({cases[k].ray, std::nextafter(record.t, inf)});
        }
    }
}

}  // namespace

TEST(AnalyticPacket, SphereLanesMatchTheSingleTestOnRandomRays) {
    Random random(0x5e1e16, 1);
    for (const float radius : {1e-3f, 1.0f, 1e6f}) {
        for (const glm::vec3 center : {glm::vec3(0.0f), glm::vec3(1e4f, -3e3f, 2e4f)}) {
            const Sphere sphere(center, radius);
            const std::vector<Case> cases = randomRays(random, center, radius, 20.0f * radius, 4000);
            const int hits = compareLanes(sphere, cases, random, "radius " + std::to_string(radius));
            EXPECT_GT(hits, 100);
            EXPECT_LT(hits, 3900);
        }
    }
}

TEST(AnalyticPacket, SphereLanesMatchTheSingleTestOnItsHardCases) {
    Random random(0x5e1e16, 2);
    for (const float radius : {1e-3f, 1.0f, 1e6f}) {
        for (const glm::vec3 center : {glm::vec3(0.0f), glm::vec3(1e4f, -3e3f, 2e4f)}) {
            const Sphere sphere(center, radius);
            std::vector<Case> cases;
            for (int k = 0; k < 1500; ++k) {
                // Origins on the sphere (to float rounding), leaving in any direction: the root near
                // zero decides.
                const glm::vec3 onSurface = center + radius * randomDirection(random);
                cases.push_back({{onSurface, randomDirection(random)}, inf});
                // Tangent and nearly tangent rays: a line at distance radius * (1 + e) from the
                // center, |e| < 1e-6, where the discriminant is about zero.
                const glm::vec3 axis = randomDirection(random);
                glm::vec3 side = glm::cross(axis, randomDirection(random));
                side = glm::normalize(side);
                const float e = 2e-6f * random.nextFloat() - 1e-6f;
                const glm::vec3 origin = center + radius * (1.0f + e) * side - 5.0f * radius * axis;
                cases.push_back({{origin, axis}, inf});
                // The same tangent line, started at its touching point.
                cases.push_back({{center + radius * side, axis}, inf});
                // Directions of any length (a scaled instance's local rays), up to beyond float's
                // d.d range, and limits just around the hit.
                const float scale = std::pow(10.0f, 40.0f * random.nextFloat() - 20.0f);
                const glm::vec3 from = center + randomPoint(random, 4.0f * radius);
                const glm::vec3 toward = center + randomPoint(random, radius) - from;
                cases.push_back({{from, scale * toward}, 1.0f / scale});
            }
            // Degenerate rays: a zero direction, NaN and infinite components.
            const float nan = std::numeric_limits<float>::quiet_NaN();
            cases.push_back({{center, glm::vec3(0.0f)}, inf});
            cases.push_back({{center - glm::vec3(2.0f * radius, 0.0f, 0.0f), glm::vec3(nan, 0.0f, 0.0f)}, inf});
            cases.push_back({{center - glm::vec3(2.0f * radius, 0.0f, 0.0f), glm::vec3(inf, 0.0f, 0.0f)}, inf});
            addLimitsAtTheHit(sphere, cases);
            const int hits = compareLanes(sphere, cases, random, "hard cases, radius " + std::to_string(radius));
            EXPECT_GT(hits, 100);  // both outcomes reached
            EXPECT_LT(hits, static_cast<int>(cases.size()) - 100);
        }
    }
}

TEST(AnalyticPacket, TransformedSphereLanesMatchTheSingleTest) {
    Random random(0x5e1e16, 3);
    Sphere sphere(glm::vec3(0.5f, -0.25f, 0.0f), 0.75f);
    sphere.setTransform(Transform::fromComponents({3.0f, -1.0f, 7.0f}, {20.0f, 35.0f, -10.0f}, {2.0f, 0.5f, 1.25f}));
    const AABB bounds = sphere.worldBounds();
    const glm::vec3 center = 0.5f * (bounds.min + bounds.max);
    const int hits = compareLanes(sphere, randomRays(random, center, 1.0f, 10.0f, 4000), random, "transformed");
    EXPECT_GT(hits, 100);
    EXPECT_LT(hits, 3900);
}

TEST(AnalyticPacket, PlaneLanesMatchTheSingleTest) {
    Random random(0x5e1e16, 4);
    // The last normal's normalised form, normalised again, is other bits: the described lanes must
    // take the normal the identity's map makes (Plane::worldNormal_), not the plane's own.
    for (const glm::vec3 normal :
         {glm::vec3(0.0f, 1.0f, 0.0f), glm::vec3(0.3f, -0.8f, 0.52f), glm::vec3(0.1f, 1.0f, -0.05f)}) {
        for (const float offset : {0.0f, -1.0f, 1e5f}) {
            Plane plane(offset * glm::vec3(0.2f, 1.0f, -0.7f), normal);
            plane.setMaterialIndex(3);  // not the default 0, so that the described lanes must take it
            const glm::vec3 n = glm::normalize(normal);
            std::vector<Case> cases = randomRays(random, offset * glm::vec3(0.2f, 1.0f, -0.7f), 1.0f, 30.0f, 4000);
            for (int k = 0; k < 1000; ++k) {
                // Rays parallel to the plane (to float rounding: the approach is zero or tiny), above,
                // below and in it, and origins on it.
                const glm::vec3 along = glm::normalize(glm::cross(n, randomDirection(random)));
                const glm::vec3 origin = offset * glm::vec3(0.2f, 1.0f, -0.7f) + randomPoint(random, 10.0f);
                cases.push_back({{origin, along}, inf});
                cases.push_back({{origin - glm::dot(origin - offset * glm::vec3(0.2f, 1.0f, -0.7f), n) * n, along}, inf});
                cases.push_back({{origin - glm::dot(origin - offset * glm::vec3(0.2f, 1.0f, -0.7f), n) * n,
                                  randomDirection(random)},
                                 inf});
            }
            // Exactly parallel: a direction with zero dot product in float.
            cases.push_back({{glm::vec3(0.0f, 5.0f, 0.0f), glm::vec3(1.0f, 0.0f, 0.0f)}, inf});
            cases.push_back({{glm::vec3(0.0f, 0.0f, 0.0f), glm::vec3(0.0f, 0.0f, 1.0f)}, inf});
            // Degenerate directions: zero (a zero approach), NaN and infinite components.
            const float nan = std::numeric_limits<float>::quiet_NaN();
            const glm::vec3 above = offset * glm::vec3(0.2f, 1.0f, -0.7f) + 3.0f * n;
            cases.push_back({{above, glm::vec3(0.0f)}, inf});
            cases.push_back({{above, glm::vec3(nan, -1.0f, 0.0f)}, inf});
            cases.push_back({{above, glm::vec3(inf, -1.0f, 0.0f)}, inf});
            cases.push_back({{above, -inf * n}, inf});
            addLimitsAtTheHit(plane, cases);
            const int hits = compareLanes(plane, cases, random, "plane offset " + std::to_string(offset));
            EXPECT_GT(hits, 500);
            EXPECT_LT(hits, static_cast<int>(cases.size()) - 500);
        }
    }
}

TEST(AnalyticPacket, TransformedPlaneLanesMatchTheSingleTest) {
    // The transformed plane's description goes through Object's maps across lanes, not the
    // identity's loop of its own.
    Random random(0x5e1e16, 5);
    Plane plane(glm::vec3(0.0f, -1.0f, 0.0f), glm::vec3(0.1f, 1.0f, -0.2f));
    plane.setMaterialIndex(2);
    plane.setTransform(Transform::fromComponents({1.0f, 2.0f, -3.0f}, {15.0f, -40.0f, 25.0f}, {1.5f, 0.75f, 2.0f}));
    std::vector<Case> cases = randomRays(random, glm::vec3(1.0f, 1.0f, -3.0f), 1.0f, 20.0f, 4000);
    addLimitsAtTheHit(plane, cases);
    const int hits = compareLanes(plane, cases, random, "transformed plane");
    EXPECT_GT(hits, 500);
    EXPECT_LT(hits, static_cast<int>(cases.size()) - 500);
}
