#include "tessera/TraversalProbe.hpp"

#include "tessera/MeshGenerator.hpp"
#include "tessera/Random.hpp"
#include "tessera/TriangleSoup.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace tessera {

const char* boxTestName(BoxTest test) {
    return test == BoxTest::robust ? "robust" : "plain";
}

const char* triangleTestName(TriangleTest test) {
    return test == TriangleTest::watertight ? "watertight" : "Moller-Trumbore";
}

void TraversalCounts::add(const TraversalCounts& other) {
    rays += other.rays;
    nodes += other.nodes;
    triangles += other.triangles;
    hits += other.hits;
}

FlatTriangles::FlatTriangles(const std::vector<Corners>& triangles, const TreeSettings& settings) {
    std::vector<AABB> bounds(triangles.size());
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        bounds[i].grow(triangles[i].p0);
        bounds[i].grow(triangles[i].p1);
        bounds[i].grow(triangles[i].p2);
    }
    tree_.build(bounds, settings.maxLeafSize, settings.builder);
    corners_.reserve(triangles.size());
    for (const std::uint32_t index : tree_.primitiveOrder()) {
        corners_.push_back(triangles[index]);
    }
}

FlatTriangles FlatTriangles::fromScene(const Scene& scene, const TreeSettings& settings) {
    std::vector<Corners> triangles;
    triangles.reserve(scene.triangleCount());
    for (const auto& object : scene.objects()) {
        const auto* soup = dynamic_cast<const TriangleSoup*>(object.get());
        if (soup == nullptr) {
            continue;
        }
        const Transform& transform = object->transform();
        for (std::size_t i = 0; i < soup->triangleCount(); ++i) {
            const Triangle t = soup->triangle(i);
            triangles.push_back({transform.pointToWorld(t.p[0]), transform.pointToWorld(t.p[1]),
                                 transform.pointToWorld(t.p[2])});
        }
    }
    return FlatTriangles(triangles, settings);
}

FlatTriangles FlatTriangles::fromMesh(const Mesh& mesh, const TreeSettings& settings) {
    std::vector<Corners> triangles;
    triangles.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
        triangles.push_back({mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]});
    }
    return FlatTriangles(triangles, settings);
}

namespace {

// The textbook slab test: per axis the entry and exit distances of the slab, the entry plane picked
// by the sign bit of 1 / direction as in the robust test, and no enlargement of the exit distance.
bool hitNodePlain(const AABBoxTree::Node& node, const detail::TraversalRay& ray, float tMax, float& tNear) {
    float enter = 0.0f;
    float exit = tMax;
    for (int axis = 0; axis < 3; ++axis) {
        const float near = (detail::planeAt(node, ray.nearOffset[axis]) - ray.origin[axis]) * ray.inverse[axis];
        const float far = (detail::planeAt(node, ray.farOffset[axis]) - ray.origin[axis]) * ray.inverse[axis];
        enter = near > enter ? near : enter;
        exit = far < exit ? far : exit;
    }
    tNear = enter;
    return enter <= exit;
}

}  // namespace

template <class BoxHit, class TriangleHit>
bool FlatTriangles::walk(const Ray& ray, float tMax, float& t, const BoxHit& boxHit, const TriangleHit& triangleHit,
                         TraversalCounts* counts) const {
    TraversalCounts local;
    local.rays = 1;
    const auto& nodes = tree_.nodes();
    bool found = false;
    const detail::TraversalRay lanes(ray);
    float tRoot = 0.0f;
    if (!nodes.empty() && boxHit(nodes[0], lanes, tMax, tRoot)) {
        struct Entry {
            std::uint32_t node;
            float tEnter;
        };
        // A fixed stack for balanced trees; deeper ones (midpoint splits of clustered centroids)
        // spill into `overflow`, which allocates only then.
        constexpr std::size_t fixedCapacity = 64;
        Entry fixedStack[fixedCapacity];
        std::size_t stackSize = 0;
        std::vector<Entry> overflow;
        const auto push = [&](Entry e) {
            if (stackSize < fixedCapacity) {
                fixedStack[stackSize++] = e;
            } else {
                overflow.push_back(e);
            }
        };
        push({0, tRoot});
        while (stackSize > 0 || !overflow.empty()) {
            Entry entry{};
            if (!overflow.empty()) {
                entry = overflow.back();
                overflow.pop_back();
            } else {
                entry = fixedStack[--stackSize];
            }
            if (entry.tEnter > tMax) {
                continue;
            }
            std::uint32_t current = entry.node;
            for (;;) {
                ++local.nodes;
                const AABBoxTree::Node& node = nodes[current];
                if (node.isLeaf()) {
                    for (std::uint32_t i = 0; i < node.primitiveCount; ++i) {
                        const Corners& c = corners_[node.firstChildOrPrimitive + i];
                        ++local.triangles;
                        float tHit = 0.0f;
                        if (triangleHit(c, tMax, tHit)) {
                            tMax = tHit;
                            t = tHit;
                            found = true;
                        }
                    }
                    break;
                }
                const std::uint32_t left = node.firstChildOrPrimitive;
                const std::uint32_t right = left + 1;
                float tLeft = 0.0f;
                float tRight = 0.0f;
                const bool hitLeft = boxHit(nodes[left], lanes, tMax, tLeft);
                const bool hitRight = boxHit(nodes[right], lanes, tMax, tRight);
                if (!hitLeft && !hitRight) {
                    break;
                }
                if (hitLeft && hitRight) {
                    const bool rightFirst = tRight < tLeft;
                    push({rightFirst ? left : right, rightFirst ? tLeft : tRight});
                    current = rightFirst ? right : left;
                } else {
                    current = hitLeft ? left : right;
                }
            }
        }
    }
    local.hits = found ? 1 : 0;
    if (counts != nullptr) {
        counts->add(local);
    }
    return found;
}

bool FlatTriangles::closestHit(const Ray& ray, float tMax, float& t, BoxTest box, TriangleTest triangle,
                               TraversalCounts* counts) const {
    const auto robust = [](const AABBoxTree::Node& node, const detail::TraversalRay& lanes, float limit, float& near) {
        return detail::hitNode(node, lanes, limit, near);
    };
    const auto plain = [](const AABBoxTree::Node& node, const detail::TraversalRay& lanes, float limit, float& near) {
        return hitNodePlain(node, lanes, limit, near);
    };
    if (triangle == TriangleTest::watertight) {
        const WatertightRay sheared(ray);  // once per ray, as TriangleSoup does
        const auto watertight = [&](const Corners& c, float limit, float& tHit) {
            float b1 = 0.0f;
            float b2 = 0.0f;
            return sheared.intersect(c.p0, c.p1, c.p2, limit, tHit, b1, b2);
        };
        return box == BoxTest::robust ? walk(ray, tMax, t, robust, watertight, counts)
                                      : walk(ray, tMax, t, plain, watertight, counts);
    }
    const auto mollerTrumbore = [&](const Corners& c, float limit, float& tHit) {
        float b1 = 0.0f;
        float b2 = 0.0f;
        return intersectMollerTrumbore(ray, c.p0, c.p1, c.p2, limit, tHit, b1, b2);
    };
    return box == BoxTest::robust ? walk(ray, tMax, t, robust, mollerTrumbore, counts)
                                  : walk(ray, tMax, t, plain, mollerTrumbore, counts);
}

std::vector<ClosedMeshCase> closedMeshCases() {
    std::vector<ClosedMeshCase> cases;
    // Off-origin center and a radius that is not a power of two, so vertex coordinates carry rounding.
    const glm::vec3 center(0.5f, -0.25f, 1.0f);
    for (int level = 0; level <= 7; ++level) {
        cases.push_back({"icosphere level " + std::to_string(level), makeIcosphere(level, center, 1.5f, false, 0),
                         center});
    }
    cases.push_back({"cube", makeCube({0.3f, -0.7f, 0.2f}, {2.0f, 1.3f, 0.7f}, 0), {0.3f, -0.7f, 0.2f}});
    const glm::vec3 perturbedCenter(2.0f, -1.0f, 3.0f);
    Mesh perturbed = makeIcosphere(3, perturbedCenter, 1.0f, false, 0);
    Random random(20240607u, 1u);
    for (glm::vec3& p : perturbed.positions) {
        p = perturbedCenter + (p - perturbedCenter) * (0.7f + 0.6f * random.nextFloat());
    }
    cases.push_back({"perturbed icosphere", std::move(perturbed), perturbedCenter});
    return cases;
}

namespace {

glm::vec3 uniformDirection(Random& random) {
    const float z = 1.0f - 2.0f * random.nextFloat();
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const float phi = glm::two_pi<float>() * random.nextFloat();
    return {r * std::cos(phi), r * std::sin(phi), z};
}

// A lower bound on the distance from `point` to the mesh: the distance to its nearest triangle plane.
float distanceToNearestPlane(const Mesh& mesh, const glm::vec3& point) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 p0(mesh.positions[t[0]]);
        const glm::dvec3 n =
            glm::normalize(glm::cross(glm::dvec3(mesh.positions[t[1]]) - p0, glm::dvec3(mesh.positions[t[2]]) - p0));
        nearest = std::min(nearest, std::fabs(glm::dot(glm::dvec3(point) - p0, n)));
    }
    return static_cast<float>(nearest);
}

}  // namespace

std::vector<Ray> closedMeshProbeRays(const Mesh& mesh, const glm::vec3& interior, int count, std::uint64_t seed) {
    Random random(seed, 7u);
    const float radius = 0.5f * distanceToNearestPlane(mesh, interior);
    const auto index = [&](std::size_t size) {
        return std::min(size - 1, static_cast<std::size_t>(random.nextFloat() * static_cast<float>(size)));
    };
    const auto origin = [&](int i) {
        if (i % 16 == 0) {
            return interior;
        }
        for (;;) {
            const glm::vec3 offset(2.0f * random.nextFloat() - 1.0f, 2.0f * random.nextFloat() - 1.0f,
                                   2.0f * random.nextFloat() - 1.0f);
            if (glm::dot(offset, offset) <= 1.0f) {
                return interior + radius * offset;
            }
        }
    };
    const auto aimed = [](const glm::vec3& from, const glm::vec3& target, int i) {
        const glm::vec3 raw = target - from;
        return Ray{from, i % 2 == 0 ? raw : glm::normalize(raw)};
    };
    std::vector<Ray> rays;
    rays.reserve(static_cast<std::size_t>(count));
    const int towardVertices = count * 3 / 10;
    const int towardEdges = count * 4 / 10;
    for (int i = 0; i < towardVertices; ++i) {
        const auto n = static_cast<std::size_t>(i);
        const std::size_t vertex = n < mesh.positions.size() ? n : index(mesh.positions.size());
        rays.push_back(aimed(origin(i), mesh.positions[vertex], i));
    }
    for (int i = 0; i < towardEdges; ++i) {
        const auto& t = mesh.triangles[index(mesh.triangles.size())];
        const auto corner = static_cast<std::size_t>(i % 3);
        const glm::vec3& a = mesh.positions[t[corner]];
        const glm::vec3& b = mesh.positions[t[(corner + 1) % 3]];
        const glm::vec3 target = (i / 2) % 2 == 0 ? 0.5f * (a + b) : a + random.nextFloat() * (b - a);
        rays.push_back(aimed(origin(i), target, i));
    }
    for (int i = static_cast<int>(rays.size()); i < count; ++i) {
        glm::vec3 direction = uniformDirection(random);
        if (i % 8 == 0) {
            // One or two components exactly zero, of either sign: axis-parallel and in-plane rays.
            const int axis = i / 8 % 3;
            direction[axis] = (i / 24) % 2 == 0 ? 0.0f : -0.0f;
            if ((i / 48) % 2 == 0) {
                direction[(axis + 1) % 3] = 0.0f;
            }
            if (!(glm::dot(direction, direction) > 0.0f)) {
                direction[(axis + 2) % 3] = 1.0f;
            }
        }
        rays.push_back({origin(i), direction});
    }
    return rays;
}

}  // namespace tessera
