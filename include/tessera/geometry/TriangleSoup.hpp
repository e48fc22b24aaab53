#pragma once

#include "tessera/core/DefaultInitAllocator.hpp"
#include "tessera/core/Isa.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/LaneByLaneShape.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleBlock.hpp"
#include "tessera/geometry/WideKernel.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace tessera {

// A set of triangles, not necessarily connected, under an AABBoxTree (the report's TriangleSoup).
// The soup builds the binary SAH tree over its triangles (AABBoxTree: its leaves fix the tree
// order of the triangles) and keeps what rays walk: the wide tree collapsed from it, in the ray
// kernel of the instruction set the tree settings name (WideKernel.hpp: 4-wide in SSE2, 8-wide in
// AVX2), over the triangles' corners laid out for tests of 4 or 8 at once (BlockedTriangles). The
// binary tree is dropped once collapsed. The data the kernel touches (three corner positions per
// triangle, 36 bytes, no padding) is stored apart from the shading attributes it does not (vertex
// indices, material, and the per-vertex normals and uvs they index).
// A built soup's arrays never change, and a copy shares them: N objects that show one mesh (the
// `mesh` objects that name one OBJ file, SceneBuilder) hold its triangles and tree once, each with
// its own transform and material (Object), which carries rays into the shared local space.
class TriangleSoup final : public LaneByLaneShape<TriangleSoup> {
public:
    struct ShadingRecord {
        std::array<std::uint32_t, 3> vertices;
        int material;
    };
    // One per triangle, tree order; resize() leaves the records unwritten for the build to fill.
    using ShadingRecords = std::vector<ShadingRecord, DefaultInitAllocator<ShadingRecord, alignof(ShadingRecord)>>;
    // What a built soup consists of, as plain arrays (per triangle in tree order): what a mesh
    // cache stores (parts()) and hands back (the constructor from Parts) instead of building again.
    struct Parts {
        Isa isa = Isa::sse2;                   // whose kernel walks it: sse2 uses narrow, avx2 wide
        BlockedTriangles<4> narrow;            // empty unless isa is sse2
        BlockedTriangles<8> wide;              // empty unless isa is avx2
        ShadingRecords shading;
        std::vector<glm::vec3> vertexNormals;  // empty, or one per vertex
        std::vector<glm::vec2> vertexUvs;      // empty, or one per vertex
    };

    // Builds the tree over the mesh's triangles. Material indices refer to the scene's materials.
    // With cullBackfaces, a triangle is invisible to rays that arrive at its back
    // ((p1 - p0) x (p2 - p0) points away from the ray's origin side), for every kind of ray.
    TriangleSoup(Mesh mesh, const TreeSettings& tree, bool cullBackfaces = false,
                 TriangleTest test = TriangleTest::watertight);
    // The report's layout: independent triangles, each with its own corners, normals and uvs.
    TriangleSoup(const std::vector<Triangle>& triangles, const TreeSettings& tree, bool cullBackfaces = false,
                 TriangleTest test = TriangleTest::watertight);
    // A soup from the parts of one built before, without building. Throws std::invalid_argument,
    // naming what is wrong, when the parts are not consistent (BlockedTriangles::checkConsistency,
    // and vertex indices inside the normals and uvs) or their kernel is not one this CPU runs; what
    // passes cannot make a ray's walk or a hit's lookup read outside the arrays.
    explicit TriangleSoup(Parts parts, bool cullBackfaces = false, TriangleTest test = TriangleTest::watertight);

    const char* typeName() const override { return "mesh"; }
    std::size_t triangleCount() const override { return parts_->shading.size(); }
    Triangle triangle(std::size_t treeOrderIndex) const;  // assembled in the report's layout
    // The material of the triangle at tree-order index i, without assembling the triangle.
    int triangleMaterial(std::size_t treeOrderIndex) const { return parts_->shading[treeOrderIndex].material; }
    // Whether some triangle has a vertex normal other than zero (triangle() gives zero normals where
    // the mesh has none), without assembling the triangles.
    bool hasVertexNormals() const;
    // The arrays, the same object for every copy of this soup.
    const Parts& parts() const { return *parts_; }
    Isa isa() const { return parts_->isa; }
    TriangleTest triangleTest() const { return test_; }
    // Bytes held by the triangles, their attributes and the tree: the arrays of parts(), as
    // allocated, which every copy shares.
    std::size_t memoryBytes() const;

    // The version of what the arrays of Parts mean: a cache of built meshes (io/MeshCache) records
    // it, with the sizes of their types, in its key; bump it when their layout or meaning changes, or
    // what a build puts in them (3: the triangles' order inside a leaf, since the binary tree stops
    // at the wide leaves), so that a cached mesh is the mesh this build would make.
    static constexpr std::uint32_t layoutVersion = 3;

protected:
    // The record is the kernel's BlockHit: the triangle, where its corners lie, t and b1, b2.
    bool findLocal(const Ray& localRay, float tMax, HitRecord& record) const override;
    // Needs no ray: the corners, normals and uvs at the record's barycentrics (with Uv::skippable,
    // no uvs: uv, dp/du and dp/dv zero).
    void describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const override;
    bool occludedLocal(const Ray& localRay, float tMax) const override;
    // The kernel's packet walks (kernel::closestHits, kernel::anyHits), not LaneByLaneShape's loops.
    RayPacket::Mask findLocalPacket(const RayPacket& localRays, HitRecord* records) const override;
    RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const override;
    AABB localBounds() const override;

private:
    friend class LaneByLaneShape<TriangleSoup>;  // the packet description: describeLocal lane by lane
    std::shared_ptr<const Parts> parts_;  // shared by the copies
    bool cullBackfaces_;
    TriangleTest test_;

    glm::vec3 corner(std::size_t treeOrderIndex, int c) const;
    template <int W>
    bool closestHit(const BlockedTriangles<W>& mesh, const Ray& ray, float tMax, HitRecord& record) const;
    template <int W>
    RayPacket::Mask closestHits(const BlockedTriangles<W>& mesh, const RayPacket& rays, HitRecord* records) const;
    // The hit's point, normals, uv, dp/du, dp/dv and material from the record of the kernel's
    // triangle, corners and barycentrics (with Uv::skippable, uv, dp/du and dp/dv zero).
    template <int W>
    void describeHit(const BlockedTriangles<W>& mesh, const HitRecord& found, Uv uv, LocalHit& hit) const;
};

}  // namespace tessera
