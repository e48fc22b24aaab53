// Hits found, then described (geometry/HitRecord.hpp): for every shape kind (sphere, plane, cone on
// its side and its base, meshes with and without vertex normals and uvs), under the identity and a
// turned, stretched transform, the record a query finds, described later, is the SurfaceHit that
// intersect() gives, every field to the bit; a query that misses leaves the record as it was, and a
// packet lane's record is its ray's single one, and so is its description by the object's packet
// form (Object::describe of a packet's lanes). Through a scene of all of them, in both walks, the
// record names the nearest object, and its description is that object's own hit for the ray: what
// describing each object's hit on the way (the walks before the split) kept last.

#include "tessera/appearance/Texture.hpp"
#include "tessera/core/Isa.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/core/Transform.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Cone.hpp"
#include "tessera/geometry/HitRecord.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/RayPacket.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/scene/Scene.hpp"

#include "support/FloatBits.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cstring>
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

// The shape kinds, each near the origin within a radius of about 1.
constexpr int kindCount = 6;
const char* const kindNames[kindCount] = {"sphere", "plane", "cone", "smooth icosphere", "flat icosphere", "cube"};

const Transform turned = Transform::fromComponents({0.4f, -0.1f, 0.3f}, {25.0f, -40.0f, 10.0f}, {1.3f, 0.7f, 1.1f});

// The object's material, and a mesh's triangles' (which its hits take), is `material`, or `kind`.
std::unique_ptr<Object> makeKind(int kind, bool transformed, Isa isa, int material = -1) {
    if (material < 0) {
        material = kind;
    }
    const TreeSettings tree{4, AABBoxTree::Builder::sah, isa};
    std::unique_ptr<Object> object;
    switch (kind) {
    case 0:
        object = std::make_unique<Sphere>(glm::vec3(0.1f, -0.2f, 0.05f), 0.9f);
        break;
    case 1:
        object = std::make_unique<Plane>(glm::vec3(0.0f, -0.3f, 0.1f), glm::vec3(0.2f, 1.0f, -0.1f));
        break;
    case 2:
        object = std::make_unique<Cone>(glm::vec3(0.0f, -0.6f, 0.0f), glm::vec3(0.1f, 1.0f, 0.2f), 0.8f, 1.3f);
        break;
    case 3:  // vertex normals and uvs: shading normals, uv and dp/du, dp/dv interpolated
        object = std::make_unique<TriangleSoup>(makeIcosphere(2, glm::vec3(0.0f), 0.9f, true, material), tree);
        break;
    case 4:  // no vertex normals: the shading normal is the geometric one
        object = std::make_unique<TriangleSoup>(makeIcosphere(2, glm::vec3(0.0f), 0.9f, false, material), tree);
        break;
    default:
        object = std::make_unique<TriangleSoup>(makeCube(glm::vec3(0.05f), glm::vec3(1.4f, 1.1f, 1.6f), material), tree);
        break;
    }
    if (transformed) {
        object->setTransform(turned);
    }
    object->setMaterialIndex(material);
    return object;
}

// Rays from random points around the shapes toward random points among them (most hit, some miss).
std::vector<Ray> randomRays(std::uint64_t seed, int count, float targets = 1.5f) {
    Random random(seed, 7);
    std::vector<Ray> rays;
    for (int i = 0; i < count; ++i) {
        const glm::vec3 origin = randomPoint(random, 5.0f);
        const glm::vec3 target = randomPoint(random, targets);
        rays.push_back({origin, glm::normalize(target - origin)});
    }
    return rays;
}

// Every field to the bit; without `withUv`, all but uv, dp/du and dp/dv (a description that may skip
// them, Uv::skippable).
void expectSameHit(const SurfaceHit& got, const SurfaceHit& expected, const std::string& where, bool withUv = true) {
    ASSERT_EQ(bits(got.t), bits(expected.t)) << where;
    ASSERT_EQ(got.frontFace, expected.frontFace) << where;
    ASSERT_EQ(got.materialIndex, expected.materialIndex) << where;
    for (int axis = 0; axis < 3; ++axis) {
        ASSERT_EQ(bits(got.point[axis]), bits(expected.point[axis])) << where << " point " << axis;
        ASSERT_EQ(bits(got.geometricNormal[axis]), bits(expected.geometricNormal[axis])) << where << " Ng " << axis;
        ASSERT_EQ(bits(got.shadingNormal[axis]), bits(expected.shadingNormal[axis])) << where << " Ns " << axis;
        if (!withUv) {
            continue;
        }
        ASSERT_EQ(bits(got.dpdu[axis]), bits(expected.dpdu[axis])) << where << " dpdu " << axis;
        ASSERT_EQ(bits(got.dpdv[axis]), bits(expected.dpdv[axis])) << where << " dpdv " << axis;
    }
    if (!withUv) {
        return;
    }
    ASSERT_EQ(bits(got.uv.x), bits(expected.uv.x)) << where << " u";
    ASSERT_EQ(bits(got.uv.y), bits(expected.uv.y)) << where << " v";
}

// A record no query writes: each field a bit pattern of its own.
HitRecord sentinel() {
    HitRecord record;
    std::memset(&record, 0xA5, sizeof record);
    return record;
}

bool sameRecord(const HitRecord& a, const HitRecord& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(HitRecord, EveryShapeKindsRecordDescribedLaterIsItsSurfaceHitAndAMissLeavesTheRecord) {
    for (const Isa isa : supportedIsas()) {
        for (int kind = 0; kind < kindCount; ++kind) {
            for (const bool transformed : {false, true}) {
                const auto object = makeKind(kind, transformed, isa);
                const std::string name = std::string(kindNames[kind]) + (transformed ? " transformed " : " ") + isaName(isa);
                int hits = 0;
                int misses = 0;
                int limited = 0;
                std::uint32_t coneSurfaces = 0;  // bit p: a cone record on primitive p
                const std::vector<Ray> rays = randomRays(static_cast<std::uint64_t>(kind) + 11, 600);
                for (std::size_t r = 0; r < rays.size(); ++r) {
                    const Ray& ray = rays[r];
                    const std::string where = name + " ray " + std::to_string(r);
                    SurfaceHit expected;
                    const bool found = object->intersect(ray, inf, expected);
                    HitRecord record = sentinel();
                    ASSERT_EQ(object->closestHit(ray, inf, record), found) << where;
                    if (!found) {
                        ASSERT_TRUE(sameRecord(record, sentinel())) << where << ": a miss wrote the record";
                        ++misses;
                        continue;
                    }
                    ++hits;
                    ASSERT_EQ(bits(record.t), bits(expected.t)) << where;
                    if (kind == 2) {
                        coneSurfaces |= 1u << record.primitive;
                    }
                    SurfaceHit described;
                    object->describe(ray, record, described);
                    expectSameHit(described, expected, where);
                    // Where nothing reads the uv: the rest to the bit, dp/du and dp/dv zero (not
                    // mapped to world space), and a sphere's, a cone's side's and a mesh's uv zero
                    // (their atan2 and acos, the vertex uvs, not taken).
                    SurfaceHit skipped;
                    object->describe(ray, record, skipped, Uv::skippable);
                    expectSameHit(skipped, expected, where + " (uv skippable)", false);
                    ASSERT_EQ(skipped.dpdu, glm::vec3(0.0f)) << where;
                    ASSERT_EQ(skipped.dpdv, glm::vec3(0.0f)) << where;
                    if (kind == 0 || (kind == 2 && record.primitive == 0) || kind >= 3) {
                        ASSERT_EQ(skipped.uv, glm::vec2(0.0f)) << where;
                    }
                    // A limit at the hit excludes it (0 < t < tMax) and keeps the record as it was.
                    HitRecord excluded = sentinel();
                    if (!object->closestHit(ray, record.t, excluded)) {
                        ASSERT_TRUE(sameRecord(excluded, sentinel())) << where << ": a miss under the limit wrote the record";
                        ++limited;
                    }
                }
                EXPECT_GT(hits, 100) << name;
                if (kind != 1) {
                    EXPECT_GT(misses, 10) << name;  // a plane misses only rays that leave it behind
                }
                EXPECT_GT(limited, hits / 2) << name;
                if (kind == 2) {
                    EXPECT_EQ(coneSurfaces, 3u) << name << ": both the side and the base";
                }
            }
        }
    }
}

TEST(HitRecord, APacketLanesRecordIsItsSingleRayRecordAndOtherLanesKeepTheirs) {
    for (const Isa isa : supportedIsas()) {
        for (int kind = 0; kind < kindCount; ++kind) {
            for (const bool transformed : {false, true}) {
                const auto object = makeKind(kind, transformed, isa);
                const std::string name = std::string(kindNames[kind]) + (transformed ? " transformed " : " ") + isaName(isa);
                const std::vector<Ray> rays = randomRays(static_cast<std::uint64_t>(kind) + 101, 8 * RayPacket::capacity);
                int hits = 0;
                for (std::size_t first = 0; first < rays.size(); first += RayPacket::capacity) {
                    RayPacket packet;
                    for (int i = 0; i < RayPacket::capacity; ++i) {
                        packet.add(rays[first + static_cast<std::size_t>(i)], inf);
                    }
                    packet.active &= ~Mask{0xF0F0};  // some lanes not traced at all
                    HitRecord records[RayPacket::capacity];
                    for (HitRecord& record : records) {
                        record = sentinel();
                    }
                    const Mask found = object->closestHits(packet, records);
                    // The object's packet description, of every other lane found (the others are
                    // left as they were), lane for lane its single ray's.
                    const Mask describedLanes = found & Mask{0x5555555555555555};
                    SurfaceHit packetHits[RayPacket::capacity];
                    std::memset(static_cast<void*>(packetHits), 0xA5, sizeof packetHits);
                    const SurfaceHit untouched = packetHits[0];
                    object->describe(packet, describedLanes, records, packetHits);
                    // The other lanes found, described without their uv: lane for lane the single
                    // ray's description without it (Uv::skippable), every field to the bit.
                    const Mask skippedLanes = found & ~describedLanes;
                    SurfaceHit skippedHits[RayPacket::capacity];
                    std::memset(static_cast<void*>(skippedHits), 0xA5, sizeof skippedHits);
                    object->describe(packet, skippedLanes, records, skippedHits, Uv::skippable);
                    for (int i = 0; i < RayPacket::capacity; ++i) {
                        const std::string where = name + " ray " + std::to_string(first + static_cast<std::size_t>(i));
                        SurfaceHit expected;
                        const bool active = (packet.active >> i & 1) != 0;
                        const bool single = active && object->intersect(packet.ray[i], inf, expected);
                        ASSERT_EQ((found >> i & 1) != 0, single) << where;
                        if (!single) {
                            ASSERT_TRUE(sameRecord(records[i], sentinel())) << where << ": a lane without a hit was written";
                            continue;
                        }
                        ++hits;
                        SurfaceHit described;
                        object->describe(packet.ray[i], records[i], described);
                        expectSameHit(described, expected, where);
                        if ((describedLanes >> i & 1) != 0) {
                            expectSameHit(packetHits[i], expected, where + " (packet)");
                            ASSERT_EQ(std::memcmp(&skippedHits[i], &untouched, sizeof untouched), 0)
                                << where << ": a lane not asked for was described without its uv";
                        } else {
                            ASSERT_EQ(std::memcmp(&packetHits[i], &untouched, sizeof untouched), 0)
                                << where << ": a lane not asked for was described";
                            SurfaceHit skipped;
                            object->describe(packet.ray[i], records[i], skipped, Uv::skippable);
                            expectSameHit(skippedHits[i], skipped, where + " (packet, uv skipped)");
                        }
                    }
                }
                EXPECT_GT(hits, 50) << name;
            }
        }
    }
}

// Every kind twice, in one scene: under the identity, all around the origin (overlapping: the nearest
// wins), and turned and stretched, each at a place of its own (the plane below them all). Its record
// through either walk names the nearest object, and described it is that object's own hit for the ray:
// every field for the turned copies, whose materials have a texture, and all but uv, dp/du and dp/dv
// for the others, whose materials read none (Scene::describe may skip them).
TEST(HitRecord, ASceneRecordNamesTheNearestObjectAndDescribesAsItsOwnHit) {
    for (const Isa isa : supportedIsas()) {
        Scene scene;
        for (int kind = 0; kind < kindCount; ++kind) {
            scene.addMaterial(Material{});
        }
        for (int kind = 0; kind < kindCount; ++kind) {
            Material textured;
            textured.texture = std::make_shared<ConstantTexture>(glm::vec3(0.5f));
            scene.addMaterial(textured);
        }
        for (int kind = 0; kind < kindCount; ++kind) {
            scene.addObject(makeKind(kind, false, isa));
            auto apart = makeKind(kind, false, isa, kind + kindCount);  // a mesh's triangles textured too
            apart->setTransform(Transform::fromComponents({2.6f * static_cast<float>(kind % 3) - 2.6f, 0.2f,
                                                           kind < 3 ? -2.6f : 2.6f},
                                                          {25.0f, -40.0f, 10.0f}, {1.3f, 0.7f, 1.1f}));
            scene.addObject(std::move(apart));
        }
        scene.build(isa);
        const std::vector<Ray> rays = randomRays(5, 32 * RayPacket::capacity, 3.5f);
        std::vector<int> nearestSeen(kindCount, 0);  // by kind, either copy
        for (std::size_t first = 0; first < rays.size(); first += RayPacket::capacity) {
            RayPacket packet;
            for (int i = 0; i < RayPacket::capacity; ++i) {
                packet.add(rays[first + static_cast<std::size_t>(i)], inf);
            }
            HitRecord packetRecords[RayPacket::capacity];
            const Mask found = scene.closestHits(packet, packetRecords);
            SurfaceHit packetHits[RayPacket::capacity];
            scene.describe(packet, found, packetRecords, packetHits);
            for (int i = 0; i < RayPacket::capacity; ++i) {
                const Ray& ray = packet.ray[i];
                const std::string where = std::string(isaName(isa)) + " ray " + std::to_string(first + static_cast<std::size_t>(i));
                // The nearest of the objects tested alone (the first of equal t: the tie rule).
                bool expectedFound = false;
                SurfaceHit expected;
                std::size_t nearest = 0;
                for (std::size_t o = 0; o < scene.objects().size(); ++o) {
                    SurfaceHit hit;
                    if (scene.objects()[o]->intersect(ray, inf, hit) && (!expectedFound || hit.t < expected.t)) {
                        expectedFound = true;
                        expected = hit;
                        nearest = o;
                    }
                }
                HitRecord record = sentinel();
                ASSERT_EQ(scene.closestHit(ray, inf, record), expectedFound) << where;
                ASSERT_EQ((found >> i & 1) != 0, expectedFound) << where;
                if (!expectedFound) {
                    ASSERT_TRUE(sameRecord(record, sentinel())) << where;
                    continue;
                }
                ++nearestSeen[nearest / 2];
                ASSERT_EQ(record.object, nearest) << where;
                ASSERT_EQ(packetRecords[i].object, nearest) << where;
                const bool textured = nearest % 2 == 1;
                SurfaceHit described;
                scene.describe(ray, record, described);
                expectSameHit(described, expected, where, textured);
                expectSameHit(packetHits[i], expected, where + " (packet)", textured);
                SurfaceHit intersected;
                ASSERT_TRUE(scene.intersect(ray, inf, intersected)) << where;
                expectSameHit(intersected, expected, where + " (intersect)", textured);
            }
        }
        for (int kind = 0; kind < kindCount; ++kind) {
            EXPECT_GT(nearestSeen[static_cast<std::size_t>(kind)], 20) << isaName(isa) << ": the " << kindNames[kind]
                                                                       << " is rarely the nearest";
        }
    }
}

// A mesh's hits take its triangles' materials, not the object's (Object::primitiveMaterials): the
// scene describes a mesh's uv, dp/du and dp/dv where a triangle's material has a texture, whatever
// the object's, and skips them where only the object's material has one.
TEST(HitRecord, AMeshsUvIsDescribedWhereItsTrianglesMaterialsReadIt) {
    const Isa isa = supportedIsas().front();
    for (const bool trianglesTextured : {false, true}) {
        Scene scene;
        scene.addMaterial(Material{});
        Material textured;
        textured.texture = std::make_shared<ConstantTexture>(glm::vec3(0.5f));
        scene.addMaterial(textured);
        auto mesh = makeKind(3, false, isa, trianglesTextured ? 1 : 0);  // vertex uvs
        mesh->setMaterialIndex(trianglesTextured ? 0 : 1);
        const Object& object = *mesh;
        scene.addObject(std::move(mesh));
        scene.build(isa);
        const std::string name = trianglesTextured ? "triangles textured" : "object textured";
        int hits = 0;
        int withUv = 0;
        for (const Ray& ray : randomRays(17, 600)) {
            HitRecord record;
            if (!scene.closestHit(ray, inf, record)) {
                continue;
            }
            ++hits;
            SurfaceHit whole;
            object.describe(ray, record, whole);
            SurfaceHit described;
            scene.describe(ray, record, described);
            expectSameHit(described, whole, name, trianglesTextured);
            if (!trianglesTextured) {
                ASSERT_EQ(described.uv, glm::vec2(0.0f)) << name;
                ASSERT_EQ(described.dpdu, glm::vec3(0.0f)) << name;
            }
            withUv += whole.uv != glm::vec2(0.0f) ? 1 : 0;
        }
        EXPECT_GT(hits, 100) << name;
        EXPECT_GT(withUv, hits / 2) << name << ": the mesh's whole description has a uv";
    }
}

}  // namespace
