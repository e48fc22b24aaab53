#include "tessera/geometry/AABBoxTree.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace tessera {

namespace {

constexpr float traversalCost = AABBoxTree::traversalCost;
constexpr float intersectionCost = AABBoxTree::intersectionCost;
constexpr int maxBinCount = 16;
// Subtrees of more primitives than this are built as OpenMP tasks.
constexpr std::uint32_t parallelSubtreeSize = 8192;

struct Split {
    int axis = -1;
    int bin = 0;  // primitives in bins [0, bin) go left
    float cost = std::numeric_limits<float>::infinity();
};

int binCountFor(std::uint32_t primitives) {
    return static_cast<int>(std::min<std::uint32_t>(maxBinCount, std::max<std::uint32_t>(2, primitives)));
}

// The bin of a centroid coordinate, clamped so that the maximum lands in the last bin.
int binOf(float coordinate, float low, float toBin, int bins) {
    return std::min(bins - 1, static_cast<int>((coordinate - low) * toBin));
}

// The cheapest binned SAH split of primitives [first, last) (Wald 2007, sec. 3): one pass bins the
// primitives on all three axes, then a sweep from each side gives the cost of every bin boundary.
Split bestSahSplit(const std::uint32_t* first, const std::uint32_t* last, const std::vector<AABB>& bounds,
                   const std::vector<glm::vec3>& centroids, const AABB& centroidBox, float nodeArea, int bins) {
    struct Bin {
        AABB box;
        int count;
    };
    Bin bin[3][maxBinCount];
    for (int axis = 0; axis < 3; ++axis) {
        for (int b = 0; b < bins; ++b) {
            bin[axis][b] = {AABB{}, 0};
        }
    }
    const glm::vec3 extent = centroidBox.extent();
    glm::vec3 toBin(0.0f);
    for (int axis = 0; axis < 3; ++axis) {
        toBin[axis] = extent[axis] > 0.0f ? static_cast<float>(bins) / extent[axis] : 0.0f;
    }
    for (const std::uint32_t* p = first; p != last; ++p) {
        const AABB& box = bounds[*p];
        for (int axis = 0; axis < 3; ++axis) {
            Bin& target = bin[axis][binOf(centroids[*p][axis], centroidBox.min[axis], toBin[axis], bins)];
            target.box.grow(box);
            ++target.count;
        }
    }
    Split best;
    for (int axis = 0; axis < 3; ++axis) {
        if (!(extent[axis] > 0.0f)) {
            continue;
        }
        float rightArea[maxBinCount];
        int rightCount[maxBinCount];
        AABB sweep;
        int count = 0;
        for (int b = bins - 1; b > 0; --b) {
            sweep.grow(bin[axis][b].box);
            count += bin[axis][b].count;
            rightArea[b] = sweep.surfaceArea();
            rightCount[b] = count;
        }
        sweep = AABB{};
        count = 0;
        for (int b = 0; b < bins - 1; ++b) {
            sweep.grow(bin[axis][b].box);
            count += bin[axis][b].count;
            const int right = rightCount[b + 1];
            if (count == 0 || right == 0) {
                continue;
            }
            const float cost = traversalCost + intersectionCost *
                                                   (sweep.surfaceArea() * static_cast<float>(count) +
                                                    rightArea[b + 1] * static_cast<float>(right)) / nodeArea;
            if (cost < best.cost) {
                best = {axis, b + 1, cost};
            }
        }
    }
    return best;
}

// Builds subtrees into a node array with room for a full binary tree (2n - 1 nodes for n
// primitives): the descendants of a node of n primitives own the 2n - 2 slots from its `freeSlot`, so
// that subtrees can be built in parallel and still land in the same places on every run. The gaps
// that leaves of several primitives leave are squeezed out afterwards.
class TreeBuild {
public:
    TreeBuild(const std::vector<AABB>& bounds, std::vector<std::uint32_t>& order, std::vector<AABBoxTree::Node>& nodes,
            std::uint32_t leafCap, AABBoxTree::Builder kind, std::vector<float>* predictedCosts)
        : bounds_(bounds), order_(order), nodes_(nodes), leafCap_(leafCap), kind_(kind), predictedCosts_(predictedCosts),
          centroids_(bounds.size()) {
        for (std::size_t i = 0; i < bounds.size(); ++i) {
            centroids_[i] = bounds[i].center();
        }
    }

    const std::vector<glm::vec3>& centroids() const { return centroids_; }

    void buildNode(std::uint32_t node, std::uint32_t begin, std::uint32_t end, std::uint32_t freeSlot,
                   const AABB& box, const AABB& centroidBox) {
        AABBoxTree::Node& out = nodes_[node];
        out.boundsMin = box.min;
        out.boundsMax = box.max;
        const std::uint32_t count = end - begin;
        const auto makeLeaf = [&] {
            out.firstChildOrPrimitive = begin;
            out.primitiveCount = count;
        };
        if (count == 1) {
            makeLeaf();
            return;
        }
        std::uint32_t* first = order_.data() + begin;
        std::uint32_t* last = order_.data() + end;
        int axis = -1;
        int splitBin = 0;
        int bins = 2;
        float low = 0.0f;
        float toBin = 0.0f;
        if (kind_ == AABBoxTree::Builder::midpoint) {
            if (count <= leafCap_) {
                makeLeaf();
                return;
            }
            // Two bins split exactly at the middle of the centroid bounds.
            axis = centroidBox.longestAxis();
            splitBin = 1;
        } else {
            bins = binCountFor(count);
            const float area = box.surfaceArea();
            const Split best = area > 0.0f ? bestSahSplit(first, last, bounds_, centroids_, centroidBox, area, bins)
                                           : Split{};
            if (count <= leafCap_ && !(best.cost < intersectionCost * static_cast<float>(count))) {
                makeLeaf();
                return;
            }
            axis = best.axis;
            splitBin = best.bin;
            if (predictedCosts_ != nullptr && axis >= 0) {
                (*predictedCosts_)[node] = best.cost;
            }
        }

        // Partition by bin, exactly as the primitives were binned, growing each side's boxes on the
        // way so that the children need no pass of their own to find them.
        AABB leftBox, rightBox, leftCentroids, rightCentroids;
        std::uint32_t* split = first;
        const float extent = axis >= 0 ? centroidBox.max[axis] - centroidBox.min[axis] : 0.0f;
        if (axis >= 0 && extent > 0.0f) {
            low = centroidBox.min[axis];
            toBin = static_cast<float>(bins) / extent;
            std::uint32_t* right = last;
            while (split < right) {
                const std::uint32_t p = *split;
                if (binOf(centroids_[p][axis], low, toBin, bins) < splitBin) {
                    leftBox.grow(bounds_[p]);
                    leftCentroids.grow(centroids_[p]);
                    ++split;
                } else {
                    rightBox.grow(bounds_[p]);
                    rightCentroids.grow(centroids_[p]);
                    std::swap(*split, *--right);
                }
            }
        }
        // Every centroid on one side (they coincide, or a flat box left no plane): halve by count so
        // that leaves still respect the cap.
        if (split == first || split == last) {
            split = first + count / 2;
            leftBox = rightBox = leftCentroids = rightCentroids = AABB{};
            for (std::uint32_t* p = first; p != last; ++p) {
                (p < split ? leftBox : rightBox).grow(bounds_[*p]);
                (p < split ? leftCentroids : rightCentroids).grow(centroids_[*p]);
            }
        }
        const auto mid = static_cast<std::uint32_t>(split - order_.data());
        const std::uint32_t leftCount = mid - begin;
        const std::uint32_t left = freeSlot;
        const std::uint32_t right = freeSlot + 1;
        const std::uint32_t leftFree = freeSlot + 2;
        const std::uint32_t rightFree = leftFree + 2 * leftCount - 2;
        out.firstChildOrPrimitive = left;
        out.primitiveCount = 0;
        if (count > parallelSubtreeSize) {
#pragma omp task default(shared) firstprivate(left, begin, mid, leftFree, leftBox, leftCentroids)
            buildNode(left, begin, mid, leftFree, leftBox, leftCentroids);
            buildNode(right, mid, end, rightFree, rightBox, rightCentroids);
#pragma omp taskwait
        } else {
            buildNode(left, begin, mid, leftFree, leftBox, leftCentroids);
            buildNode(right, mid, end, rightFree, rightBox, rightCentroids);
        }
    }

private:
    const std::vector<AABB>& bounds_;
    std::vector<std::uint32_t>& order_;
    std::vector<AABBoxTree::Node>& nodes_;
    std::uint32_t leafCap_;
    AABBoxTree::Builder kind_;
    std::vector<float>* predictedCosts_;  // by sparse node index; null when nobody asked
    std::vector<glm::vec3> centroids_;
};

}  // namespace

void AABBoxTree::build(const std::vector<AABB>& primitiveBounds, int maxLeafSize, Builder builder,
                       std::vector<float>* predictedSplitCosts) {
    nodes_.clear();
    if (predictedSplitCosts != nullptr) {
        predictedSplitCosts->clear();
    }
    primitiveOrder_.resize(primitiveBounds.size());
    std::iota(primitiveOrder_.begin(), primitiveOrder_.end(), 0u);
    if (primitiveBounds.empty()) {
        return;
    }
    const auto count = static_cast<std::uint32_t>(primitiveBounds.size());
    std::vector<Node> sparse(2 * static_cast<std::size_t>(count) - 1);
    std::vector<float> sparseCosts;
    if (predictedSplitCosts != nullptr) {
        sparseCosts.assign(sparse.size(), std::numeric_limits<float>::quiet_NaN());
    }
    TreeBuild work(primitiveBounds, primitiveOrder_, sparse, static_cast<std::uint32_t>(std::max(1, maxLeafSize)),
                   builder, predictedSplitCosts != nullptr ? &sparseCosts : nullptr);
    AABB box;
    AABB centroidBox;
    for (std::uint32_t i = 0; i < count; ++i) {
        box.grow(primitiveBounds[i]);
        centroidBox.grow(work.centroids()[i]);
    }
    if (count > parallelSubtreeSize) {
#pragma omp parallel
#pragma omp single
        work.buildNode(0, 0, count, 1, box, centroidBox);
    } else {
        work.buildNode(0, 0, count, 1, box, centroidBox);
    }

    // Squeeze out the unused slots, keeping each inner node's children adjacent and the nodes in
    // depth-first order; the padding node after the root puts every pair at an even index.
    std::size_t used = 0;  // nodes reachable from the root
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pending;  // (dense index, sparse index)
    pending.emplace_back(0, 0);
    while (!pending.empty()) {
        const std::uint32_t from = pending.back().second;
        pending.pop_back();
        ++used;
        if (!sparse[from].isLeaf()) {
            pending.emplace_back(0, sparse[from].firstChildOrPrimitive);
            pending.emplace_back(0, sparse[from].firstChildOrPrimitive + 1);
        }
    }
    nodes_.resize(used + 1);
    if (predictedSplitCosts != nullptr) {
        predictedSplitCosts->assign(nodes_.size(), std::numeric_limits<float>::quiet_NaN());
        (*predictedSplitCosts)[0] = sparseCosts[0];
    }
    nodes_[0] = sparse[0];
    nodes_[paddingNode] = Node{sparse[0].boundsMin, 0, sparse[0].boundsMax, 0};
    std::uint32_t next = 2;
    pending.emplace_back(0, 0);
    while (!pending.empty()) {
        const auto [dense, from] = pending.back();
        pending.pop_back();
        if (sparse[from].isLeaf()) {
            continue;
        }
        const std::uint32_t childrenFrom = sparse[from].firstChildOrPrimitive;
        nodes_[dense].firstChildOrPrimitive = next;
        nodes_[next] = sparse[childrenFrom];
        nodes_[next + 1] = sparse[childrenFrom + 1];
        if (predictedSplitCosts != nullptr) {
            (*predictedSplitCosts)[next] = sparseCosts[childrenFrom];
            (*predictedSplitCosts)[next + 1] = sparseCosts[childrenFrom + 1];
        }
        pending.emplace_back(next + 1, childrenFrom + 1);
        pending.emplace_back(next, childrenFrom);
        next += 2;
    }
}

std::vector<std::uint32_t> AABBoxTree::takePrimitiveOrder() {
    return std::move(primitiveOrder_);
}

float AABBoxTree::sahCost() const {
    if (nodes_.empty()) {
        return 0.0f;
    }
    const float rootArea = AABB{nodes_[0].boundsMin, nodes_[0].boundsMax}.surfaceArea();
    if (!(rootArea > 0.0f)) {
        return intersectionCost * static_cast<float>(nodes_[0].isLeaf() ? nodes_[0].primitiveCount : 0);
    }
    double cost = 0.0;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        if (i == paddingNode) {
            continue;
        }
        const Node& node = nodes_[i];
        const double relativeArea = AABB{node.boundsMin, node.boundsMax}.surfaceArea() / rootArea;
        cost += node.isLeaf() ? relativeArea * intersectionCost * node.primitiveCount : relativeArea * traversalCost;
    }
    return static_cast<float>(cost);
}

AABB AABBoxTree::bounds() const {
    if (nodes_.empty()) {
        return {};
    }
    return {nodes_[0].boundsMin, nodes_[0].boundsMax};
}

}  // namespace tessera
