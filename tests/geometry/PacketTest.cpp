// Packets (geometry/RayPacket.hpp, the hybrid packet walk of src/geometry/WideKernel.inl): every
// ray of a packet must get exactly the hit the single-ray walk gives it alone (same triangle, same t,
// b1, b2 bits; the same blocked or not), on every instruction set this machine has (SSE2, AVX2, AVX-512), for coherent
// packets (4 x 4 and 8 x 8 camera tiles, shadow rays toward one light), incoherent ones (random
// rays), rays through vertices and edges, rays toward the corners of the tree's boxes (the packet's
// interval test at its tightest and widest), and the closed meshes of bench/ClosedMeshes, which leak
// no ray. The scene's packet walk over its objects must agree with its single-ray walk as well.

#include "tessera/bench/ClosedMeshes.hpp"
#include "tessera/core/Isa.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/RayPacket.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleBlock.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/geometry/WideKernel.hpp"
#include "tessera/scene/Scene.hpp"

#include "support/FloatBits.hpp"
#include "support/TriangleBounds.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

using namespace tessera;
using tessera::testing::bits;
using tessera::testing::randomPoint;

namespace {

constexpr float inf = std::numeric_limits<float>::infinity();
using Mask = RayPacket::Mask;

// A mesh laid out for the W-wide kernel, as TriangleSoup lays it out.
template <int W>
struct KernelMesh {
    BlockedTriangles<W> blocked;
    KernelMesh(const Mesh& mesh, int leafSize, AABBoxTree::Builder builder) {
        AABBoxTree tree;
        tree.build(tessera::testing::triangleBounds(mesh), leafSize, builder);
        const std::vector<std::uint32_t> order = tree.takePrimitiveOrder();
        blocked.build(tree, mesh.positions, mesh.triangles, order);
    }
};

// A set of rays with their limits, in the order they are packed: consecutive runs of `packetSize`
// make one packet.
struct RaySet {
    std::string name;
    std::vector<Ray> rays;
    std::vector<float> tMax;
};

// Camera rays from `eye` toward `target` over a square of view, in tiles of side x side pixels,
// tile after tile, so that each packet of side * side rays is one tile.
RaySet cameraTiles(const glm::vec3& eye, const glm::vec3& target, float halfWidth, int pixels, int side) {
    RaySet set{"camera tiles " + std::to_string(side) + "x" + std::to_string(side), {}, {}};
    const glm::vec3 forward = glm::normalize(target - eye);
    const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
    const glm::vec3 up = glm::cross(right, forward);
    for (int ty = 0; ty < pixels; ty += side) {
        for (int tx = 0; tx < pixels; tx += side) {
            for (int y = ty; y < ty + side; ++y) {
                for (int x = tx; x < tx + side; ++x) {
                    const float u = halfWidth * ((2.0f * (static_cast<float>(x) + 0.5f)) / static_cast<float>(pixels) - 1.0f);
                    const float v = halfWidth * ((2.0f * (static_cast<float>(y) + 0.5f)) / static_cast<float>(pixels) - 1.0f);
                    set.rays.push_back({eye, glm::normalize(forward + u * right + v * up)});
                    set.tMax.push_back(inf);
                }
            }
        }
    }
    return set;
}

// Rays from one eye aimed exactly at the mesh's vertices and at points of its edges (midpoints and
// lerps), the directions unnormalized: coherent packets whose rays pass through shared vertices and
// edges, where edge functions are exactly zero.
RaySet throughVerticesAndEdges(const Mesh& mesh, const glm::vec3& eye, Random& random) {
    RaySet set{"through vertices and edges", {}, {}};
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        const auto& triangle = mesh.triangles[i];
        const glm::vec3 a = mesh.positions[triangle[0]];
        const glm::vec3 b = mesh.positions[triangle[1]];
        const glm::vec3 target = i % 3 == 0 ? a : i % 3 == 1 ? 0.5f * (a + b) : a + random.nextFloat() * (b - a);
        set.rays.push_back({eye, target - eye});
        set.tMax.push_back(inf);
    }
    return set;
}

// Random rays: random origins around the mesh, random directions with zero components in every 8th.
RaySet incoherent(int count, float extent, Random& random) {
    RaySet set{"random rays", {}, {}};
    for (int i = 0; i < count; ++i) {
        glm::vec3 d = randomPoint(random, 1.0f);
        if (i % 8 == 0) {
            d[i / 8 % 3] = (i / 24) % 2 == 0 ? 0.0f : -0.0f;
        }
        if (!(glm::dot(d, d) > 0.0f)) {
            d = {0.0f, 0.0f, 1.0f};
        }
        set.rays.push_back({randomPoint(random, extent), d});
        set.tMax.push_back(i % 3 == 0 ? inf : extent * random.nextFloat());
    }
    return set;
}

// Shadow rays toward one light from the hits of `primary` (single-ray hits, offset off the
// surface), limited to the light's distance, in the primary rays' order; a missed primary ray
// leaves its lane inactive (tMax 0 marks it).
template <int W>
RaySet shadowsToward(Isa isa, const BlockedTriangles<W>& mesh, const RaySet& primary, const glm::vec3& light, float scale) {
    RaySet set{"shadow rays of " + primary.name, {}, {}};
    for (const Ray& ray : primary.rays) {
        BlockHit hit;
        if (!kernel::closestHit(isa, mesh, ray, inf, false, TriangleTest::watertight, hit)) {
            set.rays.push_back(ray);
            set.tMax.push_back(0.0f);
            continue;
        }
        const glm::vec3 p0 = mesh.corner(hit.triangle, 0), p1 = mesh.corner(hit.triangle, 1),
                        p2 = mesh.corner(hit.triangle, 2);
        const glm::vec3 point = (1.0f - hit.b1 - hit.b2) * p0 + hit.b1 * p1 + hit.b2 * p2;
        const glm::vec3 normal = glm::normalize(glm::cross(p1 - p0, p2 - p0));
        const glm::vec3 origin = offsetRayOriginToward(point, normal, light - point, scale);
        const glm::vec3 span = light - origin;
        const float length = glm::length(span);
        set.rays.push_back({origin, span / length});
        set.tMax.push_back(length);
    }
    return set;
}

// Rays toward a corner of every 4th box of the mesh's tree (each child's lower or upper corner, in
// turn) from origins spread over a region several times the mesh's size, below and before it, so
// every direction has the same signs, each ray 16 times over: a packet of 16 is one ray (the packet
// walk's interval over its origins and directions is a point, as tight as the per-ray test), one of
// 64 four far-apart rays (a wide interval), and every ray enters a box exactly at a corner, where
// entry and exit distances are equal to within rounding and an interval test that bounded them the
// wrong way (or left out the exit enlargement) would set aside a child that the ray's own test enters.
template <int W>
RaySet towardBoxCorners(const BlockedTriangles<W>& mesh, Random& random) {
    RaySet set{"toward box corners", {}, {}};
    int box = 0;
    for (const auto& node : mesh.tree.nodes()) {
        for (int c = 0; c < W; ++c) {
            if (!(node.lower[0][c] <= node.upper[0][c]) || box++ % 4 != 0) {
                continue;  // an empty slot, or not one of every 4th box
            }
            const auto& plane = c % 2 == 0 ? node.lower : node.upper;
            const glm::vec3 corner(plane[0][c], plane[1][c], plane[2][c]);
            const glm::vec3 origin =
                corner - glm::vec3(2.0f + 4.0f * random.nextFloat(), 3.0f + 4.0f * random.nextFloat(),
                                   2.5f + 4.0f * random.nextFloat());
            for (int copy = 0; copy < 16; ++copy) {
                set.rays.push_back({origin, corner - origin});
                set.tMax.push_back(inf);
            }
        }
    }
    return set;
}

struct Tally {
    long long rays = 0;
    long long hits = 0;
    long long blocked = 0;
    long long misses = 0;  // rays that hit nothing (a leak, for rays from inside a closed mesh)
};

// Packs the set into packets of `packetSize` (every 5th packet with every 3rd lane inactive, to
// exercise the active mask) and compares every lane with the single-ray walk.
template <int W>
void expectPacketsAgreeWithSingleRays(Isa isa, const BlockedTriangles<W>& mesh, const RaySet& set, int packetSize, bool cull,
                                      Tally& tally) {
    SCOPED_TRACE(set.name + ", packets of " + std::to_string(packetSize) + (cull ? ", culling back faces" : ""));
    for (std::size_t first = 0, packetIndex = 0; first < set.rays.size(); first += packetSize, ++packetIndex) {
        RayPacket packet;
        for (std::size_t i = first; i < std::min(set.rays.size(), first + packetSize); ++i) {
            packet.add(set.rays[i], set.tMax[i]);
            if (set.tMax[i] == 0.0f || (packetIndex % 5 == 4 && (i - first) % 3 == 1)) {
                packet.active &= ~(Mask{1} << (i - first));
            }
        }
        BlockHit hits[RayPacket::capacity];
        const Mask found = kernel::closestHits(isa, mesh, packet, cull, TriangleTest::watertight, hits);
        const Mask blocked = kernel::anyHits(isa, mesh, packet, cull, TriangleTest::watertight);
        ASSERT_EQ(found & ~packet.active, 0u);
        ASSERT_EQ(blocked & ~packet.active, 0u);
        for (int lane = 0; lane < packet.size; ++lane) {
            if (((packet.active >> lane) & 1u) == 0) {
                continue;
            }
            const Ray& ray = packet.ray[lane];
            const std::size_t r = first + static_cast<std::size_t>(lane);
            BlockHit single;
            const bool singleFound = kernel::closestHit(isa, mesh, ray, packet.tMax[lane], cull, TriangleTest::watertight, single);
            const bool singleBlocked = kernel::anyHit(isa, mesh, ray, packet.tMax[lane], cull, TriangleTest::watertight);
            ++tally.rays;
            ASSERT_EQ(((found >> lane) & 1u) != 0, singleFound) << "ray " << r;
            ASSERT_EQ(((blocked >> lane) & 1u) != 0, singleBlocked) << "ray " << r;
            tally.blocked += singleBlocked ? 1 : 0;
            if (!singleFound) {
                ++tally.misses;
                continue;
            }
            ++tally.hits;
            const BlockHit& hit = hits[lane];
            ASSERT_EQ(hit.triangle, single.triangle) << "ray " << r;
            ASSERT_EQ(hit.corner, single.corner) << "ray " << r;
            ASSERT_EQ(hit.stride, single.stride) << "ray " << r;
            ASSERT_EQ(bits(hit.t), bits(single.t)) << "ray " << r;
            ASSERT_EQ(bits(hit.b1), bits(single.b1)) << "ray " << r;
            ASSERT_EQ(bits(hit.b2), bits(single.b2)) << "ray " << r;
        }
    }
}

// How many of the set's packets of `packetSize` hold rays whose watertight frames (Woop, Benthin,
// Wald 2013: the dominant axis of the direction and its sign) differ.
int packetsOfMixedAxes(const RaySet& set, std::size_t packetSize) {
    int mixed = 0;
    for (std::size_t first = 0; first < set.rays.size(); first += packetSize) {
        const WatertightRay lead(set.rays[first]);
        for (std::size_t i = first + 1; i < std::min(set.rays.size(), first + packetSize); ++i) {
            const WatertightRay frame(set.rays[i]);
            if (frame.kx() != lead.kx() || frame.ky() != lead.ky() || frame.kz() != lead.kz()) {
                ++mixed;
                break;
            }
        }
    }
    return mixed;
}

struct Setting {
    int leafSize;
    AABBoxTree::Builder builder;
};
const Setting settings[] = {{4, AABBoxTree::Builder::sah}, {1, AABBoxTree::Builder::sah}, {8, AABBoxTree::Builder::midpoint}};

template <int W>
void expectPacketsAgreeOnMeshes(Isa isa) {
    const Mesh sphere = makeIcosphere(5, glm::vec3(0.2f, -0.1f, 0.3f), 1.5f, false, 0);
    const Mesh grid = makeGrid(glm::vec3(0.0f), 4.0f, 4.0f, 24, 24, 0);
    long long rays = 0;
    for (const Setting& setting : settings) {
        SCOPED_TRACE("leaf size " + std::to_string(setting.leafSize));
        for (const Mesh* mesh : {&sphere, &grid}) {
            const KernelMesh<W> kernelMesh(*mesh, setting.leafSize, setting.builder);
            const BlockedTriangles<W>& blocked = kernelMesh.blocked;
            Random random(77u, 5u);
            const glm::vec3 eye = mesh == &sphere ? glm::vec3(0.7f, 1.1f, 5.0f) : glm::vec3(0.9f, 3.0f, 2.5f);
            for (const int side : {4, 8}) {
                const RaySet tiles = cameraTiles(eye, glm::vec3(0.0f), 0.6f, 160, side);
                const RaySet shadows = shadowsToward(isa, blocked, tiles, glm::vec3(-3.0f, 4.0f, 2.0f), 4.0f);
                for (const RaySet* set : {&tiles, &shadows}) {
                    Tally tally;
                    expectPacketsAgreeWithSingleRays(isa, blocked, *set, side * side, false, tally);
                    expectPacketsAgreeWithSingleRays(isa, blocked, *set, side * side, true, tally);
                    // The packets see the mesh, and the sphere shadows some of itself (a grid cannot).
                    if (set == &tiles) {
                        EXPECT_GT(tally.hits, tally.rays / 8);
                    } else if (mesh == &sphere) {
                        EXPECT_GT(tally.blocked, tally.rays / 20);
                    }
                    rays += tally.rays;
                }
            }
            // A view so wide that the direction's dominant axis changes inside tiles: a packet's
            // leaf test across rays takes the rays of each permutation of the watertight frame's
            // axes apart.
            const RaySet wide = cameraTiles(eye, glm::vec3(0.0f), 2.5f, 64, 8);
            EXPECT_GT(packetsOfMixedAxes(wide, 64), 0);
            const RaySet wideShadows = shadowsToward(isa, blocked, wide, glm::vec3(-3.0f, 4.0f, 2.0f), 4.0f);
            for (const RaySet* set : {&wide, &wideShadows}) {
                Tally tally;
                expectPacketsAgreeWithSingleRays(isa, blocked, *set, 64, false, tally);
                expectPacketsAgreeWithSingleRays(isa, blocked, *set, 16, true, tally);
                rays += tally.rays;
            }
            const RaySet edges = throughVerticesAndEdges(*mesh, eye, random);
            const RaySet scattered = incoherent(20000, 3.0f, random);
            const RaySet corners = towardBoxCorners(blocked, random);
            for (const RaySet* set : {&edges, &scattered, &corners}) {
                // 61: the packet's rays are copied four at a time and the rest one by one, and the
                // last register of P lanes is padded (PacketRays).
                for (const int size : {16, 61, 64}) {
                    Tally tally;
                    expectPacketsAgreeWithSingleRays(isa, blocked, *set, size, false, tally);
                    rays += tally.rays;
                }
            }
        }
    }
    EXPECT_GT(rays, 1000000);
}

// The closed meshes of the watertightness workload, rays from inside in packets: none may leak.
template <int W>
void expectClosedMeshesLeakNoRayInPackets(Isa isa) {
    for (const ClosedMeshCase& closed : closedMeshCases()) {
        SCOPED_TRACE(closed.name);
        const KernelMesh<W> kernelMesh(closed.mesh, 4, AABBoxTree::Builder::sah);
        const std::vector<Ray> probes = closedMeshProbeRays(closed.mesh, closed.interior, 40000, 4242u);
        const RaySet set{"rays from inside", probes, std::vector<float>(probes.size(), inf)};
        for (const int size : {16, 64}) {
            Tally tally;
            expectPacketsAgreeWithSingleRays(isa, kernelMesh.blocked, set, size, false, tally);
            EXPECT_EQ(tally.misses, 0) << tally.misses << " of " << tally.rays << " rays leak";
            EXPECT_EQ(tally.blocked, tally.rays);
        }
    }
}

// Whether this CPU runs the kernel of `isa`; the tests of a kernel it cannot run are skipped.
bool runs(Isa isa) {
    const std::vector<Isa> isas = supportedIsas();
    return std::find(isas.begin(), isas.end(), isa) != isas.end();
}

}  // namespace

TEST(Packet, Sse2PacketsGiveEachRayItsSingleRayHit) {
    expectPacketsAgreeOnMeshes<4>(Isa::sse2);
}

TEST(Packet, Avx2PacketsGiveEachRayItsSingleRayHit) {
    if (!runs(Isa::avx2)) {
        GTEST_SKIP() << "this CPU has no AVX2";
    }
    expectPacketsAgreeOnMeshes<8>(Isa::avx2);
}

// Sixteen rays to a register over the 8-wide tree (src/geometry/WideKernelAvx512.cpp).
TEST(Packet, Avx512PacketsGiveEachRayItsSingleRayHit) {
    if (!runs(Isa::avx512)) {
        GTEST_SKIP() << "this CPU has no AVX-512 (F, VL and DQ), so the AVX-512 kernel is not tested here";
    }
    expectPacketsAgreeOnMeshes<8>(Isa::avx512);
}

TEST(Packet, Sse2PacketsLeakNoRayFromInsideClosedMeshes) {
    expectClosedMeshesLeakNoRayInPackets<4>(Isa::sse2);
}

TEST(Packet, Avx2PacketsLeakNoRayFromInsideClosedMeshes) {
    if (!runs(Isa::avx2)) {
        GTEST_SKIP() << "this CPU has no AVX2";
    }
    expectClosedMeshesLeakNoRayInPackets<8>(Isa::avx2);
}

TEST(Packet, Avx512PacketsLeakNoRayFromInsideClosedMeshes) {
    if (!runs(Isa::avx512)) {
        GTEST_SKIP() << "this CPU has no AVX-512 (F, VL and DQ), so the AVX-512 kernel is not tested here";
    }
    expectClosedMeshesLeakNoRayInPackets<8>(Isa::avx512);
}

// Of triangles hit at equal t the first in tree order wins, whatever order a walk meets them in: so
// the 4-wide and the 8-wide tree, which visit leaves in different orders, return the same triangle
// (tree-order index) with the same t for every ray, including rays through shared vertices and edges,
// on each kernel of the 8-wide tree (AVX2, AVX-512) this CPU has.
TEST(Packet, FourAndEightWideTreesReturnTheSameTriangleForEveryRay) {
    if (!runs(Isa::avx2)) {
        GTEST_SKIP() << "this CPU has no AVX2, so it runs one width only";
    }
    Random random(12u, 4u);
    long long rays = 0;
    for (const ClosedMeshCase& closed : closedMeshCases()) {
        SCOPED_TRACE(closed.name);
        const KernelMesh<4> narrow(closed.mesh, 4, AABBoxTree::Builder::sah);
        const KernelMesh<8> wide(closed.mesh, 4, AABBoxTree::Builder::sah);
        std::vector<Ray> probes = closedMeshProbeRays(closed.mesh, closed.interior, 20000, 99u);
        const RaySet outside = throughVerticesAndEdges(closed.mesh, closed.interior + glm::vec3(3.0f, 2.0f, 4.0f), random);
        probes.insert(probes.end(), outside.rays.begin(), outside.rays.end());
        for (const Isa isa : supportedIsas()) {
            if (treeWidth(isa) != 8) {
                continue;
            }
            SCOPED_TRACE(isaName(isa));
            for (std::size_t r = 0; r < probes.size(); ++r) {
                BlockHit a, b;
                const bool hitA = kernel::closestHit(narrow.blocked, probes[r], inf, false, TriangleTest::watertight, a);
                const bool hitB = kernel::closestHit(isa, wide.blocked, probes[r], inf, false, TriangleTest::watertight, b);
                ASSERT_EQ(hitA, hitB) << "ray " << r;
                if (hitA) {
                    ASSERT_EQ(a.triangle, b.triangle) << "ray " << r;
                    ASSERT_EQ(bits(a.t), bits(b.t)) << "ray " << r;
                    ASSERT_EQ(bits(a.b1), bits(b.b1)) << "ray " << r;
                    ASSERT_EQ(bits(a.b2), bits(b.b2)) << "ray " << r;
                }
                ++rays;
            }
        }
    }
    EXPECT_GT(rays, 100000);
}

// Scene::intersect and Scene::occluded for a packet against the same for each ray alone, on a scene
// of meshes under transforms, a sphere and a plane (objects apart, so no two tie), on every
// instruction set: the same t, point, normal and material bits, and the same blocked flags.
TEST(Packet, ScenePacketsGiveEachRayItsSingleRayHitAndShadow) {
    for (const Isa isa : supportedIsas()) {
        SCOPED_TRACE(isaName(isa));
        Scene scene;
        scene.addMaterial(Material{});
        scene.addMaterial(Material{});
        auto ball = std::make_unique<TriangleSoup>(makeIcosphere(4, glm::vec3(0.0f), 1.0f, true, 1), TreeSettings{4, AABBoxTree::Builder::sah, isa});
        ball->setTransform(Transform::fromComponents({-1.2f, 0.3f, 0.0f}, {10.0f, 25.0f, 0.0f}, {1.0f, 0.7f, 1.3f}));
        scene.addObject(std::move(ball));
        auto box = std::make_unique<TriangleSoup>(makeCube(glm::vec3(0.0f), glm::vec3(1.0f), 0), TreeSettings{4, AABBoxTree::Builder::sah, isa});
        box->setTransform(Transform::fromComponents({1.3f, -0.2f, -0.5f}, {0.0f, 40.0f, 15.0f}, {1.0f, 1.0f, 1.0f}));
        scene.addObject(std::move(box));
        scene.addObject(std::make_unique<TriangleSoup>(makeGrid(glm::vec3(0.0f, -1.5f, 0.0f), 6.0f, 6.0f, 16, 16, 1),
                                                       TreeSettings{4, AABBoxTree::Builder::sah, isa}));
        scene.addObject(std::make_unique<Sphere>(glm::vec3(0.2f, 1.6f, -1.0f), 0.5f));
        scene.addObject(std::make_unique<Plane>(glm::vec3(0.0f, -2.0f, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
        scene.build(isa);
        const glm::vec3 light(2.0f, 5.0f, 3.0f);
        long long hitCount = 0, blockedCount = 0;
        for (const int side : {4, 8}) {
            const RaySet tiles = cameraTiles(glm::vec3(0.5f, 1.5f, 6.0f), glm::vec3(0.0f), 0.7f, 96, side);
            const int size = side * side;
            for (std::size_t first = 0; first < tiles.rays.size(); first += static_cast<std::size_t>(size)) {
                RayPacket primary;
                for (int i = 0; i < size; ++i) {
                    primary.add(tiles.rays[first + static_cast<std::size_t>(i)], inf);
                }
                SurfaceHit hits[RayPacket::capacity];
                const Mask found = scene.intersect(primary, hits);
                RayPacket shadow;
                for (int i = 0; i < size; ++i) {
                    SurfaceHit single;
                    const bool singleFound = scene.intersect(primary.ray[i], inf, single);
                    ASSERT_EQ(((found >> i) & 1u) != 0, singleFound) << "ray " << first + static_cast<std::size_t>(i);
                    if (!singleFound) {
                        shadow.add(primary.ray[i], 0.0f);
                        shadow.active &= ~(Mask{1} << i);
                        continue;
                    }
                    const SurfaceHit& hit = hits[i];
                    ASSERT_EQ(bits(hit.t), bits(single.t));
                    for (int axis = 0; axis < 3; ++axis) {
                        ASSERT_EQ(bits(hit.point[axis]), bits(single.point[axis]));
                        ASSERT_EQ(bits(hit.geometricNormal[axis]), bits(single.geometricNormal[axis]));
                        ASSERT_EQ(bits(hit.shadingNormal[axis]), bits(single.shadingNormal[axis]));
                    }
                    ASSERT_EQ(hit.materialIndex, single.materialIndex);
                    ++hitCount;
                    const glm::vec3 origin = offsetRayOriginToward(single.point, single.geometricNormal,
                                                                   light - single.point, scene.scale());
                    const float length = glm::length(light - origin);
                    shadow.add({origin, (light - origin) / length}, length);
                }
                const Mask blocked = scene.occluded(shadow);
                ASSERT_EQ(blocked & ~shadow.active, 0u);
                for (int i = 0; i < size; ++i) {
                    if (((shadow.active >> i) & 1u) != 0) {
                        const bool singleBlocked = scene.occluded(shadow.ray[i], shadow.tMax[i]);
                        ASSERT_EQ(((blocked >> i) & 1u) != 0, singleBlocked) << "shadow ray " << i;
                        blockedCount += singleBlocked ? 1 : 0;
                    }
                }
            }
        }
        // The view sees the objects and the plane, and some of them shadow others.
        EXPECT_GT(hitCount, 2 * 96 * 96 / 3);
        EXPECT_GT(blockedCount, 500);
    }
}
