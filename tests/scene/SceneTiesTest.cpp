// Scene::intersect's tie rule: of objects hit at exactly the same t, the one first in the scene's
// objects wins, in the single-ray walk and in the packet walk alike, whatever order either walk
// meets them in. Coincident surfaces make such ties on purpose: two identical meshes under one
// transform and two identical spheres (the same t bits wherever a ray meets them), and a grid mesh
// lying in a plane (the same t where their rounding agrees). Each scene holds them in one file order
// and in the reverse one, so that each pair's winner changes with the file while the trees' order
// of the objects does not follow it.

#include "tessera/core/Isa.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/core/Transform.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/RayPacket.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/scene/Scene.hpp"

#include "support/FloatBits.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace tessera;
using tessera::testing::bits;
using tessera::testing::randomPoint;

constexpr float inf = std::numeric_limits<float>::infinity();
using Mask = RayPacket::Mask;

// The objects, each with a material of its own (its index in this list), so that a hit names the
// object it is on.
constexpr int objectCount = 7;

std::unique_ptr<Object> makeObject(int which, Isa isa) {
    const TreeSettings tree{4, AABBoxTree::Builder::sah, isa};
    const Transform turned = Transform::fromComponents({-1.2f, 0.1f, 0.0f}, {20.0f, 35.0f, 5.0f}, {1.0f, 0.8f, 1.1f});
    std::unique_ptr<Object> object;
    switch (which) {
    case 0:
    case 1:  // two identical icospheres under one transform
        object = std::make_unique<TriangleSoup>(makeIcosphere(2, glm::vec3(0.0f), 0.8f, true, which), tree);
        object->setTransform(turned);
        break;
    case 2:
    case 3:  // two identical spheres
        object = std::make_unique<Sphere>(glm::vec3(1.2f, 0.2f, 0.1f), 0.7f);
        break;
    case 4:  // a grid mesh in the plane y = -1 ...
        object = std::make_unique<TriangleSoup>(makeGrid(glm::vec3(0.0f, -1.0f, 0.0f), 6.0f, 6.0f, 8, 8, which), tree);
        break;
    case 5:  // ... and that plane
        object = std::make_unique<Plane>(glm::vec3(0.0f, -1.0f, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
        break;
    default:  // a cube apart, which no other object touches
        object = std::make_unique<TriangleSoup>(makeCube(glm::vec3(0.1f, 1.4f, -1.2f), glm::vec3(0.6f), which), tree);
        break;
    }
    object->setMaterialIndex(which);
    return object;
}

// The objects in the order `order` gives (their numbers as makeObject takes them).
Scene makeScene(const std::vector<int>& order, Isa isa) {
    Scene scene;
    for (int i = 0; i < objectCount; ++i) {
        scene.addMaterial(Material{});
    }
    for (const int which : order) {
        scene.addObject(makeObject(which, isa));
    }
    scene.build(isa);
    return scene;
}

// What the tie rule gives a ray: each object tested alone, the nearest hit, of equal t the object
// first in the scene's order. `tied` says whether another object was hit at the same t bits.
struct Expected {
    bool found = false;
    SurfaceHit hit;
    bool tied = false;
};

Expected expectedHit(const Scene& scene, const Ray& ray) {
    Expected expected;
    for (const auto& object : scene.objects()) {
        SurfaceHit hit;
        if (!object->intersect(ray, inf, hit)) {
            continue;
        }
        if (expected.found && bits(hit.t) == bits(expected.hit.t)) {
            expected.tied = true;
        } else if (!expected.found || hit.t < expected.hit.t) {
            expected = {true, hit, false};
        }
    }
    return expected;
}

void expectSameHit(const SurfaceHit& got, const SurfaceHit& expected) {
    ASSERT_EQ(got.materialIndex, expected.materialIndex);
    ASSERT_EQ(bits(got.t), bits(expected.t));
    for (int axis = 0; axis < 3; ++axis) {
        ASSERT_EQ(bits(got.point[axis]), bits(expected.point[axis]));
        ASSERT_EQ(bits(got.geometricNormal[axis]), bits(expected.geometricNormal[axis]));
    }
}

// Packets of 64 rays: 8 x 8 camera tiles from eyes around the objects with a wide view (the lanes'
// directions differ in sign, so a packet's order of the children is not each lane's), and random
// rays aimed into the objects' region.
std::vector<std::vector<Ray>> rayPackets() {
    std::vector<std::vector<Ray>> packets;
    const glm::vec3 eyes[] = {{0.0f, 0.5f, 5.0f}, {4.0f, 2.5f, -3.0f}, {-4.5f, 1.0f, 1.0f}, {0.3f, 4.0f, 0.5f}};
    for (const glm::vec3& eye : eyes) {
        const glm::vec3 forward = glm::normalize(glm::vec3(0.0f, -0.3f, 0.0f) - eye);
        const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.3f)));
        const glm::vec3 up = glm::cross(right, forward);
        constexpr int pixels = 96;
        for (int ty = 0; ty < pixels; ty += 8) {
            for (int tx = 0; tx < pixels; tx += 8) {
                std::vector<Ray> packet;
                for (int y = ty; y < ty + 8; ++y) {
                    for (int x = tx; x < tx + 8; ++x) {
                        const float u = 1.6f * ((static_cast<float>(x) + 0.5f) / pixels - 0.5f);
                        const float v = 1.6f * ((static_cast<float>(y) + 0.5f) / pixels - 0.5f);
                        packet.push_back({eye, glm::normalize(forward + u * right + v * up)});
                    }
                }
                packets.push_back(std::move(packet));
            }
        }
    }
    Random random(17, 3);
    for (int p = 0; p < 64; ++p) {
        std::vector<Ray> packet;
        for (int i = 0; i < RayPacket::capacity; ++i) {
            const glm::vec3 origin = randomPoint(random, 5.0f);
            const glm::vec3 target = randomPoint(random, 1.5f);
            packet.push_back({origin, glm::normalize(target - origin)});
        }
        packets.push_back(std::move(packet));
    }
    return packets;
}

TEST(SceneTies, OfObjectsHitAtTheSameTTheFirstInTheSceneWinsInTheSingleAndThePacketWalk) {
    const std::vector<std::vector<Ray>> packets = rayPackets();
    std::vector<int> forward(objectCount);
    for (int i = 0; i < objectCount; ++i) {
        forward[static_cast<std::size_t>(i)] = i;
    }
    const std::vector<int> reverse(forward.rbegin(), forward.rend());
    for (const Isa isa : supportedIsas()) {
        for (const bool forwardOrder : {true, false}) {
            SCOPED_TRACE(std::string(isaName(isa)) + (forwardOrder ? ", forward" : ", reversed"));
            const Scene scene = makeScene(forwardOrder ? forward : reverse, isa);
            int ties = 0;
            int tiesWonBy[objectCount] = {};
            int hitCount = 0;
            for (const std::vector<Ray>& rays : packets) {
                RayPacket packet;
                for (const Ray& ray : rays) {
                    packet.add(ray, inf);
                }
                SurfaceHit packetHits[RayPacket::capacity];
                const Mask found = scene.intersect(packet, packetHits);
                for (int i = 0; i < packet.size; ++i) {
                    const Expected expected = expectedHit(scene, rays[static_cast<std::size_t>(i)]);
                    SurfaceHit single;
                    ASSERT_EQ(scene.intersect(rays[static_cast<std::size_t>(i)], inf, single), expected.found);
                    ASSERT_EQ((found >> i & 1) != 0, expected.found);
                    if (!expected.found) {
                        continue;
                    }
                    ++hitCount;
                    expectSameHit(single, expected.hit);
                    expectSameHit(packetHits[i], expected.hit);
                    if (expected.tied) {
                        ++ties;
                        ++tiesWonBy[expected.hit.materialIndex];
                    }
                }
            }
            EXPECT_GT(hitCount, 20000);
            // Each identical pair ties wherever it is hit first; the earlier of the pair in this order
            // wins each of its ties, the other none.
            EXPECT_GT(ties, 2000);
            EXPECT_GT(tiesWonBy[forwardOrder ? 0 : 1], 500);
            EXPECT_EQ(tiesWonBy[forwardOrder ? 1 : 0], 0);
            EXPECT_GT(tiesWonBy[forwardOrder ? 2 : 3], 500);
            EXPECT_EQ(tiesWonBy[forwardOrder ? 3 : 2], 0);
            EXPECT_EQ(tiesWonBy[forwardOrder ? 5 : 4], 0);
        }
    }
}

}  // namespace
