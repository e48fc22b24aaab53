#pragma once

#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/core/AlignedAllocator.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/WideTree.hpp"

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <utility>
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
// tree, and each leaf's triangles in ceil(count / W) blocks of their own, in tree order.
template <int W>
struct BlockedTriangles {
    WideTree<W> tree;  // its leaves refer to their first block
    std::vector<TriangleBlock<W>, AlignedAllocator<TriangleBlock<W>, 64>> blocks;
    std::vector<std::uint32_t> blockFirstTriangle;  // tree-order index of each block's lane 0

    // Collapses `binary` over `triangles` (mesh vertex indices; order[i] is the index of the i-th
    // triangle in tree order). Subtrees of up to W triangles become one leaf; larger binary leaves
    // (a leaf size above W) keep their triangles together in several blocks.
    void build(const AABBoxTree& binary, const std::vector<glm::vec3>& positions,
               const std::vector<std::array<std::uint32_t, 3>>& triangles, const std::vector<std::uint32_t>& order);
    // Block and lane of the triangle at tree-order index i.
    std::pair<std::size_t, int> slotOf(std::size_t i) const;
    std::size_t memoryBytes() const;
};

extern template struct BlockedTriangles<4>;
extern template struct BlockedTriangles<8>;

}  // namespace tessera
