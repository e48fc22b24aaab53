// Google Benchmark micro benchmarks of each intersection routine and the box test, on rays that hit
// and rays that miss (`make bench-micro`). Each case cycles through 256 rays, so that the branch
// predictor cannot learn one ray's path, and hands every result to DoNotOptimize.
#include "tessera/core/AABB.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Cone.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/Triangle.hpp"

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>

#include <limits>
#include <vector>

namespace {

using namespace tessera;

constexpr float infinity = std::numeric_limits<float>::infinity();
constexpr std::size_t rayCount = 256;

// The unit triangle (0,0,0) (1,0,0) (0,1,0) at z = 0 and the box [-1, 1]^3 are the targets. Rays
// start at z = 3 and aim at points of the z = 0 plane: inside the target (hit) or beside it (miss).
std::vector<Ray> raysToward(bool hit, float insideScale, float outsideOffset) {
    Random random(hit ? 11u : 12u, 1u);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < rayCount; ++i) {
        const glm::vec3 origin(random.nextFloat() - 0.5f, random.nextFloat() - 0.5f, 3.0f);
        float u = random.nextFloat();
        float v = random.nextFloat();
        if (u + v > 1.0f) {
            u = 1.0f - u;
            v = 1.0f - v;
        }
        const glm::vec3 target = hit ? glm::vec3(u * insideScale, v * insideScale, 0.0f)
                                     : glm::vec3(outsideOffset + u, outsideOffset + v, 0.0f);
        rays.push_back({origin, glm::normalize(target - origin)});
    }
    return rays;
}

const glm::vec3 p0(0.0f, 0.0f, 0.0f);
const glm::vec3 p1(1.0f, 0.0f, 0.0f);
const glm::vec3 p2(0.0f, 1.0f, 0.0f);

void mollerTrumbore(benchmark::State& state, bool hit) {
    const std::vector<Ray> rays = raysToward(hit, 1.0f, 1.2f);
    std::size_t i = 0;
    for (auto _ : state) {
        float t = 0.0f, b1 = 0.0f, b2 = 0.0f;
        const bool found = intersectMollerTrumbore(rays[i++ % rayCount], p0, p1, p2, infinity, t, b1, b2);
        benchmark::DoNotOptimize(found);
        benchmark::DoNotOptimize(t);
    }
}

// The per-ray set-up (WatertightRay) is paid once per ray in a traversal and shared by its
// triangles; the first case includes it, the second measures the triangle test alone.
void watertightWithSetUp(benchmark::State& state, bool hit) {
    const std::vector<Ray> rays = raysToward(hit, 1.0f, 1.2f);
    std::size_t i = 0;
    for (auto _ : state) {
        float t = 0.0f, b1 = 0.0f, b2 = 0.0f;
        const bool found = intersectWatertight(rays[i++ % rayCount], p0, p1, p2, infinity, t, b1, b2);
        benchmark::DoNotOptimize(found);
        benchmark::DoNotOptimize(t);
    }
}

void watertightTestOnly(benchmark::State& state, bool hit) {
    const std::vector<Ray> rays = raysToward(hit, 1.0f, 1.2f);
    std::vector<WatertightRay> prepared;
    for (const Ray& ray : rays) {
        prepared.emplace_back(ray);
    }
    std::size_t i = 0;
    for (auto _ : state) {
        float t = 0.0f, b1 = 0.0f, b2 = 0.0f;
        const bool found = prepared[i++ % rayCount].intersect(p0, p1, p2, infinity, t, b1, b2);
        benchmark::DoNotOptimize(found);
        benchmark::DoNotOptimize(t);
    }
}

// The robust slab test (AABB::intersect), as the scene's top-level code calls it, the tree's root
// test (detail::hitNode, the same operations on precomputed plane offsets) and its test of an inner
// node's two children (detail::hitChildren, the same on SSE2 lanes; one iteration tests two boxes).
void boxTest(benchmark::State& state, bool hit) {
    const std::vector<Ray> rays = raysToward(hit, 1.0f, 2.5f);
    std::vector<glm::vec3> inverses;
    for (const Ray& ray : rays) {
        inverses.push_back(1.0f / ray.direction);
    }
    AABB box;
    box.grow(glm::vec3(-1.0f));
    box.grow(glm::vec3(1.0f));
    std::size_t i = 0;
    for (auto _ : state) {
        const std::size_t k = i++ % rayCount;
        float tNear = 0.0f;
        const bool found = box.intersect(rays[k], inverses[k], infinity, tNear);
        benchmark::DoNotOptimize(found);
        benchmark::DoNotOptimize(tNear);
    }
}

void nodeTest(benchmark::State& state, bool hit) {
    const std::vector<Ray> rays = raysToward(hit, 1.0f, 2.5f);
    std::vector<detail::TraversalRay> prepared;
    for (const Ray& ray : rays) {
        prepared.emplace_back(ray);
    }
    const AABBoxTree::Node node{glm::vec3(-1.0f), 0u, glm::vec3(1.0f), 0u};
    std::size_t i = 0;
    for (auto _ : state) {
        float tNear = 0.0f;
        const bool found = detail::hitNode(node, prepared[i++ % rayCount], infinity, tNear);
        benchmark::DoNotOptimize(found);
        benchmark::DoNotOptimize(tNear);
    }
}

void childrenTest(benchmark::State& state, bool hit) {
    const std::vector<Ray> rays = raysToward(hit, 1.0f, 2.5f);
    std::vector<detail::TraversalRay> traversal;
    for (const Ray& ray : rays) {
        traversal.emplace_back(ray);
    }
    std::vector<detail::ChildBoxRay> prepared;
    for (const detail::TraversalRay& ray : traversal) {
        prepared.emplace_back(ray);
    }
    AABBoxTree::NodeArray children(2, AABBoxTree::Node{glm::vec3(-1.0f), 0u, glm::vec3(1.0f), 0u});
    std::size_t i = 0;
    for (auto _ : state) {
        float tLeft = 0.0f;
        float tRight = 0.0f;
        const int found = detail::hitChildren(children.data(), prepared[i++ % rayCount], infinity, tLeft, tRight);
        benchmark::DoNotOptimize(found);
        benchmark::DoNotOptimize(tLeft);
        benchmark::DoNotOptimize(tRight);
    }
}

// Analytic shapes through Object::intersect (world-to-local transform included, identity here).
template <class Shape>
void shape(benchmark::State& state, const Shape& object, bool hit) {
    const std::vector<Ray> rays = raysToward(hit, 0.6f, 2.5f);
    std::size_t i = 0;
    for (auto _ : state) {
        SurfaceHit surface;
        const bool found = object.intersect(rays[i++ % rayCount], infinity, surface);
        benchmark::DoNotOptimize(found);
        benchmark::DoNotOptimize(surface.t);
    }
}

void sphere(benchmark::State& state, bool hit) {
    shape(state, Sphere(glm::vec3(0.0f), 1.0f), hit);
}
void cone(benchmark::State& state, bool hit) {
    shape(state, Cone(glm::vec3(0.0f, 0.0f, -1.0f), glm::vec3(0.0f, 0.0f, 1.0f), 1.0f, 2.0f), hit);
}
void plane(benchmark::State& state, bool hit) {
    // Rays aimed at the z = 0 plane hit it wherever they aim; the misses run away from it.
    const Plane object(glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, 1.0f));
    std::vector<Ray> rays = raysToward(true, 1.0f, 0.0f);
    if (!hit) {
        for (Ray& ray : rays) {
            ray.direction = -ray.direction;
        }
    }
    std::size_t i = 0;
    for (auto _ : state) {
        SurfaceHit surface;
        const bool found = object.intersect(rays[i++ % rayCount], infinity, surface);
        benchmark::DoNotOptimize(found);
    }
}

BENCHMARK_CAPTURE(mollerTrumbore, hit, true);
BENCHMARK_CAPTURE(mollerTrumbore, miss, false);
BENCHMARK_CAPTURE(watertightWithSetUp, hit, true);
BENCHMARK_CAPTURE(watertightWithSetUp, miss, false);
BENCHMARK_CAPTURE(watertightTestOnly, hit, true);
BENCHMARK_CAPTURE(watertightTestOnly, miss, false);
BENCHMARK_CAPTURE(boxTest, hit, true);
BENCHMARK_CAPTURE(boxTest, miss, false);
BENCHMARK_CAPTURE(nodeTest, hit, true);
BENCHMARK_CAPTURE(nodeTest, miss, false);
BENCHMARK_CAPTURE(childrenTest, hit, true);
BENCHMARK_CAPTURE(childrenTest, miss, false);
BENCHMARK_CAPTURE(sphere, hit, true);
BENCHMARK_CAPTURE(sphere, miss, false);
BENCHMARK_CAPTURE(cone, hit, true);
BENCHMARK_CAPTURE(cone, miss, false);
BENCHMARK_CAPTURE(plane, hit, true);
BENCHMARK_CAPTURE(plane, miss, false);

}  // namespace

BENCHMARK_MAIN();
