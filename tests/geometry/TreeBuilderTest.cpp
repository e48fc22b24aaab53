// The tree builder is deterministic: the same primitives give the same binary tree, node for node,
// primitive order and predicted costs included, and the same wide trees and triangle blocks, for any
// number of threads (the builder's parallel parts: chunked binning and partitions at the top,
// subtrees as tasks, node runs placed by task).

#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/TriangleBlock.hpp"
#include "tessera/geometry/WideTree.hpp"

#include "support/FloatBits.hpp"
#include "support/TriangleBounds.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace tessera;
using tessera::testing::bits;
using tessera::testing::triangleBounds;

namespace {

// Sets the OpenMP thread count for one scope and restores the previous one.
class ThreadCount {
public:
    explicit ThreadCount(int threads) : previous_(omp_get_max_threads()) { omp_set_num_threads(threads); }
    ~ThreadCount() { omp_set_num_threads(previous_); }
    ThreadCount(const ThreadCount&) = delete;
    ThreadCount& operator=(const ThreadCount&) = delete;

private:
    int previous_;
};

// Boxes in clusters of very different density, so that splits are uneven (tasks of unequal size
// finish in a different order on every run) and some centroids coincide (halved by count).
std::vector<AABB> clusteredBoxes(int count) {
    std::mt19937 rng(2026);
    std::uniform_real_distribution<float> coordinate(-1.0f, 1.0f);
    std::uniform_real_distribution<float> size(0.0f, 0.01f);
    std::uniform_int_distribution<int> cluster(0, 4);
    std::vector<AABB> boxes;
    for (int i = 0; i < count; ++i) {
        const int c = cluster(rng);
        const float spread = c == 0 ? 0.0f : std::pow(10.0f, static_cast<float>(c - 3));
        const glm::vec3 center = glm::vec3(static_cast<float>(c) * 3.0f, 0.0f, 0.0f) +
                                 spread * glm::vec3(coordinate(rng), coordinate(rng), coordinate(rng));
        const glm::vec3 half(size(rng), size(rng), size(rng));
        boxes.push_back({center - half, center + half});
    }
    return boxes;
}

struct BuiltTree {
    AABBoxTree tree;
    std::vector<float> predicted;
};

BuiltTree buildWith(int threads, const std::vector<AABB>& boxes, int leafSize, AABBoxTree::Builder builder,
                    std::uint32_t wideLeafSize = 0) {
    const ThreadCount scope(threads);
    BuiltTree built;
    built.tree.build(boxes, leafSize, builder, &built.predicted, wideLeafSize);
    return built;
}

// A wide tree collapsed from `binary`, with the (first, count) of each leaf in the order placed.
template <int W>
struct Collapsed {
    WideTree<W> tree;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> leaves;

    explicit Collapsed(const AABBoxTree& binary) {
        tree.build(binary, static_cast<std::uint32_t>(W), [&](std::uint32_t first, std::uint32_t count) {
            leaves.emplace_back(first, count);
            return first;
        });
    }
};

// Whole: a binary tree built to its leaves; stopped: built with wideLeafSize W. Their collapses must
// be the same wide tree, with the same primitives in each leaf (in any order).
template <int W>
::testing::AssertionResult sameCollapse(const AABBoxTree& whole, const AABBoxTree& stopped) {
    const Collapsed<W> a(whole);
    const Collapsed<W> b(stopped);
    if (a.tree.rootReference() != b.tree.rootReference() || a.tree.rootCount() != b.tree.rootCount()) {
        return ::testing::AssertionFailure() << "the root differs";
    }
    // A root that is a leaf collapses to no wide node at all: memcmp then must not see the null data().
    if (a.tree.nodes().size() != b.tree.nodes().size() ||
        (!a.tree.nodes().empty() &&
         std::memcmp(a.tree.nodes().data(), b.tree.nodes().data(), a.tree.nodes().size() * sizeof(typename WideTree<W>::Node)) != 0)) {
        return ::testing::AssertionFailure() << a.tree.nodes().size() << " and " << b.tree.nodes().size()
                                             << " wide nodes, not the same bytes";
    }
    if (a.leaves != b.leaves) {
        return ::testing::AssertionFailure() << "the leaves differ";
    }
    for (const auto& [first, count] : a.leaves) {
        std::vector<std::uint32_t> p(whole.primitiveOrder().begin() + first, whole.primitiveOrder().begin() + first + count);
        std::vector<std::uint32_t> q(stopped.primitiveOrder().begin() + first, stopped.primitiveOrder().begin() + first + count);
        std::sort(p.begin(), p.end());
        std::sort(q.begin(), q.end());
        if (p != q) {
            return ::testing::AssertionFailure() << "the leaf at " << first << " holds other primitives";
        }
    }
    return ::testing::AssertionSuccess();
}

::testing::AssertionResult sameTree(const BuiltTree& a, const BuiltTree& b) {
    const auto& p = a.tree.nodes();
    const auto& q = b.tree.nodes();
    if (p.size() != q.size()) {
        return ::testing::AssertionFailure() << p.size() << " nodes against " << q.size();
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p[i].boundsMin != q[i].boundsMin || p[i].boundsMax != q[i].boundsMax ||
            p[i].firstChildOrPrimitive != q[i].firstChildOrPrimitive || p[i].primitiveCount != q[i].primitiveCount) {
            return ::testing::AssertionFailure() << "node " << i << " differs";
        }
        if (bits(a.predicted[i]) != bits(b.predicted[i])) {
            return ::testing::AssertionFailure() << "the predicted cost of node " << i << " differs";
        }
    }
    if (a.tree.primitiveOrder() != b.tree.primitiveOrder()) {
        return ::testing::AssertionFailure() << "the primitive order differs";
    }
    return ::testing::AssertionSuccess();
}

}  // namespace

// An icosphere of level 6 (81,920 triangles) takes every parallel path of the builder: chunked
// binning above 65,536 primitives, tasks above 8,192; clustered boxes add uneven splits and ties.
TEST(TreeBuilder, SameBinaryTreeForOneTwoAndThreeThreads) {
    const std::vector<std::pair<std::string, std::vector<AABB>>> inputs = {
        {"icosphere 6", triangleBounds(makeIcosphere(6, glm::vec3(0.0f), 1.0f, false, 0))},
        {"clustered boxes", clusteredBoxes(150000)},
    };
    for (const auto& [name, boxes] : inputs) {
        ASSERT_GT(boxes.size(), 2u * 32768) << name << " is too small for the chunked binning";
        for (const AABBoxTree::Builder builder : {AABBoxTree::Builder::sah, AABBoxTree::Builder::midpoint}) {
            for (const int leafSize : {1, 4}) {
                for (const std::uint32_t wideLeafSize : {0u, 8u}) {
                    SCOPED_TRACE(name + (builder == AABBoxTree::Builder::sah ? " sah" : " midpoint") + ", leaf size " +
                                 std::to_string(leafSize) + ", wide leaves " + std::to_string(wideLeafSize));
                    const BuiltTree one = buildWith(1, boxes, leafSize, builder, wideLeafSize);
                    for (const int threads : {2, 3, 8}) {
                        EXPECT_TRUE(sameTree(one, buildWith(threads, boxes, leafSize, builder, wideLeafSize)))
                            << threads << " threads";
                    }
                    // And the same on a second run with two threads, whose tasks finish in another order.
                    EXPECT_TRUE(sameTree(one, buildWith(2, boxes, leafSize, builder, wideLeafSize))) << "second run";
                }
            }
        }
    }
}

// With more than one thread, nodes above 131,072 primitives are partitioned in chunks, as tasks
// (the root; with 8 threads also the nodes below it while there are fewer subtrees than threads);
// on one thread they are partitioned by the serial loop. The chunked partition must put every
// record where the serial one does, or the primitive order and everything below would differ.
TEST(TreeBuilder, ChunkedPartitionOfTheTopNodesGivesTheSerialTree) {
    const std::vector<std::pair<std::string, std::vector<AABB>>> inputs = {
        {"icosphere 7", triangleBounds(makeIcosphere(7, glm::vec3(0.0f), 1.0f, false, 0))},
        {"clustered boxes", clusteredBoxes(400000)},
    };
    for (const auto& [name, boxes] : inputs) {
        ASSERT_GT(boxes.size(), 2u * 4 * 32768) << name << " is too small for partitions in chunks below the root";
        for (const AABBoxTree::Builder builder : {AABBoxTree::Builder::sah, AABBoxTree::Builder::midpoint}) {
            SCOPED_TRACE(name + (builder == AABBoxTree::Builder::sah ? " sah" : " midpoint"));
            const BuiltTree one = buildWith(1, boxes, 4, builder);
            for (const int threads : {2, 3, 8}) {
                EXPECT_TRUE(sameTree(one, buildWith(threads, boxes, 4, builder))) << threads << " threads";
            }
        }
    }
}

// The wide trees and their corner arrays, built from trees made with 1, 2 and 3 threads, are the same.
TEST(TreeBuilder, SameWideTreeAndBlocksForOneTwoAndThreeThreads) {
    const Mesh mesh = makeIcosphere(6, glm::vec3(0.0f), 1.0f, false, 0);
    const std::vector<AABB> boxes = triangleBounds(mesh);
    const auto blocksWith = [&](int threads) {
        const ThreadCount scope(threads);
        AABBoxTree binary;
        binary.build(boxes, 4);
        BlockedTriangles<8> blocked;
        blocked.build(binary, mesh.positions, mesh.triangles, binary.primitiveOrder());
        return blocked;
    };
    const BlockedTriangles<8> one = blocksWith(1);
    for (const int threads : {2, 3}) {
        SCOPED_TRACE(std::to_string(threads) + " threads");
        const BlockedTriangles<8> other = blocksWith(threads);
        ASSERT_EQ(one.tree.nodes().size(), other.tree.nodes().size());
        EXPECT_EQ(std::memcmp(one.tree.nodes().data(), other.tree.nodes().data(),
                              one.tree.nodes().size() * sizeof(WideTree<8>::Node)),
                  0);
        EXPECT_TRUE(one.corners == other.corners);
        EXPECT_EQ(one.leafFirstTriangle, other.leafFirstTriangle);
    }
}

// A binary tree built for a wide tree's leaves (AABBoxTree::build's wideLeafSize) stops at the
// nodes below the root that the collapse makes wide leaves. The wide tree must be the same, node for
// node, and each of its leaves must hold the same primitives, only in another order; and the binary
// tree must be smaller, or the option did nothing. The stopped tree's collapse reads its leaves
// without counting, the whole one's counts: the two paths of WideTree::build. Seven boxes: a root
// of at most W primitives, which stays an inner node.
TEST(TreeBuilder, StoppingAtTheWideLeavesGivesTheSameWideTree) {
    const std::vector<std::pair<std::string, std::vector<AABB>>> inputs = {
        {"icosphere 6", triangleBounds(makeIcosphere(6, glm::vec3(0.0f), 1.0f, false, 0))},
        {"clustered boxes", clusteredBoxes(150000)},
        {"seven boxes", clusteredBoxes(7)},
    };
    for (const auto& [name, boxes] : inputs) {
        for (const AABBoxTree::Builder builder : {AABBoxTree::Builder::sah, AABBoxTree::Builder::midpoint}) {
            for (const int leafSize : {1, 4, 8}) {
                SCOPED_TRACE(name + (builder == AABBoxTree::Builder::sah ? " sah" : " midpoint") + ", leaf size " +
                             std::to_string(leafSize));
                AABBoxTree whole;
                whole.build(boxes, leafSize, builder);
                EXPECT_EQ(whole.wideLeafSize(), 0u);
                for (const std::uint32_t width : {4u, 8u}) {
                    AABBoxTree stopped;
                    stopped.build(boxes, leafSize, builder, nullptr, width);
                    // The collapse reads the stopped tree without counting its subtrees (WideTree::build).
                    EXPECT_EQ(stopped.wideLeafSize(), width);
                    EXPECT_TRUE(width == 4 ? sameCollapse<4>(whole, stopped) : sameCollapse<8>(whole, stopped))
                        << "width " << width;
                    if (boxes.size() > 8 && static_cast<std::uint32_t>(leafSize) < width) {
                        EXPECT_LT(stopped.nodes().size(), whole.nodes().size()) << "width " << width;
                    }
                }
            }
        }
    }
}

// The sweep keeps, of equal split costs, the first in the order x, y, z (cheapestSplit): four small
// boxes at the corners of a unit square in the xy-plane split as cheaply across x as across y, so
// the root's children must be separated in x, each spanning the square's whole height; stretched
// to twice the height, the square splits more cheaply across y, and the children must be separated
// in y. Either way the root's predicted cost is the chosen split's.
TEST(TreeBuilder, EqualSplitCostsGoToTheFirstAxis) {
    const float half = 1.0f / 64.0f;  // every area and sum below is then exact, so the two costs tie exactly
    const auto boxesAt = [&](float height) {
        std::vector<AABB> boxes;
        for (const glm::vec2 corner : {glm::vec2(0.0f, 0.0f), glm::vec2(1.0f, 0.0f), glm::vec2(0.0f, 1.0f), glm::vec2(1.0f, 1.0f)}) {
            const glm::vec3 center(corner.x, corner.y * height, 0.0f);
            boxes.push_back({center - glm::vec3(half), center + glm::vec3(half)});
        }
        return boxes;
    };
    for (const float height : {1.0f, 2.0f}) {
        SCOPED_TRACE("height " + std::to_string(height));
        const BuiltTree built = buildWith(1, boxesAt(height), 1, AABBoxTree::Builder::sah);
        const auto& nodes = built.tree.nodes();
        ASSERT_FALSE(nodes[0].isLeaf());
        const AABBoxTree::Node& left = nodes[nodes[0].firstChildOrPrimitive];
        const AABBoxTree::Node& right = nodes[nodes[0].firstChildOrPrimitive + 1];
        const int axis = height == 1.0f ? 0 : 1;
        const int other = 1 - axis;
        EXPECT_LT(left.boundsMax[axis], right.boundsMin[axis]) << "the children are not separated on axis " << axis;
        EXPECT_EQ(left.boundsMin[other], right.boundsMin[other]);
        EXPECT_EQ(left.boundsMax[other], right.boundsMax[other]);
        const float leftArea = AABB{left.boundsMin, left.boundsMax}.surfaceArea();
        const float rightArea = AABB{right.boundsMin, right.boundsMax}.surfaceArea();
        const float rootArea = AABB{nodes[0].boundsMin, nodes[0].boundsMax}.surfaceArea();
        EXPECT_FLOAT_EQ(built.predicted[0], AABBoxTree::traversalCost +
                                                AABBoxTree::intersectionCost * (leftArea * 2.0f + rightArea * 2.0f) / rootArea);
    }
}
