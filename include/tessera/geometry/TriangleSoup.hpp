#pragma once

#include "tessera/core/Isa.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/Object.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleBlock.hpp"
#include "tessera/geometry/WideKernel.hpp"

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace tessera {

// A set of triangles, not necessarily connected, under an AABBoxTree (the report's TriangleSoup).
// Rays walk a wide tree collapsed from it, in the ray kernel of the instruction set the tree
// settings name (WideKernel.hpp: 4-wide in SSE2, 8-wide in AVX2); the binary tree stays as the
// description of the hierarchy (its leaves fix the tree order of the triangles). The data the
// kernel touches (three corner positions per triangle) is stored apart from the shading attributes
// it does not (vertex indices, material, and the per-vertex normals and uvs they index), in blocks
// of 4 or 8 (BlockedTriangles), so that a ray's walk reads 36 bytes per triangle plus the unused
// lanes of each leaf's last block.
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
    std::size_t triangleCount() const override { return shading_.size(); }
    Triangle triangle(std::size_t treeOrderIndex) const;  // assembled in the report's layout
    int triangleMaterial(std::size_t treeOrderIndex) const { return shading_[treeOrderIndex].material; }
    const AABBoxTree& tree() const { return tree_; }
    Isa isa() const { return isa_; }
    TriangleTest triangleTest() const { return test_; }
    // Bytes held by the triangles, their attributes and the tree.
    std::size_t memoryBytes() const;

    // What a soup is made of, as plain arrays: for a cache of built meshes (io/MeshCache), which
    // stores them and makes the soup again without building it. A cache records layoutVersion and
    // the sizes of these types in its key; bump layoutVersion when what the arrays mean changes.
    static constexpr std::uint32_t layoutVersion = 1;
    struct ShadingRecord {
        std::array<std::uint32_t, 3> vertices;
        int material;
    };
    const std::vector<ShadingRecord>& shadingRecords() const { return shading_; }  // tree order
    const std::vector<glm::vec3>& vertexNormals() const { return vertexNormals_; }
    const std::vector<glm::vec2>& vertexUvs() const { return vertexUvs_; }
    const BlockedTriangles<4>& narrowBlocks() const { return narrow_; }  // empty unless isa() is SSE2
    const BlockedTriangles<8>& wideBlocks() const { return wide_; }      // empty unless isa() is AVX2
    // The soup these arrays were taken from, with the settings it was built with (isa) and its own.
    TriangleSoup(std::vector<ShadingRecord> shading, std::vector<glm::vec3> vertexNormals,
                 std::vector<glm::vec2> vertexUvs, AABBoxTree tree, Isa isa, BlockedTriangles<4> narrow,
                 BlockedTriangles<8> wide, bool cullBackfaces, TriangleTest test);

protected:
    bool intersectLocal(const Ray& localRay, float tMax, LocalHit& hit) const override;
    bool occludedLocal(const Ray& localRay, float tMax) const override;
    RayPacket::Mask intersectLocalPacket(const RayPacket& localRays, LocalHit* hits) const override;
    RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const override;
    AABB localBounds() const override;

private:
    std::vector<ShadingRecord> shading_;   // tree order
    std::vector<glm::vec3> vertexNormals_; // empty, or one per vertex
    std::vector<glm::vec2> vertexUvs_;     // empty, or one per vertex
    AABBoxTree tree_;
    Isa isa_;
    BlockedTriangles<4> narrow_;  // for the SSE2 kernel; empty otherwise
    BlockedTriangles<8> wide_;    // for the AVX2 kernel; empty otherwise
    bool cullBackfaces_;
    TriangleTest test_;

    glm::vec3 corner(std::size_t treeOrderIndex, int c) const;
    template <int W>
    bool closestHit(const BlockedTriangles<W>& mesh, const Ray& ray, float tMax, LocalHit& hit) const;
    template <int W>
    RayPacket::Mask closestHits(const BlockedTriangles<W>& mesh, const RayPacket& rays, LocalHit* hits) const;
    // The hit's point, normals, uv, dp/du, dp/dv and material from the kernel's block, lane and barycentrics.
    template <int W>
    void describeHit(const BlockedTriangles<W>& mesh, const BlockHit& found, LocalHit& hit) const;
};

}  // namespace tessera
