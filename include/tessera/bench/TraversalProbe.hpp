#pragma once

#include "tessera/core/Ray.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/scene/Scene.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace tessera {

// Bench-side traversal: a world-space copy of triangles under one AABBoxTree (the report's layout),
// walked by the tree's own AABBoxTree::traverse with callbacks of the bench's: they count how many
// nodes and triangles a ray visits, and swap the robust box test for a plain one to show what it
// buys. The renderer's instantiation of the walk has no-op hooks, so it pays nothing for them.

// The box test of the walk. robust: detail::hitNode, the renderer's (NaN-safe plane selection by
// the sign bit, exit distance enlarged by 1 + 2 gamma(3), pbrt-v4 sec. 6.8.2). plain: the textbook
// slab test (Kay and Kajiya 1986) with the same plane selection and no enlargement, so a box that
// the ray only touches can be culled by rounding.
enum class BoxTest { robust, plain };

const char* boxTestName(BoxTest test);
const char* triangleTestName(TriangleTest test);

// What one or more walks visited: nodes entered (inner and leaf) and triangles tested.
struct TraversalCounts {
    std::uint64_t rays = 0;
    std::uint64_t nodes = 0;
    std::uint64_t triangles = 0;
    std::uint64_t hits = 0;

    void add(const TraversalCounts& other);
    double nodesPerRay() const { return rays > 0 ? static_cast<double>(nodes) / static_cast<double>(rays) : 0.0; }
    double trianglesPerRay() const {
        return rays > 0 ? static_cast<double>(triangles) / static_cast<double>(rays) : 0.0;
    }
};

class FlatTriangles {
public:
    struct Corners {
        glm::vec3 p0, p1, p2;
    };

    // Builds the tree over the triangles (in any order; they are kept in tree order).
    FlatTriangles(const std::vector<Corners>& triangles, const TreeSettings& settings);
    // Every triangle of the scene's meshes, carried to world space by its object's transform (the
    // renderer keeps a tree per mesh under a top-level tree; this is one tree over all of them, the
    // report's layout). Spheres, cones and planes are left out.
    static FlatTriangles fromScene(const Scene& scene, const TreeSettings& settings);
    static FlatTriangles fromMesh(const Mesh& mesh, const TreeSettings& settings);

    std::size_t size() const { return corners_.size(); }
    const AABBoxTree& tree() const { return tree_; }

    // Closest hit with 0 < t < tMax; fills t on a hit. `counts` (may be null) gathers the visit.
    bool closestHit(const Ray& ray, float tMax, float& t, BoxTest box, TriangleTest triangle,
                    TraversalCounts* counts = nullptr) const;

private:
    // AABBoxTree::traverse with BoxTester (detail::RobustBoxTest or the plain one) and callbacks that
    // count the nodes entered and the triangles tested.
    template <class BoxTester, class TriangleHit>
    bool walk(const Ray& ray, float tMax, float& t, const TriangleHit& triangleHit, TraversalCounts* counts) const;

    std::vector<Corners> corners_;  // tree order
    AABBoxTree tree_;
};

}  // namespace tessera
