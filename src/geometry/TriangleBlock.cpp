#include "tessera/geometry/TriangleBlock.hpp"

#include <algorithm>

namespace tessera {

template <int W>
void BlockedTriangles<W>::build(const AABBoxTree& binary, const std::vector<glm::vec3>& positions,
                                const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                const std::vector<std::uint32_t>& order) {
    // Subtrees of up to W triangles become one leaf, one block: the block is the unit of the
    // triangle test, so a leaf of fewer triangles costs as much and pads the block (on icosphere7
    // this takes the 8-wide kernel from 227 to 216 M instructions and from 170 to 118 bytes per
    // triangle; docs/performance.md). The collapse places the leaves in ascending tree order; each
    // takes ceil(count / W) blocks. The unused lanes of a leaf's last block repeat its first
    // triangle (never reported: the tests mask them), so they hold ordinary numbers.
    const auto leafLimit = static_cast<std::uint32_t>(W);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> leaves;  // first triangle, count
    std::uint32_t blockCount = 0;
    tree.build(binary, leafLimit, [&](std::uint32_t first, std::uint32_t count) {
        leaves.emplace_back(first, count);
        const std::uint32_t firstBlock = blockCount;
        blockCount += (count + W - 1) / W;
        return firstBlock;
    });
    blocks.assign(blockCount, TriangleBlock<W>{});
    blockFirstTriangle.assign(blockCount, 0);
    std::uint32_t block = 0;
    for (const auto& [first, count] : leaves) {
        for (std::uint32_t start = 0; start < count; start += W, ++block) {
            for (int lane = 0; lane < W; ++lane) {
                const std::uint32_t slot = start + static_cast<std::uint32_t>(lane);
                const auto& v = triangles[order[first + (slot < count ? slot : 0)]];
                for (int c = 0; c < 3; ++c) {
                    blocks[block].set(c, lane, positions[v[static_cast<std::size_t>(c)]]);
                }
            }
            blockFirstTriangle[block] = first + start;
        }
    }
}

template <int W>
std::pair<std::size_t, int> BlockedTriangles<W>::slotOf(std::size_t i) const {
    const auto after =
        std::upper_bound(blockFirstTriangle.begin(), blockFirstTriangle.end(), static_cast<std::uint32_t>(i));
    const auto block = static_cast<std::size_t>(after - blockFirstTriangle.begin()) - 1;
    return {block, static_cast<int>(i - blockFirstTriangle[block])};
}

template <int W>
std::size_t BlockedTriangles<W>::memoryBytes() const {
    return blocks.capacity() * sizeof(TriangleBlock<W>) + blockFirstTriangle.capacity() * sizeof(std::uint32_t) +
           tree.nodes().capacity() * sizeof(typename WideTree<W>::Node);
}

template struct BlockedTriangles<4>;
template struct BlockedTriangles<8>;

}  // namespace tessera
