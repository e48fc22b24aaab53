// How a mesh's triangles lie for the ray kernel (BlockedTriangles): each leaf's corners in rows of
// its own length, without padding; and a soup's parts, handed back, give the same soup or are
// refused when they do not fit together.

#include "tessera/core/Isa.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/TriangleBlock.hpp"
#include "tessera/geometry/TriangleSoup.hpp"

#include "support/FloatBits.hpp"
#include "support/TriangleBounds.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

using namespace tessera;
using tessera::testing::bits;
using tessera::testing::randomPoint;
using tessera::testing::triangleBounds;

namespace {

constexpr float inf = std::numeric_limits<float>::infinity();

template <int W>
struct Laid {
    BlockedTriangles<W> blocked;
    std::vector<std::uint32_t> order;  // the binary tree's primitive order
};

template <int W>
Laid<W> blockedMesh(const Mesh& mesh, int leafSize) {
    AABBoxTree tree;
    tree.build(triangleBounds(mesh), leafSize);
    Laid<W> laid;
    laid.order = tree.primitiveOrder();
    laid.blocked.build(tree, mesh.positions, mesh.triangles, laid.order);
    return laid;
}

Mesh randomCloud(int triangles) {
    Mesh cloud;
    Random random(5u, 17u);
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(triangles); ++i) {
        const glm::vec3 p = randomPoint(random, 3.0f);
        cloud.positions.push_back(p);
        cloud.positions.push_back(p + 0.3f * randomPoint(random, 1.0f));
        cloud.positions.push_back(p + 0.3f * randomPoint(random, 1.0f));
        cloud.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
    }
    return cloud;
}

// Every leaf of the tree as (slot, count), in slot order.
template <int W>
std::vector<std::pair<std::uint32_t, std::uint32_t>> leavesOf(const WideTree<W>& tree) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> leaves;
    tree.checkedLeaves([&](std::uint32_t slot, std::uint32_t count) { leaves.emplace_back(slot, count); });
    std::sort(leaves.begin(), leaves.end());
    return leaves;
}

template <int W>
void expectLeafRows(const Mesh& mesh, int leafSize) {
    const Laid<W> laid = blockedMesh<W>(mesh, leafSize);
    const BlockedTriangles<W>& blocked = laid.blocked;
    const std::size_t n = mesh.triangles.size();
    EXPECT_NO_THROW(blocked.checkConsistency(n));
    // 36 bytes per triangle and W floats after the last row: no padding.
    EXPECT_EQ(blocked.corners.size(), 9 * n + W);
    // The tree's leaves are the listed leaves and cover the tree order in order, without gaps.
    const auto leaves = leavesOf(blocked.tree);
    ASSERT_EQ(leaves.size(), blocked.leafFirstTriangle.size());
    std::uint32_t next = 0;
    std::uint32_t largest = 0;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
        ASSERT_EQ(leaves[i].first, next) << "leaf " << i;
        ASSERT_EQ(blocked.leafFirstTriangle[i], next) << "leaf " << i;
        next += leaves[i].second;
        largest = std::max(largest, leaves[i].second);
    }
    EXPECT_EQ(next, n);
    EXPECT_LE(largest, static_cast<std::uint32_t>(std::max(leafSize, W)));
    // Each leaf's rows hold its triangles' corners: row 3 c + a of the leaf of first f and length
    // m at 9 f + (3 c + a) m.
    for (const auto& [first, length] : leaves) {
        for (std::uint32_t k = 0; k < length; ++k) {
            const auto& v = mesh.triangles[laid.order[first + k]];
            for (int c = 0; c < 3; ++c) {
                const glm::vec3& p = mesh.positions[v[static_cast<std::size_t>(c)]];
                EXPECT_EQ(blocked.corner(first + k, c), p) << "triangle " << first + k;
                for (int axis = 0; axis < 3; ++axis) {
                    EXPECT_EQ(blocked.corners[9 * first + static_cast<std::size_t>(3 * c + axis) * length + k], p[axis]);
                }
            }
        }
    }
}

// The kernel's arrays of a soup's parts, for the width its kernel uses.
template <int W>
BlockedTriangles<W>& blocksOf(TriangleSoup::Parts& parts);
template <>
BlockedTriangles<4>& blocksOf<4>(TriangleSoup::Parts& parts) {
    return parts.narrow;
}
template <>
BlockedTriangles<8>& blocksOf<8>(TriangleSoup::Parts& parts) {
    return parts.wide;
}

::testing::AssertionResult refusedNaming(const TriangleSoup::Parts& parts, const std::string& words) {
    try {
        const TriangleSoup soup(parts);
    } catch (const std::invalid_argument& error) {
        if (std::string(error.what()).find(words) == std::string::npos) {
            return ::testing::AssertionFailure() << "refused with \"" << error.what() << "\", not naming " << words;
        }
        return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << "accepted";
}

template <int W>
void expectInconsistentPartsRefused(const TriangleSoup& soup) {
    const TriangleSoup::Parts& good = soup.parts();
    const auto corrupted = [&](auto&& change) {
        TriangleSoup::Parts parts = good;
        change(parts, blocksOf<W>(parts));
        return parts;
    };
    const auto withNodes = [](BlockedTriangles<W>& blocked, auto&& change) {
        auto nodes = blocked.tree.nodes();
        change(nodes);
        blocked.tree = WideTree<W>(nodes, blocked.tree.bounds(), blocked.tree.rootReference(), blocked.tree.rootCount());
    };
    TriangleSoup::Parts copy = good;
    ASSERT_GT(copy.shading.size(), 1000u);
    ASSERT_GT(blocksOf<W>(copy).tree.nodes().size(), 2u);
    EXPECT_NO_THROW(TriangleSoup{good});
    // A child of index 0 (the root) would make the walk loop; it reads as an empty slot, whose box
    // must then be empty.
    EXPECT_TRUE(refusedNaming(corrupted([&](auto&, BlockedTriangles<W>& blocked) {
                                  withNodes(blocked, [](auto& nodes) {
                                      for (int lane = 0; lane < W; ++lane) {
                                          if (nodes[0].count[lane] == 0 && nodes[0].reference[lane] != 0) {
                                              nodes[0].reference[lane] = 0;
                                              nodes[0].count[lane] = 0;
                                              return;
                                          }
                                      }
                                  });
                              }),
                              "empty slot"));
    // A child that is its own node.
    EXPECT_TRUE(refusedNaming(corrupted([&](auto&, BlockedTriangles<W>& blocked) {
                                  withNodes(blocked, [](auto& nodes) {
                                      auto& node = nodes[1];
                                      for (int lane = 0; lane < W; ++lane) {
                                          node.count[lane] = 0;
                                          node.reference[lane] = 1;
                                      }
                                  });
                              }),
                              "is not after it"));
    // A leaf past the triangles, and one longer than its rows.
    const auto withLeaf = [&](auto&& change) {
        return corrupted([&](auto&, BlockedTriangles<W>& blocked) {
            withNodes(blocked, [&](auto& nodes) {
                auto& node = nodes.back();  // the last node's children are leaves
                for (int lane = 0; lane < W; ++lane) {
                    if (node.count[lane] != 0) {
                        change(node.reference[lane], node.count[lane]);
                        return;
                    }
                }
            });
        });
    };
    const auto triangles = static_cast<std::uint32_t>(good.shading.size());
    EXPECT_TRUE(refusedNaming(withLeaf([&](std::uint32_t& first, std::uint32_t&) { first = triangles; }),
                              "is not one of the leaves"));
    EXPECT_TRUE(refusedNaming(withLeaf([](std::uint32_t&, std::uint32_t& count) { count += 1; }),
                              "is not one of the leaves"));
    // Leaves out of step with the tree order, or missing.
    EXPECT_TRUE(refusedNaming(corrupted([](auto&, BlockedTriangles<W>& blocked) { blocked.leafFirstTriangle[1] = 0; }),
                              "out of step"));
    EXPECT_TRUE(refusedNaming(corrupted([](auto&, BlockedTriangles<W>& blocked) { blocked.leafFirstTriangle.pop_back(); }),
                              "is not one of the leaves"));
    // Fewer shading records than the corners describe.
    EXPECT_TRUE(refusedNaming(corrupted([](TriangleSoup::Parts& parts, auto&) { parts.shading.pop_back(); }),
                              "corner coordinates"));
    // A vertex past the normals.
    EXPECT_TRUE(refusedNaming(corrupted([](TriangleSoup::Parts& parts, auto&) {
                                  parts.shading[7].vertices[1] = static_cast<std::uint32_t>(parts.vertexNormals.size());
                              }),
                              "past the vertex normals"));
    // Bounds that the scene's tree cannot use.
    EXPECT_TRUE(refusedNaming(corrupted([](auto&, BlockedTriangles<W>& blocked) {
                                  AABB bounds = blocked.tree.bounds();
                                  bounds.max.y = std::numeric_limits<float>::quiet_NaN();
                                  blocked.tree = WideTree<W>(blocked.tree.nodes(), bounds, blocked.tree.rootReference(),
                                                             blocked.tree.rootCount());
                              }),
                              "finite box"));
    // Arrays of the other width beside the ones the kernel walks.
    EXPECT_TRUE(refusedNaming(corrupted([](TriangleSoup::Parts& parts, auto&) {
                                  if (treeWidth(parts.isa) == 8) {
                                      parts.narrow.corners.resize(1);
                                  } else {
                                      parts.wide.corners.resize(1);
                                  }
                              }),
                              "other width"));
}

}  // namespace

TEST(TriangleBlock, LeavesLieInRowsOfTheirOwnLengthWithoutPadding) {
    const Mesh sphere = makeIcosphere(5, glm::vec3(0.0f), 1.0f, false, 0);
    const Mesh cloud = randomCloud(5000);
    for (const int leafSize : {1, 4, 16}) {
        SCOPED_TRACE("leaf size " + std::to_string(leafSize));
        expectLeafRows<4>(sphere, leafSize);
        expectLeafRows<8>(sphere, leafSize);
        expectLeafRows<4>(cloud, leafSize);
        expectLeafRows<8>(cloud, leafSize);
    }
}

// build() leaves the corner rows unwritten when it sizes them (DefaultInitAllocator) and then writes
// every float: rebuilt over a larger array filled with NaN, whose memory the rows reuse, no NaN is
// left, the rows hold the mesh's coordinates and the W floats after them are 0.
template <int W>
void expectEveryCornerFloatWritten(const Mesh& mesh, const Mesh& larger, int leafSize) {
    Laid<W> laid = blockedMesh<W>(larger, leafSize);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::fill(laid.blocked.corners.begin(), laid.blocked.corners.end(), nan);
    AABBoxTree tree;
    tree.build(triangleBounds(mesh), leafSize);
    const float* const reused = laid.blocked.corners.data();
    laid.blocked.build(tree, mesh.positions, mesh.triangles, tree.primitiveOrder());
    ASSERT_EQ(laid.blocked.corners.data(), reused) << "the rows were expected in the larger array's memory";
    const std::size_t n = mesh.triangles.size();
    ASSERT_EQ(laid.blocked.corners.size(), 9 * n + W);
    for (std::size_t i = 0; i < 9 * n; ++i) {
        ASSERT_FALSE(std::isnan(laid.blocked.corners[i])) << "float " << i << " of the rows was not written";
    }
    for (std::size_t i = 9 * n; i < 9 * n + W; ++i) {
        EXPECT_EQ(bits(laid.blocked.corners[i]), bits(0.0f)) << "float " << i - 9 * n << " after the rows";
    }
}

TEST(TriangleBlock, BuildWritesEveryCornerFloat) {
    const Mesh sphere = makeIcosphere(4, glm::vec3(0.0f), 1.0f, false, 0);
    const Mesh larger = makeIcosphere(5, glm::vec3(0.0f), 1.0f, false, 0);
    const Mesh cloud = randomCloud(20000);  // above the threshold of the layout on all threads
    for (const int leafSize : {1, 4, 16}) {
        SCOPED_TRACE("leaf size " + std::to_string(leafSize));
        expectEveryCornerFloatWritten<4>(sphere, larger, leafSize);
        expectEveryCornerFloatWritten<8>(sphere, larger, leafSize);
        expectEveryCornerFloatWritten<4>(cloud, randomCloud(30000), leafSize);
        expectEveryCornerFloatWritten<8>(cloud, randomCloud(30000), leafSize);
    }
}

// A soup made from another's parts is the same soup: the same hits, to the bit, and the same bytes.
TEST(TriangleSoupParts, SoupFromPartsGivesTheSameHits) {
    for (const Isa isa : supportedIsas()) {
        SCOPED_TRACE(isaName(isa));
        const TriangleSoup built(makeIcosphere(4, glm::vec3(0.0f), 1.0f, true, 2), TreeSettings{4, AABBoxTree::Builder::sah, isa});
        const TriangleSoup copy(built.parts());
        EXPECT_EQ(copy.isa(), isa);
        EXPECT_EQ(copy.triangleCount(), built.triangleCount());
        EXPECT_EQ(copy.memoryBytes(), built.memoryBytes());
        Random random(3u, 8u);
        int hits = 0;
        for (int r = 0; r < 20000; ++r) {
            // From anywhere in a cube around the unit sphere toward a point inside it: most hit.
            const glm::vec3 origin = randomPoint(random, 3.0f);
            const Ray ray{origin, glm::normalize(randomPoint(random, 0.5f) - origin)};
            SurfaceHit a, b;
            const bool hitA = built.intersect(ray, inf, a);
            ASSERT_EQ(copy.intersect(ray, inf, b), hitA) << "ray " << r;
            ASSERT_EQ(copy.occluded(ray, inf), built.occluded(ray, inf)) << "ray " << r;
            if (hitA) {
                ++hits;
                ASSERT_EQ(bits(a.t), bits(b.t)) << "ray " << r;
                ASSERT_EQ(a.point, b.point) << "ray " << r;
                ASSERT_EQ(a.shadingNormal, b.shadingNormal) << "ray " << r;
                ASSERT_EQ(a.materialIndex, b.materialIndex) << "ray " << r;
            }
        }
        EXPECT_GT(hits, 15000);
    }
}

TEST(TriangleSoupParts, InconsistentPartsAreRefusedNamingWhatIsWrong) {
    for (const Isa isa : supportedIsas()) {
        SCOPED_TRACE(isaName(isa));
        const TriangleSoup soup(makeIcosphere(4, glm::vec3(0.0f), 1.0f, true, 0), TreeSettings{4, AABBoxTree::Builder::sah, isa});
        if (treeWidth(isa) == 8) {
            expectInconsistentPartsRefused<8>(soup);
        } else {
            expectInconsistentPartsRefused<4>(soup);
        }
    }
}
