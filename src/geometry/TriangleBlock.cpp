#include "tessera/geometry/TriangleBlock.hpp"

#include "tessera/core/HugePages.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace tessera {

namespace {

// Meshes of more triangles than this lay out their corners on all threads (AABBoxTree's threshold
// for a subtree task).
constexpr std::size_t parallelLayout = 8192;

}  // namespace

template <int W>
void BlockedTriangles<W>::build(const AABBoxTree& binary, const std::vector<glm::vec3>& positions,
                                const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                const std::vector<std::uint32_t>& order) {
    // Subtrees of up to W triangles become one leaf: the W lanes are the unit of the triangle test,
    // so a leaf of fewer triangles costs one test all the same (on icosphere7 this takes the 8-wide
    // kernel from 227 to 216 M instructions; docs/performance.md). The collapse places the leaves
    // in ascending tree order, so they cover it without gaps and their rows follow each other.
    leafFirstTriangle.clear();
    tree.build(binary, static_cast<std::uint32_t>(W), [&](std::uint32_t first, std::uint32_t) {
        leafFirstTriangle.push_back(first);
        return first;
    });
    leafFirstTriangle.shrink_to_fit();
    const std::size_t count = order.size();
    const std::size_t cornerCount = count == 0 ? 0 : 9 * count + W;
    corners.clear();
    reserveOnHugePages(corners, cornerCount);
    // Left unwritten (DefaultInitAllocator), so that the threads of the layout below first touch the
    // pages they write: the leaves cover [0, count) without gaps (checkConsistency), and leaf [f,
    // f + n) writes all 9 n floats from 9 f, so every row float is written once; the W after the
    // last row are written here.
    corners.resize(cornerCount);
    if (count != 0) {
        std::fill(corners.end() - W, corners.end(), 0.0f);
    }
    const auto leaves = static_cast<std::int64_t>(leafFirstTriangle.size());
#pragma omp parallel for schedule(static) if (count > parallelLayout)
    for (std::int64_t l = 0; l < leaves; ++l) {
        const auto leaf = static_cast<std::size_t>(l);
        const std::size_t first = leafFirstTriangle[leaf];
        const std::size_t length = (leaf + 1 < leafFirstTriangle.size() ? leafFirstTriangle[leaf + 1] : count) - first;
        float* const rows = corners.data() + 9 * first;
        for (std::size_t k = 0; k < length; ++k) {
            const auto& v = triangles[order[first + k]];
            for (int c = 0; c < 3; ++c) {
                const glm::vec3& p = positions[v[static_cast<std::size_t>(c)]];
                for (int axis = 0; axis < 3; ++axis) {
                    rows[static_cast<std::size_t>(3 * c + axis) * length + k] = p[axis];
                }
            }
        }
    }
}

template <int W>
glm::vec3 BlockedTriangles<W>::corner(std::size_t i, int c) const {
    const auto after = std::upper_bound(leafFirstTriangle.begin(), leafFirstTriangle.end(), static_cast<std::uint32_t>(i));
    const std::size_t leaf = static_cast<std::size_t>(after - leafFirstTriangle.begin()) - 1;
    const std::size_t first = leafFirstTriangle[leaf];
    const std::size_t count = (corners.size() - W) / 9;
    const std::size_t length = (leaf + 1 < leafFirstTriangle.size() ? leafFirstTriangle[leaf + 1] : count) - first;
    const float* const rows = corners.data() + 9 * first + (i - first);
    const auto row = [&](int axis) { return rows[static_cast<std::size_t>(3 * c + axis) * length]; };
    return {row(0), row(1), row(2)};
}

template <int W>
std::size_t BlockedTriangles<W>::memoryBytes() const {
    return corners.capacity() * sizeof(float) + leafFirstTriangle.capacity() * sizeof(std::uint32_t) +
           tree.nodes().capacity() * sizeof(typename WideTree<W>::Node);
}

template <int W>
void BlockedTriangles<W>::checkConsistency(std::size_t triangles) const {
    const auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
    const std::size_t floats = triangles == 0 ? 0 : 9 * triangles + W;
    if (corners.size() != floats) {
        fail(std::to_string(corners.size()) + " corner coordinates for " + std::to_string(triangles) +
             " triangles (" + std::to_string(floats) + " expected)");
    }
    if (leafFirstTriangle.empty() != (triangles == 0) || (!leafFirstTriangle.empty() && leafFirstTriangle[0] != 0)) {
        fail("the leaves do not start at the first triangle");
    }
    for (std::size_t leaf = 1; leaf < leafFirstTriangle.size(); ++leaf) {
        if (leafFirstTriangle[leaf] <= leafFirstTriangle[leaf - 1] || leafFirstTriangle[leaf] >= triangles) {
            fail("leaf " + std::to_string(leaf) + " starts at triangle " + std::to_string(leafFirstTriangle[leaf]) +
                 ", out of step with its neighbours");
        }
    }
    tree.checkedLeaves([&](std::uint32_t first, std::uint32_t count) {
        const auto at = std::lower_bound(leafFirstTriangle.begin(), leafFirstTriangle.end(), first);
        const std::size_t end = at == leafFirstTriangle.end() || at + 1 == leafFirstTriangle.end() ? triangles : *(at + 1);
        if (at == leafFirstTriangle.end() || *at != first || end - first != count) {
            fail("a tree leaf of " + std::to_string(count) + " triangles at triangle " + std::to_string(first) +
                 " is not one of the leaves");
        }
    });
}

template struct BlockedTriangles<4>;
template struct BlockedTriangles<8>;

}  // namespace tessera
