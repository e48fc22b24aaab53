#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/core/AlignedAllocator.hpp"

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace tessera {

// A W-wide bounding volume hierarchy (W = 4 or 8), collapsed from a binary AABBoxTree: each node
// holds up to W children, their boxes stored as structure-of-arrays so that one sequence of SIMD
// instructions tests the ray against all of them (Wald, Benthin, Boulos 2008, "Getting Rid of
// Packets: Efficient SIMD Single-Ray Traversal using Multi-branching BVHs"; Dammertz, Hanika, Keller
// 2008, "Shallow Bounding Volume Hierarchies for Fast SIMD Ray Tracing of Incoherent Rays"). The
// tree is plain data; its walk is the ray kernel's (src/geometry/WideKernel.inl), compiled once per
// instruction set.
//
// For every leaf the tree stores the reference its owner chose when the tree was collapsed
// (`placeLeaf`), so that an owner can lay out its primitives in blocks of its own.
template <int W>
class WideTree {
public:
    static constexpr int width = W;

    // A child is an inner node (count 0, reference = node index), a leaf (count = its number of
    // primitives, reference = what placeLeaf returned), or an empty slot (an empty box: lower +inf,
    // upper -inf, which every ray misses, and count 0).
    struct alignas(64) Node {
        float lower[3][W];  // [axis][child]
        float upper[3][W];
        std::uint32_t reference[W];
        std::uint32_t count[W];
    };
    static_assert(sizeof(Node) == 32 * W, "a node is W / 2 cache lines");

    // Collapses `binary` (Wald et al. 2008, sec. 3: each wide node takes the children of its binary
    // node and then repeatedly replaces its child of largest surface area that is an inner node by
    // that node's two children, until it has W). A binary subtree of at most leafLimit primitives
    // becomes one leaf (leafLimit = W for leaves tested as one block; 1 keeps the binary leaves).
    // `placeLeaf(first, count)` is called for every leaf, in depth-first order of the wide tree,
    // children in binary order (so in ascending `first`, tree order), and returns the reference
    // stored for it.
    void build(const AABBoxTree& binary, std::uint32_t leafLimit,
               const std::function<std::uint32_t(std::uint32_t first, std::uint32_t count)>& placeLeaf);

    using NodeArray = std::vector<Node, AlignedAllocator<Node, 64>>;

    WideTree() = default;
    // A tree from the arrays of one built before (nodes(), bounds(), rootReference(), rootCount()),
    // for a mesh cache; the owner checks them (checkedLeaves) before walking the tree.
    WideTree(NodeArray nodes, const AABB& bounds, std::uint32_t rootReference, std::uint32_t rootCount)
        : nodes_(std::move(nodes)), bounds_(bounds), rootReference_(rootReference), rootCount_(rootCount) {}

    // Whether the walk can trust these arrays: every inner child's index lies after its node's and
    // inside the array (so every walk ends), and every empty slot has count 0 and an empty box (+inf
    // lower, -inf upper); throws std::invalid_argument naming the first node and lane that break
    // that. Calls `leaf(reference, count)` for every leaf (the root leaf of a tree without nodes
    // included), for the owner to check the references it placed.
    void checkedLeaves(const std::function<void(std::uint32_t reference, std::uint32_t count)>& leaf) const;

    AABB bounds() const { return bounds_; }
    const NodeArray& nodes() const { return nodes_; }
    // A tree whose binary root is a leaf has no node: its root is that leaf (rootCount() > 0).
    std::uint32_t rootReference() const { return rootReference_; }
    std::uint32_t rootCount() const { return rootCount_; }

private:
    NodeArray nodes_;
    AABB bounds_;
    std::uint32_t rootReference_ = 0;
    std::uint32_t rootCount_ = 0;
};

extern template class WideTree<4>;
extern template class WideTree<8>;

}  // namespace tessera
