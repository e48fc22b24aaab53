#pragma once

#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/core/DefaultInitAllocator.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/WideTree.hpp"

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace tessera {

// W triangles in structure-of-arrays layout: corner c's coordinate on axis a of the triangle in
// lane l is corner[c][a][l], so that one SIMD load brings the same coordinate of all W.
template <int W>
struct alignas(4 * W) TriangleBlock {
    static constexpr int width = W;
    float corner[3][3][W];

    glm::vec3 point(int c, int lane) const { return {corner[c][0][lane], corner[c][1][lane], corner[c][2][lane]}; }
    void set(int c, int lane, const glm::vec3& p) {
        for (int axis = 0; axis < 3; ++axis) {
            corner[c][axis][lane] = p[axis];
        }
    }
};
static_assert(sizeof(TriangleBlock<4>) == 144 && sizeof(TriangleBlock<8>) == 288, "36 bytes per triangle");

// A mesh's triangles as the ray kernel reads them: a W-wide tree collapsed from the mesh's binary
// tree, and the triangles' corners in tree order, each leaf's in structure-of-arrays rows of the
// leaf's own length, without padding. The leaf of triangles [f, f + n) (tree order; a leaf's
// reference is f, its count n) keeps the coordinate on axis a of corner c of its triangle f + k at
// corners[9 f + (3 c + a) n + k]: a block of W triangles (TriangleBlock) with a row stride of n
// instead of W, so that one SIMD load still brings a coordinate of all of a leaf's triangles (up
// to W; a larger leaf, a leaf size above W, is tested W at a time). The lanes such a load brings
// from past the leaf are the next rows' ordinary numbers, never reported (the tests mask them);
// W floats after the last row keep the last load inside the array. Plain data: a mesh cache may
// store the three arrays and put them back (checkConsistency first).
template <int W>
struct BlockedTriangles {
    WideTree<W> tree;  // a leaf's reference: its first triangle
    // 9 per triangle, then W; resize() leaves the floats unwritten for build() to fill (every one).
    std::vector<float, DefaultInitAllocator<float, 64>> corners;
    std::vector<std::uint32_t> leafFirstTriangle;  // ascending: each leaf's first triangle

    // Collapses `binary` over `triangles` (mesh vertex indices; order[i] is the index of the i-th
    // triangle in tree order). Subtrees of up to W triangles become one leaf; larger binary leaves
    // (a leaf size above W) stay one leaf, tested W triangles at a time.
    void build(const AABBoxTree& binary, const std::vector<glm::vec3>& positions,
               const std::vector<std::array<std::uint32_t, 3>>& triangles, const std::vector<std::uint32_t>& order);
    // Corner c of the triangle at tree-order index i.
    glm::vec3 corner(std::size_t i, int c) const;
    // Bytes of the tree and the arrays, as allocated.
    std::size_t memoryBytes() const;
    // Throws std::invalid_argument, naming what is wrong, unless the arrays describe `triangles`
    // triangles as build() lays them out: 9 floats per triangle and W more, leaves that start at 0
    // and ascend below `triangles`, a tree whose walk stays in its nodes (WideTree::checkedLeaves)
    // and whose every leaf is one of those leaves with its length. What passes cannot make the
    // kernel or corner() read outside the arrays.
    void checkConsistency(std::size_t triangles) const;
};

extern template struct BlockedTriangles<4>;
extern template struct BlockedTriangles<8>;

}  // namespace tessera
