#include "tessera/bench/TraversalProbe.hpp"

#include "tessera/geometry/TriangleSoup.hpp"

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

}  // namespace tessera
