#include "tessera/geometry/WideTree.hpp"

#include "tessera/core/HugePages.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace tessera {

namespace {

using BinaryNode = AABBoxTree::Node;

float areaOf(const BinaryNode& node) {
    return AABB{node.boundsMin, node.boundsMax}.surfaceArea();
}

template <int W>
class Collapse {
public:
    Collapse(const AABBoxTree& binary, typename WideTree<W>::NodeArray& nodes,
             const std::function<std::uint32_t(std::uint32_t, std::uint32_t)>& placeLeaf, std::uint32_t leafLimit)
        : binary_(binary.nodes()), nodes_(nodes), placeLeaf_(placeLeaf), leafLimit_(leafLimit),
          stopped_(binary.wideLeafSize() != 0 && binary.wideLeafSize() == leafLimit) {
        // A tree built to stop at these wide leaves (AABBoxTree::build's wideLeafSize) has only
        // inner nodes of more than leafLimit primitives below its root: its wide leaves are its
        // binary leaves, whose first primitive and count the nodes hold, so nothing needs counting.
        if (stopped_) {
            return;
        }
        firstPrimitive_.assign(binary_.size(), 0);
        primitives_.assign(binary_.size(), 0);
        // Children follow their parent in the binary array (AABBoxTree lays it out depth first), so
        // one backward pass sees every child before its parent. The left child holds the lower part
        // of its parent's range, so a subtree's first primitive is its left child's.
        for (std::size_t i = binary_.size(); i-- > 0;) {
            const BinaryNode& n = binary_[i];
            if (i == AABBoxTree::paddingNode) {
                continue;
            }
            if (n.isLeaf()) {
                firstPrimitive_[i] = n.firstChildOrPrimitive;
                primitives_[i] = n.primitiveCount;
            } else {
                firstPrimitive_[i] = firstPrimitive_[n.firstChildOrPrimitive];
                primitives_[i] = primitives_[n.firstChildOrPrimitive] + primitives_[n.firstChildOrPrimitive + 1];
            }
        }
    }

    // A binary node whose subtree holds at most leafLimit primitives becomes one wide leaf: its
    // primitives are contiguous in tree order, and testing them as one block costs less than the
    // node steps that would lead to its leaves.
    bool isWideLeaf(std::uint32_t node) const {
        return binary_[node].isLeaf() || (!stopped_ && primitives_[node] <= leafLimit_);
    }
    std::uint32_t firstPrimitive(std::uint32_t node) const {
        return stopped_ ? binary_[node].firstChildOrPrimitive : firstPrimitive_[node];
    }
    std::uint32_t primitives(std::uint32_t node) const {
        return stopped_ ? binary_[node].primitiveCount : primitives_[node];
    }

    // Fills wide node `into` from the children of binary inner node `from`, then recurses into its
    // inner children in child order.
    void fill(std::uint32_t into, std::uint32_t from) {
        std::uint32_t children[W];
        float openable[W];  // an inner child's area, -1 for a child that becomes a wide leaf
        int count = 0;
        const auto add = [&](int at, std::uint32_t child) {
            children[at] = child;
            openable[at] = isWideLeaf(child) ? -1.0f : areaOf(binary_[child]);
        };
        add(count++, binary_[from].firstChildOrPrimitive);
        add(count++, binary_[from].firstChildOrPrimitive + 1);
        // Open the inner child of largest area until W children (the first of equal areas, so
        // the tree is the same on every run); its two children take its place, keeping the order.
        while (count < W) {
            int widest = -1;
            float widestArea = -1.0f;
            for (int i = 0; i < count; ++i) {
                if (openable[i] > widestArea) {
                    widest = i;
                    widestArea = openable[i];
                }
            }
            if (widest < 0) {
                break;
            }
            const std::uint32_t opened = binary_[children[widest]].firstChildOrPrimitive;
            for (int i = count; i > widest + 1; --i) {
                children[i] = children[i - 1];
                openable[i] = openable[i - 1];
            }
            add(widest, opened);
            add(widest + 1, opened + 1);
            ++count;
        }
        constexpr float infinity = std::numeric_limits<float>::infinity();
        for (int lane = 0; lane < W; ++lane) {
            typename WideTree<W>::Node& out = nodes_[into];
            const bool used = lane < count;
            for (int axis = 0; axis < 3; ++axis) {
                out.lower[axis][lane] = used ? binary_[children[lane]].boundsMin[axis] : infinity;
                out.upper[axis][lane] = used ? binary_[children[lane]].boundsMax[axis] : -infinity;
            }
            out.reference[lane] = 0;
            out.count[lane] = 0;
        }
        for (int lane = 0; lane < count; ++lane) {
            if (isWideLeaf(children[lane])) {
                const std::uint32_t first = firstPrimitive(children[lane]);
                const std::uint32_t leafCount = primitives(children[lane]);
                nodes_[into].reference[lane] = placeLeaf_(first, leafCount);
                nodes_[into].count[lane] = leafCount;
            } else {
                const auto node = static_cast<std::uint32_t>(nodes_.size());
                nodes_.emplace_back();
                nodes_[into].reference[lane] = node;
                fill(node, children[lane]);
            }
        }
    }

private:
    const AABBoxTree::NodeArray& binary_;
    typename WideTree<W>::NodeArray& nodes_;
    const std::function<std::uint32_t(std::uint32_t, std::uint32_t)>& placeLeaf_;
    std::uint32_t leafLimit_;
    bool stopped_;  // the wide leaves are the binary leaves: the two arrays below stay empty
    std::vector<std::uint32_t> firstPrimitive_;  // per binary node, the first primitive below it
    std::vector<std::uint32_t> primitives_;      // per binary node, the primitives below it
};

}  // namespace

template <int W>
void WideTree<W>::build(const AABBoxTree& binary, std::uint32_t leafLimit,
                     const std::function<std::uint32_t(std::uint32_t first, std::uint32_t count)>& placeLeaf) {
    nodes_.clear();
    rootReference_ = 0;
    rootCount_ = 0;
    bounds_ = binary.bounds();
    if (binary.nodes().empty()) {
        return;
    }
    const AABBoxTree::Node& root = binary.nodes()[0];
    if (root.isLeaf()) {
        rootCount_ = root.primitiveCount;
        rootReference_ = placeLeaf(root.firstChildOrPrimitive, root.primitiveCount);
        return;
    }
    // (A root of at most leafLimit primitives under inner nodes stays a node: its children's boxes
    // are tested in one step either way.)
    NodeArray collapsed;
    reserveOnHugePages(collapsed, binary.nodes().size() / 2 + 1);  // at most one wide node per binary inner node
    collapsed.emplace_back();
    Collapse<W>(binary, collapsed, placeLeaf, leafLimit).fill(0, 0);
    // Kept at its size, as shrink_to_fit would, in an array advised onto huge pages before the copy
    // touches it.
    NodeArray fitted;
    reserveOnHugePages(fitted, collapsed.size());
    fitted.assign(collapsed.begin(), collapsed.end());
    nodes_ = std::move(fitted);
}

template <int W>
void WideTree<W>::checkedLeaves(const std::function<void(std::uint32_t reference, std::uint32_t count)>& leaf) const {
    if (nodes_.empty()) {
        if (rootCount_ != 0) {
            leaf(rootReference_, rootCount_);
        }
        return;
    }
    constexpr float infinity = std::numeric_limits<float>::infinity();
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        const Node& node = nodes_[i];
        for (int lane = 0; lane < W; ++lane) {
            // Made only for a message: a tree of a million triangles has a million lanes.
            const auto where = [&] { return "wide tree node " + std::to_string(i) + " lane " + std::to_string(lane); };
            if (node.count[lane] != 0) {
                leaf(node.reference[lane], node.count[lane]);
            } else if (node.reference[lane] != 0) {
                if (node.reference[lane] <= i || node.reference[lane] >= nodes_.size()) {
                    throw std::invalid_argument(where() + ": child node " + std::to_string(node.reference[lane]) +
                                                " is not after it in the " + std::to_string(nodes_.size()) +
                                                " nodes");
                }
            } else {
                for (int axis = 0; axis < 3; ++axis) {
                    if (!(node.lower[axis][lane] == infinity && node.upper[axis][lane] == -infinity)) {
                        throw std::invalid_argument(where() + ": an empty slot whose box is not empty");
                    }
                }
            }
        }
    }
}

template class WideTree<4>;
template class WideTree<8>;

}  // namespace tessera
