#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/core/AlignedAllocator.hpp"
#include "tessera/core/Isa.hpp"
#include "tessera/core/Ray.hpp"

#include <cmath>
#include <cstdint>
#include <cstddef>
#include <cstring>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tessera {

namespace detail {
class RobustBoxTest;
// The default per-node hook of AABBoxTree::traverse: does nothing.
struct IgnoreNode {
    template <class Node>
    void operator()(const Node&) const {}
};
}  // namespace detail

// A bounding volume hierarchy of axis-aligned boxes over a list of primitives (the report's
// AABBoxTree). Nodes live in one flat array of 32-byte nodes, aligned so that the two children of an
// inner node, which are adjacent, share one 64-byte cache line: the root is node 0, node 1 is unused
// padding, and every pair of children starts at an even index. Building reorders the primitives so that each leaf holds a contiguous range:
// primitiveOrder()[i] is the input index of the i-th primitive in tree order.
class AABBoxTree {
public:
    struct Node {
        glm::vec3 boundsMin;
        std::uint32_t firstChildOrPrimitive;  // inner: index of the left child; leaf: first primitive
        glm::vec3 boundsMax;
        std::uint32_t primitiveCount;         // 0 for an inner node
        bool isLeaf() const { return primitiveCount != 0; }
    };
    static_assert(sizeof(Node) == 32, "a node is 32 bytes");

    AABBoxTree() = default;

    enum class Builder {
        // The report's: split at the center of the centroid bounds along their longest axis; a node
        // of at most maxLeafSize primitives becomes a leaf.
        midpoint,
        // Binned surface-area heuristic (Wald 2007, "On fast Construction of SAH-based Bounding
        // Volume Hierarchies"): the split of least expected cost over 16 bins per axis; a node of at
        // most maxLeafSize primitives becomes a leaf when no split is cheaper.
        sah,
    };

    // Builds the tree; every leaf holds at most maxLeafSize (>= 1) primitives, also when centroids
    // coincide (such a node is halved by count). Primitive boxes must be finite. The build runs on
    // the OpenMP threads (subtrees as tasks, the top nodes' binning and partitions in chunks) and
    // gives the same tree, bit for bit, for any thread count: the split of a node depends only on
    // its primitives (bin boxes are unions, counts integers, both exact in any order), a partition
    // in chunks puts each primitive where the serial one does, and each subtree's nodes are placed
    // by its primitive count, not by which task finished first.
    // `predictedSplitCosts`, when given, receives for each node of nodes() the cost the SAH sweep
    // predicted for the split it chose there (traversalCost + intersectionCost * (left area * left
    // count + right area * right count) / node area), and NaN for leaves and nodes the sweep did not
    // split (the midpoint builder, coincident centroids): the record tests hold the tree to.
    // `wideLeafSize`, when not 0, is the leaf limit of the WideTree this tree is built for: every node
    // but the root with at most that many primitives is made a leaf (of up to wideLeafSize, which may
    // exceed maxLeafSize) without being split, since the collapse makes such a node one wide leaf
    // whatever lies below it (WideTree::build). The wide tree is then the same, node for node; only
    // the order of the primitives inside such a leaf differs: the order the partitions above it left.
    void build(const std::vector<AABB>& primitiveBounds, int maxLeafSize, Builder builder = Builder::sah,
               std::vector<float>* predictedSplitCosts = nullptr, std::uint32_t wideLeafSize = 0);
    // The wideLeafSize of the last build (0: none). When it is not 0, every inner node but the root
    // holds more than that many primitives, which WideTree::build reads without counting them.
    std::uint32_t wideLeafSize() const { return wideLeafSize_; }

    // Relative costs of visiting a node and of testing one primitive, for the SAH. A traversal step
    // (two box tests and the ordering of the children) measured about twice a Möller-Trumbore test
    // in `tessera bench rays`; the ratio trades tree depth against leaf size (docs/performance.md).
    static constexpr float traversalCost = 1.0f;
    static constexpr float intersectionCost = 0.5f;

    // Expected cost of a ray through the tree under the SAH: the sum over inner nodes of
    // area / root area * traversalCost, plus over leaves of area / root area * count * intersectionCost.
    float sahCost() const;

    static constexpr std::size_t paddingNode = 1;  // never referenced; a copy of the root's box
    using NodeArray = std::vector<Node, AlignedAllocator<Node, 64>>;
    const NodeArray& nodes() const { return nodes_; }
    const std::vector<std::uint32_t>& primitiveOrder() const { return primitiveOrder_; }
    // Moves the order out (owners that reorder their primitives need it only once); primitiveOrder()
    // is empty afterwards.
    std::vector<std::uint32_t> takePrimitiveOrder();
    AABB bounds() const;

    // The one walk of the tree (madmann91/bvh v2's intersect(ray, start, stack, leaf_fn, inner_fn)
    // is the model): visits the leaves whose boxes the ray enters before tMax, nearer child first,
    // pruning by the current tMax. `visitLeaf(first, count, tMax)` tests primitives
    // [first, first + count) in tree order, may lower tMax, and returns true to stop the traversal
    // (any-hit queries). `visitNode(node)` is called on every node the walk enters, inner or leaf,
    // root included (the bench counts them). BoxTest is constructed from the ray and decides which
    // boxes the ray enters (see detail::RobustBoxTest for the interface); the renderer uses the
    // default, the bench swaps in a plain one to show what robustness buys.
    template <class BoxTest = detail::RobustBoxTest, class VisitLeaf, class VisitNode = detail::IgnoreNode>
    void traverse(const Ray& ray, float& tMax, VisitLeaf&& visitLeaf, VisitNode&& visitNode = VisitNode{}) const;

private:
    NodeArray nodes_;
    std::vector<std::uint32_t> primitiveOrder_;
    std::uint32_t wideLeafSize_ = 0;
};

// How a tree is built (the scene's `render.leaf_size` and `render.bvh`, or --leaf-size and --bvh),
// and for which instruction set's ray kernel a mesh lays out its wide tree (the CPU's best unless a
// test asks for another it has).
struct TreeSettings {
    int maxLeafSize = 4;
    AABBoxTree::Builder builder = AABBoxTree::Builder::sah;
    Isa isa = bestIsa();
};

namespace detail {

// The ray as the traversal's box test wants it: 1 / direction, and for each axis the byte offsets
// in a Node of the slab plane the ray enters by and the one it leaves by (min or max, by the sign of
// the direction, -0 counting as negative; Williams et al. 2005, see AABB::intersect).
struct TraversalRay {
    glm::vec3 origin;
    glm::vec3 inverse;
    std::uint32_t nearOffset[3];
    std::uint32_t farOffset[3];

    explicit TraversalRay(const Ray& ray) : origin(ray.origin), inverse(1.0f / ray.direction) {
        for (int axis = 0; axis < 3; ++axis) {
            const auto minOffset = static_cast<std::uint32_t>(offsetof(AABBoxTree::Node, boundsMin) + 4 * axis);
            const auto maxOffset = static_cast<std::uint32_t>(offsetof(AABBoxTree::Node, boundsMax) + 4 * axis);
            const bool negative = std::signbit(inverse[axis]);
            nearOffset[axis] = negative ? maxOffset : minOffset;
            farOffset[axis] = negative ? minOffset : maxOffset;
        }
    }
};

inline float planeAt(const AABBoxTree::Node& node, std::uint32_t offset) {
    float value;
    std::memcpy(&value, reinterpret_cast<const char*>(&node) + offset, sizeof value);
    return value;
}

// AABB::intersect for a tree node: the same operations in the same order, so both agree bit for
// bit, with the planes picked by precomputed offsets instead of per-axis selects.
inline bool hitNode(const AABBoxTree::Node& node, const TraversalRay& ray, float tMax, float& tNear) {
    float enter = 0.0f;
    float exit = tMax;
    for (int axis = 0; axis < 3; ++axis) {
        const float near = (planeAt(node, ray.nearOffset[axis]) - ray.origin[axis]) * ray.inverse[axis];
        const float far =
            (planeAt(node, ray.farOffset[axis]) - ray.origin[axis]) * ray.inverse[axis] * AABB::exitEnlargement;
        enter = near > enter ? near : enter;
        exit = far < exit ? far : exit;
    }
    tNear = enter;
    return enter <= exit;
}

#if defined(__SSE2__)
// The ray as the two-child box test wants it: hitNode's operations on the x, y, z lanes of SSE2
// vectors, one vector per child. The masks pick each lane's entry and exit plane from the node's
// boundsMin and boundsMax vectors by the sign of the direction, as hitNode's offsets do, and clear
// the fourth lane (the node's index and count bits, which must never reach the float unit: as
// denormals they take the slow microcode path). The two origins differ only in that fourth lane, so
// that with an inverse of +inf there it enters at -inf and leaves at +inf: it never decides a hit.
struct ChildBoxRay {
    __m128 originEnter;
    __m128 originExit;
    __m128 inverse;
    __m128 negative;  // all ones in the lanes of a negative direction: enter by max, leave by min
    __m128 positive;  // all ones in the other lanes of x, y, z

    explicit ChildBoxRay(const TraversalRay& ray) {
        const float infinity = std::numeric_limits<float>::infinity();
        originEnter = _mm_setr_ps(ray.origin.x, ray.origin.y, ray.origin.z, 1.0f);
        originExit = _mm_setr_ps(ray.origin.x, ray.origin.y, ray.origin.z, -1.0f);
        inverse = _mm_setr_ps(ray.inverse.x, ray.inverse.y, ray.inverse.z, infinity);
        // The sign test of TraversalRay: -0 counts as negative.
        const int x = std::signbit(ray.inverse.x) ? -1 : 0;
        const int y = std::signbit(ray.inverse.y) ? -1 : 0;
        const int z = std::signbit(ray.inverse.z) ? -1 : 0;
        negative = _mm_castsi128_ps(_mm_setr_epi32(x, y, z, 0));
        positive = _mm_castsi128_ps(_mm_setr_epi32(~x, ~y, ~z, 0));
    }
};

// hitNode on both children of an inner node at once (they are adjacent and share a 64-byte line),
// bit for bit: the planes, the subtraction, the products and the enlargement are the same IEEE
// operations lane by lane. maxps(a, b) is `a > b ? a : b` and minps(a, b) is `a < b ? a : b`
// (returning b when either is NaN), so starting from 0 and tMax they drop a NaN lane (a ray in a slab
// plane along an axis it does not move on) exactly as hitNode's selects do; after that first step no
// lane is NaN, and the order of the remaining maxima and minima does not change their value.
// Returns bit 0 for a hit of the left child, bit 1 for the right, with their entry distances.
inline int hitChildren(const AABBoxTree::Node* children, const ChildBoxRay& ray, float tMax, float& tLeft,
                       float& tRight) {
    const float* const left = reinterpret_cast<const float*>(children);
    const __m128 leftMin = _mm_load_ps(left);
    const __m128 leftMax = _mm_load_ps(left + 4);
    const __m128 rightMin = _mm_load_ps(left + 8);
    const __m128 rightMax = _mm_load_ps(left + 12);
    const __m128 enlargement = _mm_set1_ps(AABB::exitEnlargement);
    const __m128 limit = _mm_set1_ps(tMax);
    const __m128 zero = _mm_setzero_ps();
    const auto distances = [&](__m128 lowPlanes, __m128 highPlanes, __m128& enter, __m128& exit) {
        const __m128 enterPlanes =
            _mm_or_ps(_mm_and_ps(highPlanes, ray.negative), _mm_and_ps(lowPlanes, ray.positive));
        const __m128 exitPlanes =
            _mm_or_ps(_mm_and_ps(lowPlanes, ray.negative), _mm_and_ps(highPlanes, ray.positive));
        enter = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(enterPlanes, ray.originEnter), ray.inverse), zero);
        exit = _mm_min_ps(_mm_mul_ps(_mm_mul_ps(_mm_sub_ps(exitPlanes, ray.originExit), ray.inverse), enlargement),
                          limit);
    };
    __m128 leftEnter, leftExit, rightEnter, rightExit;
    distances(leftMin, leftMax, leftEnter, leftExit);
    distances(rightMin, rightMax, rightEnter, rightExit);
    // Interleave the children (lanes: left x, right x, left y, right y / left z, right z, left w,
    // right w) and reduce the lanes so that lane 0 holds the left child's result and lane 1 the right's.
    __m128 enter = _mm_max_ps(_mm_unpacklo_ps(leftEnter, rightEnter), _mm_unpackhi_ps(leftEnter, rightEnter));
    enter = _mm_max_ps(enter, _mm_movehl_ps(enter, enter));
    __m128 exit = _mm_min_ps(_mm_unpacklo_ps(leftExit, rightExit), _mm_unpackhi_ps(leftExit, rightExit));
    exit = _mm_min_ps(exit, _mm_movehl_ps(exit, exit));
    tLeft = _mm_cvtss_f32(enter);
    tRight = _mm_cvtss_f32(_mm_shuffle_ps(enter, enter, _MM_SHUFFLE(1, 1, 1, 1)));
    return _mm_movemask_ps(_mm_cmple_ps(enter, exit)) & 3;
}
#else
// Without SSE2 the two children are tested one after the other.
struct ChildBoxRay {
    const TraversalRay& ray;
    explicit ChildBoxRay(const TraversalRay& traversalRay) : ray(traversalRay) {}
};

inline int hitChildren(const AABBoxTree::Node* children, const ChildBoxRay& ray, float tMax, float& tLeft,
                       float& tRight) {
    return (hitNode(children[0], ray.ray, tMax, tLeft) ? 1 : 0) | (hitNode(children[1], ray.ray, tMax, tRight) ? 2 : 0);
}
#endif

// The renderer's box test, as AABBoxTree::traverse's BoxTest wants it: made once per ray; `node`
// tests one box (the root), `children` the two children of an inner node, which are adjacent,
// returning bit 0 for a hit of the left child and bit 1 for the right, with their entry distances.
// Both are hitNode's operations, so they agree bit for bit.
class RobustBoxTest {
public:
    explicit RobustBoxTest(const Ray& ray) : ray_(ray), childRay_(ray_) {}
    bool node(const AABBoxTree::Node& box, float tMax, float& tNear) const { return hitNode(box, ray_, tMax, tNear); }
    int children(const AABBoxTree::Node* pair, float tMax, float& tLeft, float& tRight) const {
        return hitChildren(pair, childRay_, tMax, tLeft, tRight);
    }

private:
    TraversalRay ray_;
    ChildBoxRay childRay_;
};

}  // namespace detail

template <class BoxTest, class VisitLeaf, class VisitNode>
void AABBoxTree::traverse(const Ray& ray, float& tMax, VisitLeaf&& visitLeaf, VisitNode&& visitNode) const {
    if (nodes_.empty()) {
        return;
    }
    const BoxTest boxTest(ray);
    float tRoot = 0.0f;
    if (!boxTest.node(nodes_[0], tMax, tRoot)) {
        return;
    }
    // Entries hold a node and the distance at which the ray enters its box; an entry whose box the
    // ray enters beyond the current tMax is skipped when popped. The fixed stack covers balanced
    // trees; degenerate ones (a midpoint split of clustered centroids) spill into `overflow`.
    struct Entry {
        std::uint32_t node;
        float tEnter;
    };
    constexpr int fixedCapacity = 64;
    Entry fixedStack[fixedCapacity];
    std::vector<Entry> overflow;
    int stackSize = 0;
    const auto push = [&](Entry entry) {
        if (stackSize < fixedCapacity) {
            fixedStack[stackSize++] = entry;
        } else {
            overflow.push_back(entry);
        }
    };
    const auto pop = [&](Entry& entry) {
        if (!overflow.empty()) {
            entry = overflow.back();
            overflow.pop_back();
            return true;
        }
        if (stackSize > 0) {
            entry = fixedStack[--stackSize];
            return true;
        }
        return false;
    };

    std::uint32_t current = 0;
    for (;;) {
        const Node& node = nodes_[current];
        visitNode(node);
        if (node.isLeaf()) {
            if (visitLeaf(node.firstChildOrPrimitive, node.primitiveCount, tMax)) {
                return;
            }
        } else {
            const std::uint32_t left = node.firstChildOrPrimitive;
            const std::uint32_t right = left + 1;
            float tLeft = 0.0f;
            float tRight = 0.0f;
            const int hits = boxTest.children(&nodes_[left], tMax, tLeft, tRight);
            const bool hitLeft = (hits & 1) != 0;
            const bool hitRight = (hits & 2) != 0;
            // Branch-free ordering: a missed child is at +inf, the nearer one is visited next and the
            // farther one pushed only if it was hit (the slot is written either way).
            constexpr float none = std::numeric_limits<float>::infinity();
            const float dLeft = hitLeft ? tLeft : none;
            const float dRight = hitRight ? tRight : none;
            const bool rightFirst = dRight < dLeft;
            const float dNear = rightFirst ? dRight : dLeft;
            const float dFar = rightFirst ? dLeft : dRight;
            if (dNear != none) {
                current = rightFirst ? right : left;
                if (dFar != none) {
                    push(Entry{rightFirst ? left : right, dFar});
                }
                continue;
            }
        }
        Entry next{};
        do {
            if (!pop(next)) {
                return;
            }
        } while (next.tEnter > tMax);
        current = next.node;
    }
}

}  // namespace tessera
