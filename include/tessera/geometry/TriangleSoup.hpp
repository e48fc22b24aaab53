#pragma once

#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/Object.hpp"
#include "tessera/geometry/Triangle.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace tessera {

// A set of triangles, not necessarily connected, under an AABBoxTree (the report's TriangleSoup).
// The data the traversal touches (three corner positions per triangle, in tree order) is stored
// apart from the shading attributes it does not (vertex indices, material, and the per-vertex
// normals and uvs they index), so that a ray's walk through the tree reads 36 bytes per triangle.
class TriangleSoup final : public Object {
public:
    // Builds the tree over the mesh's triangles. Material indices refer to the scene's materials.
    // With cullBackfaces, a triangle is invisible to rays that arrive at its back
    // ((p1 - p0) x (p2 - p0) points away from the ray's origin side), for every kind of ray.
    TriangleSoup(Mesh mesh, const TreeSettings& tree, bool cullBackfaces = false,
                 TriangleTest test = TriangleTest::watertight);
    // The report's layout: independent triangles, each with its own corners, normals and uvs.
    TriangleSoup(const std::vector<Triangle>& triangles, const TreeSettings& tree, bool cullBackfaces = false,
                 TriangleTest test = TriangleTest::watertight);

    const char* typeName() const override { return "mesh"; }
    std::size_t triangleCount() const override { return corners_.size(); }
    Triangle triangle(std::size_t treeOrderIndex) const;  // assembled in the report's layout
    const AABBoxTree& tree() const { return tree_; }
    TriangleTest triangleTest() const { return test_; }
    // Bytes held by the triangles, their attributes and the tree.
    std::size_t memoryBytes() const;

protected:
    bool intersectLocal(const Ray& localRay, float tMax, LocalHit& hit) const override;
    bool occludedLocal(const Ray& localRay, float tMax) const override;
    AABB localBounds() const override;

private:
    struct Corners {
        glm::vec3 p0, p1, p2;
    };
    struct ShadingRecord {
        std::array<std::uint32_t, 3> vertices;
        int material;
    };

    std::vector<Corners> corners_;         // tree order
    std::vector<ShadingRecord> shading_;   // tree order
    std::vector<glm::vec3> vertexNormals_; // empty, or one per vertex
    std::vector<glm::vec2> vertexUvs_;     // empty, or one per vertex
    AABBoxTree tree_;
    bool cullBackfaces_;
    TriangleTest test_;

    template <class RayTriangleTest>
    bool closestHit(const Ray& ray, const RayTriangleTest& hitTest, float tMax, LocalHit& hit) const;
    template <class RayTriangleTest>
    bool anyHit(const Ray& ray, const RayTriangleTest& hitTest, float tMax) const;
};

}  // namespace tessera
