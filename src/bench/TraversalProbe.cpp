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

// hitNodePlain as AABBoxTree::traverse's BoxTest (the interface of detail::RobustBoxTest).
class PlainBoxTest {
public:
    explicit PlainBoxTest(const Ray& ray) : ray_(ray) {}
    bool node(const AABBoxTree::Node& box, float tMax, float& tNear) const { return hitNodePlain(box, ray_, tMax, tNear); }
    int children(const AABBoxTree::Node* pair, float tMax, float& tLeft, float& tRight) const {
        return (hitNodePlain(pair[0], ray_, tMax, tLeft) ? 1 : 0) | (hitNodePlain(pair[1], ray_, tMax, tRight) ? 2 : 0);
    }

private:
    detail::TraversalRay ray_;
};

}  // namespace

template <class BoxTester, class TriangleHit>
bool FlatTriangles::walk(const Ray& ray, float tMax, float& t, const TriangleHit& triangleHit,
                         TraversalCounts* counts) const {
    TraversalCounts local;
    local.rays = 1;
    bool found = false;
    const auto testLeaf = [&](std::uint32_t first, std::uint32_t count, float& tLimit) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            ++local.triangles;
            float tHit = 0.0f;
            if (triangleHit(corners_[i], tLimit, tHit)) {
                tLimit = tHit;
                t = tHit;
                found = true;
            }
        }
        return false;
    };
    tree_.traverse<BoxTester>(ray, tMax, testLeaf, [&](const AABBoxTree::Node&) { ++local.nodes; });
    local.hits = found ? 1 : 0;
    if (counts != nullptr) {
        counts->add(local);
    }
    return found;
}

bool FlatTriangles::closestHit(const Ray& ray, float tMax, float& t, BoxTest box, TriangleTest triangle,
                               TraversalCounts* counts) const {
    if (triangle == TriangleTest::watertight) {
        const WatertightRay sheared(ray);  // once per ray, as TriangleSoup does
        const auto watertight = [&](const Corners& c, float limit, float& tHit) {
            float b1 = 0.0f;
            float b2 = 0.0f;
            return sheared.intersect(c.p0, c.p1, c.p2, limit, tHit, b1, b2);
        };
        return box == BoxTest::robust ? walk<detail::RobustBoxTest>(ray, tMax, t, watertight, counts)
                                      : walk<PlainBoxTest>(ray, tMax, t, watertight, counts);
    }
    const auto mollerTrumbore = [&](const Corners& c, float limit, float& tHit) {
        float b1 = 0.0f;
        float b2 = 0.0f;
        return intersectMollerTrumbore(ray, c.p0, c.p1, c.p2, limit, tHit, b1, b2);
    };
    return box == BoxTest::robust ? walk<detail::RobustBoxTest>(ray, tMax, t, mollerTrumbore, counts)
                                  : walk<PlainBoxTest>(ray, tMax, t, mollerTrumbore, counts);
}

}  // namespace tessera
