// The ray kernel: the four-lane watertight test against the scalar one bit for bit, and the wide
// tree's walk against the binary tree's over millions of rays, including the hard cases of
// docs/robustness.md (rays through vertices and edges, zero direction components).

#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/core/Isa.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/bench/ClosedMeshes.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleBlock.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/geometry/WideKernel.hpp"

#include "support/FloatBits.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace tessera;
using tessera::testing::bits;
using tessera::testing::randomPoint;

namespace {

constexpr float inf = std::numeric_limits<float>::infinity();

// A direction of random components, one or two of which are +0 or -0 in every 8th.
glm::vec3 randomDirection(Random& random, int i) {
    glm::vec3 d = randomPoint(random, 1.0f);
    if (i % 8 == 0) {
        d[i / 8 % 3] = (i / 24) % 2 == 0 ? 0.0f : -0.0f;
        if ((i / 48) % 2 == 0) {
            d[(i / 8 + 1) % 3] = -0.0f;
        }
    }
    if (!(glm::dot(d, d) > 0.0f)) {
        d.z = 1.0f;
    }
    return d;
}

struct ScalarHit {
    bool hit = false;
    float t = 0.0f, b1 = 0.0f, b2 = 0.0f;
};

}  // namespace

// W triangles sharing vertices and edges (a fan around one point, so that rays aimed at the shared
// vertex or along the shared edges make edge functions exactly zero), or W random ones; rays aimed
// at vertices, edge points and at random, with zero direction components. Each lane of the kernel's
// W-lane test must agree with the scalar test on the same tMax: hit or miss, and t, b1, b2 to the
// bit; it must return the lane of least t (the first of equal t).
template <int W>
void expectLanesAgreeWithScalarTest(Isa isa, int cases) {
    Random random(915u, 3u);
    int lanesHit = 0;
    int aimedAtVertices = 0;
    for (int i = 0; i < cases; ++i) {
        TriangleBlock<W> block{};
        glm::vec3 corners[W][3];
        if (i % 2 == 0) {
            const glm::vec3 center = randomPoint(random, 2.0f);
            glm::vec3 rim[W + 1];
            for (glm::vec3& p : rim) {
                p = center + randomPoint(random, 1.0f);
            }
            for (int lane = 0; lane < W; ++lane) {
                corners[lane][0] = center;
                corners[lane][1] = rim[lane];
                corners[lane][2] = rim[lane + 1];
            }
        } else {
            for (auto& triangle : corners) {
                for (glm::vec3& p : triangle) {
                    p = randomPoint(random, 2.0f);
                }
            }
        }
        for (int lane = 0; lane < W; ++lane) {
            for (int c = 0; c < 3; ++c) {
                block.set(c, lane, corners[lane][c]);
            }
        }
        const glm::vec3 origin = randomPoint(random, 4.0f);
        const int aim = i % 5;
        const glm::vec3& a = corners[i / 5 % W][0];
        const glm::vec3& b = corners[i / 5 % W][1];
        const glm::vec3 edgePoint = aim == 2 ? 0.5f * (a + b) : a + random.nextFloat() * (b - a);
        const glm::vec3 target = aim == 0 ? a : aim == 1 ? b : aim < 4 ? edgePoint : randomPoint(random, 2.0f);
        Ray ray{origin, aim == 4 ? randomDirection(random, i) : target - origin};
        if (!(glm::dot(ray.direction, ray.direction) > 0.0f)) {
            ray.direction = {0.0f, 0.0f, 1.0f};
        }
        const float tMax = i % 3 == 0 ? inf : 8.0f * random.nextFloat();
        const bool cull = i % 7 == 0;
        const int lanes = 1 + i % W;
        const WatertightRay scalar(ray);
        ScalarHit expected[W];
        int expectedLane = -1;
        for (int lane = 0; lane < lanes; ++lane) {
            ScalarHit& e = expected[lane];
            e.hit = scalar.intersect(corners[lane][0], corners[lane][1], corners[lane][2], tMax, e.t, e.b1, e.b2, cull);
            if (e.hit && (expectedLane < 0 || e.t < expected[expectedLane].t)) {
                expectedLane = lane;
            }
            lanesHit += e.hit ? 1 : 0;
        }
        aimedAtVertices += aim < 2 ? 1 : 0;  // through a vertex: edge functions exactly zero
        float t = 0.0f, b1 = 0.0f, b2 = 0.0f;
        const int lane = kernel::closestInBlock(isa, block, lanes, ray, tMax, cull, t, b1, b2);
        ASSERT_EQ(lane, expectedLane) << "case " << i;
        if (lane >= 0) {
            ASSERT_EQ(bits(t), bits(expected[lane].t)) << "case " << i;
            ASSERT_EQ(bits(b1), bits(expected[lane].b1)) << "case " << i;
            ASSERT_EQ(bits(b2), bits(expected[lane].b2)) << "case " << i;
        }
    }
    EXPECT_GT(lanesHit, cases / 10);  // the cases hit often enough to test the hit path
    EXPECT_GT(aimedAtVertices, cases / 3);
}

TEST(KernelWatertightLanes, EveryLaneAgreesWithTheScalarTestBitForBitOnEveryInstructionSet) {
    for (Isa isa : supportedIsas()) {
        SCOPED_TRACE(isaName(isa));
        if (treeWidth(isa) == 8) {
            expectLanesAgreeWithScalarTest<8>(isa, 2000000);
        } else {
            expectLanesAgreeWithScalarTest<4>(isa, 2000000);
        }
    }
}

// The soup's walk (the wide tree over blocks of four or eight, on every instruction set) against the binary tree's walk with the
// scalar watertight test over the same triangles, as the renderer traced before the wide tree, both
// under the kernel's rule for ties and pruning (WideKernel.hpp, kernel::pruneEnlargement): the same
// t to the bit and the same triangle for every ray, also where rays pass through shared vertices
// and edges. Closest and any hit, on a level-6
// icosphere (rays from inside, aimed at vertices and edges) and on a cloud of random triangles, for
// each leaf size and builder.
TEST(KernelWideTree, ClosestAndAnyHitMatchTheBinaryWalkOverMillionsOfRays) {
    std::vector<ClosedMeshCase> meshes;
    for (ClosedMeshCase& c : closedMeshCases()) {
        if (c.name == "icosphere level 6" || c.name == "perturbed icosphere" || c.name == "cube") {
            meshes.push_back(std::move(c));
        }
    }
    {
        Mesh cloud;
        Random random(77u, 5u);
        for (std::uint32_t i = 0; i < 3000; ++i) {
            const glm::vec3 p = randomPoint(random, 3.0f);
            cloud.positions.push_back(p);
            cloud.positions.push_back(p + 0.3f * randomPoint(random, 1.0f));
            cloud.positions.push_back(p + 0.3f * randomPoint(random, 1.0f));
            cloud.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
        }
        meshes.push_back({"random cloud", std::move(cloud), glm::vec3(0.0f)});
    }
    struct Setting {
        int leafSize;
        AABBoxTree::Builder builder;
    };
    const Setting settings[] = {{4, AABBoxTree::Builder::sah}, {1, AABBoxTree::Builder::sah},
                                {8, AABBoxTree::Builder::midpoint}, {2, AABBoxTree::Builder::sah}};
    long long rays = 0;
    for (const Isa isa : supportedIsas()) {
    for (const ClosedMeshCase& mesh : meshes) {
        for (const Setting& setting : settings) {
            SCOPED_TRACE(mesh.name + ", leaf size " + std::to_string(setting.leafSize) + ", " + isaName(isa));
            const TriangleSoup soup(mesh.mesh, TreeSettings{setting.leafSize, setting.builder, isa});
            ASSERT_EQ(soup.isa(), isa);
            // The soup keeps only its wide tree; the binary tree it was collapsed from is built again
            // from the same boxes and for the same wide leaves (the build is deterministic), and its
            // primitive order is the soup's tree order.
            std::vector<AABB> boxes(mesh.mesh.triangles.size());
            for (std::size_t i = 0; i < boxes.size(); ++i) {
                for (const std::uint32_t vertex : mesh.mesh.triangles[i]) {
                    boxes[i].grow(mesh.mesh.positions[vertex]);
                }
            }
            AABBoxTree binary;
            binary.build(boxes, setting.leafSize, setting.builder, nullptr, static_cast<std::uint32_t>(treeWidth(isa)));
            std::vector<Triangle> triangles(soup.triangleCount());
            for (std::size_t i = 0; i < triangles.size(); ++i) {
                triangles[i] = soup.triangle(i);
                for (int c = 0; c < 3; ++c) {
                    ASSERT_EQ(triangles[i].p[c], mesh.mesh.positions[mesh.mesh.triangles[binary.primitiveOrder()[i]][c]]);
                }
            }
            const auto binaryClosest = [&](const Ray& ray, float& tBest, std::size_t& nearest) {
                const WatertightRay sheared(ray);
                nearest = triangles.size();
                tBest = inf;
                // The kernel's rule: least t, and of equal t the first in tree order; boxes pruned
                // only beyond the best t enlarged as the kernel enlarges it.
                float walkLimit = inf;
                binary.traverse(ray, walkLimit, [&](std::uint32_t first, std::uint32_t count, float& tLimit) {
                    for (std::uint32_t i = first; i < first + count; ++i) {
                        float t, b1, b2;
                        const Triangle& c = triangles[i];
                        const bool found = nearest != triangles.size();
                        const float limit = found ? std::nextafter(tBest, inf) : inf;
                        if (sheared.intersect(c.p[0], c.p[1], c.p[2], limit, t, b1, b2) &&
                            (!found || t < tBest || i < nearest)) {
                            tBest = t;
                            nearest = i;
                            tLimit = t * kernel::pruneEnlargement;
                        }
                    }
                    return false;
                });
                return nearest != triangles.size();
            };
            const std::vector<Ray> probes = closedMeshProbeRays(mesh.mesh, mesh.interior, 150000, 4242u);
            Random random(31u, 9u);
            for (std::size_t r = 0; r < probes.size(); ++r) {
                // Rays from inside (the probes) and, for every other one, from outside toward the mesh.
                Ray ray = probes[r];
                if (r % 2 == 1) {
                    ray.origin = mesh.interior + randomPoint(random, 6.0f);
                    ray.direction = probes[r].origin + 0.5f * randomPoint(random, 1.0f) - ray.origin;
                }
                float tExpected = inf;
                std::size_t expectedTriangle = 0;
                const bool expectedHit = binaryClosest(ray, tExpected, expectedTriangle);
                SurfaceHit hit;
                const bool found = soup.intersect(ray, inf, hit);
                ++rays;
                ASSERT_EQ(found, expectedHit) << "ray " << r;
                ASSERT_EQ(soup.occluded(ray, inf), expectedHit) << "ray " << r;
                if (!found) {
                    continue;
                }
                // The same t to the bit and the same triangle (whose interpolated point the soup
                // reports), ties included: both walks keep the least t and, of equal t, the first
                // triangle in tree order, and prune no box a triangle of that t lies in.
                ASSERT_EQ(bits(hit.t), bits(tExpected)) << "ray " << r;
                const Triangle& e = triangles[expectedTriangle];
                float t, b1, b2;
                ASSERT_TRUE(WatertightRay(ray).intersect(e.p[0], e.p[1], e.p[2], inf, t, b1, b2));
                const glm::vec3 point = (1.0f - b1 - b2) * e.p[0] + b1 * e.p[1] + b2 * e.p[2];
                ASSERT_EQ(point, hit.point) << "ray " << r;
            }
        }
    }
    }
    EXPECT_EQ(rays, 16LL * 150000 * static_cast<long long>(supportedIsas().size()));
}
