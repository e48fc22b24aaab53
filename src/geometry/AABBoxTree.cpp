#include "tessera/geometry/AABBoxTree.hpp"

#include "tessera/core/HugePages.hpp"

#include <emmintrin.h>
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace tessera {

namespace {

struct FreeDeleter {
    void operator()(void* data) const { std::free(data); }
};

template <class T>
using ScratchArray = std::unique_ptr<T[], FreeDeleter>;

// An uninitialised array of `count` trivial elements (only what the build writes is written), for
// a build's scratch: aligned to a huge page and advised onto huge pages when it spans one,
// otherwise to a cache line.
template <class T>
ScratchArray<T> scratchArray(std::size_t count) {
    static_assert(std::is_trivial<T>::value, "scratch elements are left uninitialised");
    static_assert(alignof(T) <= 64, "a cache line's alignment suffices");
    const std::size_t bytes = count * sizeof(T);
    const std::size_t alignment = bytes >= hugePageBytes ? hugePageBytes : 64;
    const std::size_t rounded = (bytes + alignment - 1) / alignment * alignment;  // aligned_alloc's contract
    void* const data = std::aligned_alloc(alignment, std::max(rounded, alignment));
    if (data == nullptr) {
        throw std::bad_alloc();
    }
    if (alignment == hugePageBytes) {
        adviseHugePages(data, rounded);
    }
    return ScratchArray<T>(static_cast<T*>(data));
}

constexpr float traversalCost = AABBoxTree::traversalCost;
constexpr float intersectionCost = AABBoxTree::intersectionCost;
constexpr int maxBinCount = 16;
// Subtrees of more primitives than this are built as OpenMP tasks.
constexpr std::uint32_t parallelSubtreeSize = 8192;
// Nodes of more than four chunks of primitives bin them in chunks, as OpenMP tasks (the top
// levels, where there are fewer subtrees than threads); the primitive records are made in chunks too.
constexpr std::uint32_t parallelBinningChunk = 32768;
// A node of more than this many primitives that has more than one thread to itself (the root, and
// below it while there are fewer subtrees than threads) is partitioned in chunks, as tasks.
constexpr std::uint32_t parallelPartitionSize = 4 * parallelBinningChunk;

// A box in SSE2 registers: x, y, z in lanes 0-2; lane 3 carries no meaning (a primitive's index
// bits, see PrimitiveRef) and is never read as a coordinate. min/max are exact, so boxes grown in
// any order or in any number of parts are the same bits.
struct Box4 {
    __m128 lower = _mm_set1_ps(std::numeric_limits<float>::infinity());
    __m128 upper = _mm_set1_ps(-std::numeric_limits<float>::infinity());

    void grow(__m128 low, __m128 high) {
        lower = _mm_min_ps(lower, low);
        upper = _mm_max_ps(upper, high);
    }
    void grow(__m128 point) { grow(point, point); }
    void grow(const Box4& box) { grow(box.lower, box.upper); }

    AABB aabb() const {
        alignas(16) float low[4];
        alignas(16) float high[4];
        _mm_store_ps(low, lower);
        _mm_store_ps(high, upper);
        return {{low[0], low[1], low[2]}, {high[0], high[1], high[2]}};
    }
    // AABB::surfaceArea, bit for bit: e = max(upper - lower, 0) per axis (maxps(0, d) returns d for
    // -0 and NaN as glm::max(d, 0) does), then 2 (ex ey + ey ez + ez ex) summed in that order.
    // Lane 3 is cleared first: index bits are denormal floats, which must not reach the float unit.
    float surfaceArea() const {
        const __m128 xyz = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
        const __m128 e = _mm_max_ps(_mm_setzero_ps(), _mm_sub_ps(_mm_and_ps(upper, xyz), _mm_and_ps(lower, xyz)));
        const __m128 products = _mm_mul_ps(e, _mm_shuffle_ps(e, e, _MM_SHUFFLE(3, 0, 2, 1)));  // xy, yz, zx
        const __m128 sum = _mm_add_ss(_mm_add_ss(products, _mm_shuffle_ps(products, products, _MM_SHUFFLE(1, 1, 1, 1))),
                                      _mm_shuffle_ps(products, products, _MM_SHUFFLE(2, 2, 2, 2)));
        return 2.0f * _mm_cvtss_f32(sum);
    }
};

// A primitive as the builder moves it: its box (Embree's PrimRef), with its input index in the
// otherwise unused fourth lane of the lower corner. The builder partitions these records in place,
// so that every pass over a node reads one contiguous run of memory.
struct alignas(32) PrimitiveRef {
    __m128 lower;  // x, y, z, index bits
    __m128 upper;  // x, y, z, 0

    std::uint32_t index() const { return static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_srli_si128(_mm_castps_si128(lower), 12))); }
    // The box's minimum with lane 3 cleared.
    __m128 lowerCorner() const { return _mm_and_ps(lower, _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0))); }
    // AABB::center's operations, 0.5 (min + max), with lane 3 cleared; `low` is lowerCorner().
    __m128 centroid(__m128 low) const { return _mm_mul_ps(_mm_add_ps(low, upper), _mm_set1_ps(0.5f)); }
    __m128 centroid() const { return centroid(lowerCorner()); }
};

// The map from a centroid to its bin on each axis, for one node: bin = min(bins - 1,
// (centroid - low) * bins / extent) truncated, and bin 0 on an axis where the centroids do not
// spread. Binning uses binsOf and the partition binsBelow, which agrees with it exactly, so a
// primitive lands on the side of the split its bin was counted on.
class BinMapping {
public:
    BinMapping(const Box4& centroids, int bins) : bins_(bins) {
        // AABB::extent and bins / extent lane by lane; lane 3 (extent 0) gets 0 like a flat axis.
        const __m128 xyz = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
        const __m128 extent = _mm_sub_ps(_mm_and_ps(centroids.upper, xyz), _mm_and_ps(centroids.lower, xyz));
        const __m128 spread = _mm_cmpgt_ps(extent, _mm_setzero_ps());
        toBin_ = _mm_and_ps(spread, _mm_div_ps(_mm_set1_ps(static_cast<float>(bins)), extent));
        spreadMask_ = _mm_movemask_ps(spread);
        low_ = _mm_and_ps(centroids.lower, xyz);
        lastBin_ = _mm_set1_ps(static_cast<float>(bins - 1));
    }

    int bins() const { return bins_; }
    bool spreads(int axis) const { return (spreadMask_ >> axis & 1) != 0; }
    // The bins of a centroid on x, y, z (lane 3 is 0). Clamping before the conversion equals
    // clamping after it, since the product is never negative.
    __m128i binsOf(__m128 centroid) const {
        return _mm_cvttps_epi32(_mm_min_ps(_mm_mul_ps(_mm_sub_ps(centroid, low_), toBin_), lastBin_));
    }
    // Bit a set where binsOf(centroid)[a] < bin (lane 3 is always set), for the partition, without the
    // bins themselves: for an integer bin in [1, bins - 1], the truncation of min(scaled, bins - 1)
    // is below bin exactly when the scaled offset (centroid - low) * bins / extent is, whatever
    // scaled is (a negative one truncates below bin and compares below it; a NaN one goes to the last
    // bin, as minps returns its second operand, and compares false). `bin` holds it in every lane.
    int binsBelow(__m128 centroid, __m128 bin) const {
        return _mm_movemask_ps(_mm_cmplt_ps(_mm_mul_ps(_mm_sub_ps(centroid, low_), toBin_), bin));
    }

private:
    __m128 low_;
    __m128 toBin_;
    __m128 lastBin_;
    int bins_;
    int spreadMask_;  // bit a: the centroids spread on axis a
};

// Per bin and axis, the box of the primitives whose centroids fall in the bin and their count. Only
// the node's bins are set. The three arrays have one layout, 48 bytes a bin and 16 an axis (a
// count is lane 0 of its 16 bytes), so that one byte offset per axis, made for all three axes by
// two SSE2 operations, addresses a primitive's box minimum, box maximum and count alike.
struct Bins {
    __m128 lower[maxBinCount][3];
    __m128 upper[maxBinCount][3];
    alignas(16) std::int32_t count[maxBinCount][3][4];  // lanes 1-3 stay 0

    explicit Bins(int bins) {
        const Box4 empty;
        for (int b = 0; b < bins; ++b) {
            for (int axis = 0; axis < 3; ++axis) {
                lower[b][axis] = empty.lower;
                upper[b][axis] = empty.upper;
                _mm_store_si128(reinterpret_cast<__m128i*>(count[b][axis]), _mm_setzero_si128());
            }
        }
    }
    // The counts of bin b on x, y, z (lane 3 is 0).
    __m128i counts(int b) const {
        const auto at = [&](int axis) { return _mm_load_si128(reinterpret_cast<const __m128i*>(count[b][axis])); };
        return _mm_unpacklo_epi64(_mm_unpacklo_epi32(at(0), at(1)), at(2));
    }
    // Lane 3 of a bin's box minimum is 0 (or +inf while empty), not an index's bits: the sweep takes
    // extents of whole boxes, and those bits are denormal floats.
    void add(const PrimitiveRef& p, const BinMapping& mapping) {
        const __m128 low = p.lowerCorner();
        // Byte offsets 48 bin + 16 axis; the 16-bit product is exact (bins < 16, 48 * 15 < 2^15).
        const __m128i offsets = _mm_add_epi32(_mm_mullo_epi16(mapping.binsOf(p.centroid(low)), _mm_set1_epi32(48)),
                                              _mm_setr_epi32(0, 16, 32, 0));
        const auto grow = [&](std::uint32_t offset) {
            char* const at = reinterpret_cast<char*>(this) + offset;  // one address, three displacements
            auto* const lowest = reinterpret_cast<__m128*>(at + offsetof(Bins, lower));
            auto* const high = reinterpret_cast<__m128*>(at + offsetof(Bins, upper));
            *lowest = _mm_min_ps(*lowest, low);
            *high = _mm_max_ps(*high, p.upper);
            ++*reinterpret_cast<std::int32_t*>(at + offsetof(Bins, count));
        };
        grow(static_cast<std::uint32_t>(_mm_cvtsi128_si32(offsets)));
        grow(static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(offsets, _MM_SHUFFLE(1, 1, 1, 1)))));
        grow(static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_unpackhi_epi32(offsets, offsets))));
    }
    // Bins [first, last) into these bins. Neighbouring primitives often share bins; alternating
    // between two sets of bins lets one primitive's update start before the previous one's store.
    void add(const PrimitiveRef* first, const PrimitiveRef* last, const BinMapping& mapping) {
        constexpr std::ptrdiff_t alternateFrom = 64;
        if (last - first < alternateFrom) {
            for (const PrimitiveRef* p = first; p != last; ++p) {
                add(*p, mapping);
            }
            return;
        }
        Bins other(mapping.bins());
        const PrimitiveRef* p = first;
        for (; p + 1 < last; p += 2) {
            add(p[0], mapping);
            other.add(p[1], mapping);
        }
        if (p != last) {
            add(*p, mapping);
        }
        merge(other, mapping.bins());
    }
    void merge(const Bins& other, int bins) {
        for (int b = 0; b < bins; ++b) {
            for (int axis = 0; axis < 3; ++axis) {
                lower[b][axis] = _mm_min_ps(lower[b][axis], other.lower[b][axis]);
                upper[b][axis] = _mm_max_ps(upper[b][axis], other.upper[b][axis]);
                const auto counts = reinterpret_cast<__m128i*>(count[b][axis]);
                _mm_store_si128(counts, _mm_add_epi32(_mm_load_si128(counts),
                                                      _mm_load_si128(reinterpret_cast<const __m128i*>(other.count[b][axis]))));
            }
        }
    }
};

// The boxes a sweep grows, one per axis (as the bins hold them: x, y, z in lanes 0-2; lane 3 is
// 0 or an infinity, never an index's bits, see Bins::add).
struct SweepBoxes {
    Box4 axis[3];

    void grow(const Bins& bins, int b) {
        for (int a = 0; a < 3; ++a) {
            axis[a].grow(bins.lower[b][a], bins.upper[b][a]);
        }
    }
    // Box4::surfaceArea (so AABB::surfaceArea) of each axis's box, in its lane, bit for bit: the
    // extents are taken per box, then transposed so that one lane holds one axis's box.
    __m128 surfaceAreas() const {
        const __m128 zero = _mm_setzero_ps();
        __m128 ex = _mm_max_ps(zero, _mm_sub_ps(axis[0].upper, axis[0].lower));
        __m128 ey = _mm_max_ps(zero, _mm_sub_ps(axis[1].upper, axis[1].lower));
        __m128 ez = _mm_max_ps(zero, _mm_sub_ps(axis[2].upper, axis[2].lower));
        __m128 ew = zero;
        _MM_TRANSPOSE4_PS(ex, ey, ez, ew);
        const __m128 sum = _mm_add_ps(_mm_add_ps(_mm_mul_ps(ex, ey), _mm_mul_ps(ey, ez)), _mm_mul_ps(ez, ex));
        return _mm_mul_ps(_mm_set1_ps(2.0f), sum);
    }
};

struct Split {
    int axis = -1;
    int bin = 0;  // primitives in bins [0, bin) go left
    float cost = std::numeric_limits<float>::infinity();
};

int binCountFor(std::uint32_t primitives) {
    return static_cast<int>(std::min<std::uint32_t>(maxBinCount, std::max<std::uint32_t>(2, primitives)));
}

// The cheapest split of the binned primitives (Wald 2007, sec. 3): a sweep from each side gives the
// cost of every bin boundary, traversalCost + intersectionCost * (left area * left count + right
// area * right count) / node area, on the three axes at once (one lane each, the same operations as
// one axis at a time); the first of equal costs wins (x before y before z, lower boundaries first).
Split cheapestSplit(const Bins& bins, const BinMapping& mapping, float nodeArea) {
    const int binCount = mapping.bins();
    alignas(16) float rightArea[maxBinCount][4];
    alignas(16) std::int32_t rightCount[maxBinCount][4];
    SweepBoxes sweep;
    __m128i count = _mm_setzero_si128();
    for (int b = binCount - 1; b > 0; --b) {
        sweep.grow(bins, b);
        count = _mm_add_epi32(count, bins.counts(b));
        _mm_store_ps(rightArea[b], sweep.surfaceAreas());
        _mm_store_si128(reinterpret_cast<__m128i*>(rightCount[b]), count);
    }
    // Integer counts: the left side of a boundary holds all the node's primitives but the right's.
    const __m128i total = _mm_add_epi32(count, bins.counts(0));
    sweep = SweepBoxes{};
    const __m128 traversal = _mm_set1_ps(traversalCost);
    const __m128 intersection = _mm_set1_ps(intersectionCost);
    const __m128 area = _mm_set1_ps(nodeArea);
    const __m128 infinity = _mm_set1_ps(std::numeric_limits<float>::infinity());
    // Per axis (lane), the least cost and the first boundary that has it: a boundary replaces the
    // axis's best only when it is strictly cheaper, so of equal costs the lower boundary stays, and a
    // NaN cost never replaces it.
    __m128 least = infinity;
    __m128i leastBin = _mm_setzero_si128();
    for (int b = 0; b < binCount - 1; ++b) {
        sweep.grow(bins, b);
        const __m128i right = _mm_load_si128(reinterpret_cast<const __m128i*>(rightCount[b + 1]));
        count = _mm_sub_epi32(total, right);
        const __m128 weighted = _mm_add_ps(_mm_mul_ps(sweep.surfaceAreas(), _mm_cvtepi32_ps(count)),
                                           _mm_mul_ps(_mm_load_ps(rightArea[b + 1]), _mm_cvtepi32_ps(right)));
        const __m128 splitCost = _mm_add_ps(traversal, _mm_div_ps(_mm_mul_ps(intersection, weighted), area));
        const __m128i zero = _mm_setzero_si128();
        const __m128 empty = _mm_castsi128_ps(_mm_or_si128(_mm_cmpeq_epi32(count, zero), _mm_cmpeq_epi32(right, zero)));
        // Putting bins [0, b + 1) left; +inf where a side is empty.
        const __m128 cost = _mm_or_ps(_mm_and_ps(empty, infinity), _mm_andnot_ps(empty, splitCost));
        const __m128 cheaper = _mm_cmplt_ps(cost, least);
        least = _mm_or_ps(_mm_and_ps(cheaper, cost), _mm_andnot_ps(cheaper, least));
        const __m128i cheaperBits = _mm_castps_si128(cheaper);
        leastBin = _mm_or_si128(_mm_and_si128(cheaperBits, _mm_set1_epi32(b + 1)), _mm_andnot_si128(cheaperBits, leastBin));
    }
    alignas(16) float leastCost[4];
    alignas(16) std::int32_t leastBoundary[4];
    _mm_store_ps(leastCost, least);
    _mm_store_si128(reinterpret_cast<__m128i*>(leastBoundary), leastBin);
    // Across the axes in order, strictly cheaper again: the first of equal costs in the order x, y, z,
    // lower boundaries first, as a scan of every axis's boundaries in that order finds it.
    Split best;
    for (int axis = 0; axis < 3; ++axis) {
        if (mapping.spreads(axis) && leastCost[axis] < best.cost) {
            best = {axis, leastBoundary[axis], leastCost[axis]};
        }
    }
    return best;
}

// Nodes of at most this many primitives that fit in a leaf try everySplitCostsAtLeastALeaf before
// they are binned.
constexpr std::uint32_t maxBoundedLeaf = 4;

// Whether every split of the node of primitives [first, first + count) (count <= maxBoundedLeaf) that
// the sweep could price costs at least a leaf, intersectionCost * count, so that the SAH makes it a
// leaf whatever the sweep finds. A side's box contains each of its primitives' boxes, and every
// operation of the surface area and of the split cost is monotone in its non-negative operands, so
// pricing each two-sided partition with the largest member area of each side in place of the
// side's area, by the sweep's operations in its order (traversalCost + intersectionCost * weighted /
// area), gives no more than the sweep's cost for that partition: if no partition's bound is below
// the leaf cost, neither is the sweep's best. A NaN bound (an overflowing box) proves nothing.
bool everySplitCostsAtLeastALeaf(const PrimitiveRef* first, std::uint32_t count, float nodeArea) {
    float areas[maxBoundedLeaf];
    for (std::uint32_t i = 0; i < count; ++i) {
        Box4 box;
        box.grow(first[i].lower, first[i].upper);
        areas[i] = box.surfaceArea();
    }
    const float leafCost = intersectionCost * static_cast<float>(count);
    // Primitive 0 on the left; the bits of `right` name the others on the right.
    for (std::uint32_t right = 1; right < (1u << (count - 1)); ++right) {
        float leftArea = areas[0];
        float rightArea = 0.0f;
        std::uint32_t rightCount = 0;
        for (std::uint32_t i = 1; i < count; ++i) {
            if ((right >> (i - 1) & 1u) != 0) {
                rightArea = std::max(rightArea, areas[i]);
                ++rightCount;
            } else {
                leftArea = std::max(leftArea, areas[i]);
            }
        }
        const float weighted = leftArea * static_cast<float>(count - rightCount) + rightArea * static_cast<float>(rightCount);
        const float bound = traversalCost + intersectionCost * weighted / nodeArea;
        if (!(bound >= leafCost)) {
            return false;
        }
    }
    return true;
}

// The serial partition of [first, last) by split bin `splitBin` on `axis`, exactly as the records
// were binned (BinMapping::binsBelow): a record that goes left stays at the front cursor, one that
// goes right is swapped with the record before the back cursor, which is examined next. Returns the
// first record of the right side and grows each side's boxes, so that the children need no pass of
// their own to find them. The boxes grow in locals and are written once at the end: grown in the
// caller's, which it hands to a task, the right side's two were loaded and stored once per record.
PrimitiveRef* partitionSerially(PrimitiveRef* first, PrimitiveRef* last, const BinMapping& mapping, int axis, int splitBin,
                                Box4& leftBox, Box4& rightBox, Box4& leftCentroids, Box4& rightCentroids) {
    Box4 left, right, leftCentres, rightCentres;
    PrimitiveRef* split = first;
    PrimitiveRef* back = last;
    const __m128 splitAt = _mm_set1_ps(static_cast<float>(splitBin));
    const int axisBit = 1 << axis;
    while (split < back) {
        const __m128 centroid = split->centroid();
        if ((mapping.binsBelow(centroid, splitAt) & axisBit) != 0) {
            left.grow(split->lower, split->upper);
            leftCentres.grow(centroid);
            ++split;
        } else {
            right.grow(split->lower, split->upper);
            rightCentres.grow(centroid);
            std::swap(*split, *--back);
        }
    }
    leftBox = left;
    rightBox = right;
    leftCentroids = leftCentres;
    rightCentroids = rightCentres;
    return split;
}

// A run of the node array in depth-first order, built by one task: inner nodes' child indices are
// local to the run. A right subtree built by a task of its own is a run of its own, inserted where
// the depth-first order puts it, right after its sibling's subtree; the runs are appended to the
// tree's array in that order when all are done. The runs follow from the primitive counts alone, so
// the array is the same for any thread count and any order in which the tasks ran.
//
// All runs live in one scratch array, allocated once per build (so that the allocator hands the
// same memory back on the next build instead of fresh pages): a run has a region of that array,
// fills it from the front and gives a spawned run its room from the back. A subtree of n
// primitives has at most 2 n - 2 nodes below its root, and a region of that size holds the run's own
// nodes and every region carved from it (by induction over the subtree), so front and back never
// meet.
struct NodeRun {
    NodeRun(AABBoxTree::Node* regionNodes, float* regionCosts, std::uint32_t regionSize)
        : nodes(regionNodes), costs(regionCosts), regionEnd(regionSize) {}

    // Appends two nodes (a pair of children); returns the index of the first.
    std::uint32_t appendPair() {
        const std::uint32_t pair = size;
        size += 2;
        return pair;
    }
    // Room for the nodes below the root of a subtree of `primitives` primitives, from the back.
    std::unique_ptr<NodeRun> carve(std::uint32_t primitives) {
        const std::uint32_t room = 2 * primitives - 2;
        regionEnd -= room;
        return std::make_unique<NodeRun>(nodes + regionEnd, costs != nullptr ? costs + regionEnd : nullptr, room);
    }

    AABBoxTree::Node* nodes;
    float* costs;  // by node, when the caller asked for predicted costs; null otherwise
    std::uint32_t size = 0;
    std::uint32_t regionEnd;
    struct Insert {
        std::uint32_t ownNodesBefore;  // nodes of this run that precede the inserted run
        std::uint32_t parent;          // this run's node whose children the inserted run begins with
        std::uint32_t totalNodes;      // the inserted run's, its own inserts included (set by countNodes)
        std::unique_ptr<NodeRun> run;
    };
    std::vector<Insert> inserts;  // in depth-first order

    // Sets every insert's totalNodes, once every task is done; returns this run's.
    std::uint32_t countNodes() {
        std::uint32_t total = size;
        for (Insert& insert : inserts) {
            insert.totalNodes = insert.run->countNodes();
            total += insert.totalNodes;
        }
        return total;
    }
};

struct BuiltNode {
    AABBoxTree::Node node;
    float predictedCost;
};

// What the partitions in chunks need besides the records, by primitive position: each record's side,
// the positions of the misplaced records, and the right part as it is assembled.
struct PartitionScratch {
    ScratchArray<std::uint8_t> goesRight;
    ScratchArray<std::uint32_t> positions;
    ScratchArray<PrimitiveRef> rightPart;
};

class TreeBuild {
public:
    TreeBuild(PrimitiveRef* refs, std::vector<std::uint32_t>& order, std::uint32_t primitives, std::uint32_t leafCap,
              std::uint32_t wideLeafSize, AABBoxTree::Builder kind)
        : refs_(refs), order_(order), primitives_(primitives), leafCap_(leafCap), wideLeafSize_(wideLeafSize),
          kind_(kind) {}

    // Makes the scratch of the partitions in chunks, for a build of `count` primitives on `threads`.
    void preparePartitions(std::uint32_t count, int threads) {
        if (threads > 1 && count > parallelPartitionSize) {
            scratch_.goesRight = scratchArray<std::uint8_t>(count);
            scratch_.positions = scratchArray<std::uint32_t>(count);
            scratch_.rightPart = scratchArray<PrimitiveRef>(count);
        }
    }

    // Builds the subtree of primitives [begin, end) with bounds `box` and centroid bounds
    // `centroids`; its descendants are appended to `out`, the node itself is returned. `threads`
    // is the node's share of the team (the root has all; each child half its parent's): a node with
    // more than one is partitioned in chunks. The share decides only how the work is split, never
    // its result.
    BuiltNode buildNode(NodeRun& out, std::uint32_t begin, std::uint32_t end, const Box4& box, const Box4& centroids,
                        int threads) {
        const AABB bounds = box.aabb();
        BuiltNode built{{bounds.min, begin, bounds.max, 0}, std::numeric_limits<float>::quiet_NaN()};
        const std::uint32_t count = end - begin;
        // A node below the root (it has fewer primitives than the root) that the collapse makes one
        // wide leaf: nothing below it would be read but its primitives' order (AABBoxTree::build).
        if (count == 1 || (count <= wideLeafSize_ && count < primitives_)) {
            return leaf(built, begin, end);
        }
        // Every split costs at least traversalCost (the sweep adds a non-negative term, or NaN, to
        // it), so a node that fits in a leaf costing no more than that becomes a leaf whatever its
        // sweep would find: the SAH test below, !(best.cost < intersectionCost * count), holds for
        // it. With the costs as they are that is every node of two primitives (a third of
        // icosphere7's nodes), which is then neither binned nor swept.
        if (kind_ == AABBoxTree::Builder::sah && count <= leafCap_ &&
            intersectionCost * static_cast<float>(count) <= traversalCost) {
            return leaf(built, begin, end);
        }
        PrimitiveRef* const first = refs_ + begin;
        PrimitiveRef* const last = refs_ + end;
        int axis = -1;
        int splitBin = 0;
        // Two bins for the midpoint builder split exactly at the middle of the centroid bounds.
        const BinMapping mapping(centroids, kind_ == AABBoxTree::Builder::midpoint ? 2 : binCountFor(count));
        if (kind_ == AABBoxTree::Builder::midpoint) {
            if (count <= leafCap_) {
                return leaf(built, begin, end);
            }
            axis = centroids.aabb().longestAxis();
            splitBin = 1;
        } else {
            const float area = box.surfaceArea();
            if (count <= leafCap_ && count <= maxBoundedLeaf && area > 0.0f && everySplitCostsAtLeastALeaf(first, count, area)) {
                return leaf(built, begin, end);
            }
            Split best;
            if (area > 0.0f) {
                best = cheapestSplit(binned(first, last, mapping), mapping, area);
            }
            if (count <= leafCap_ && !(best.cost < intersectionCost * static_cast<float>(count))) {
                return leaf(built, begin, end);
            }
            axis = best.axis;
            splitBin = best.bin;
            if (axis >= 0) {
                built.predictedCost = best.cost;
            }
        }

        // Partition by bin, exactly as the primitives were binned, growing each side's boxes on the
        // way so that the children need no pass of their own to find them.
        Box4 leftBox, rightBox, leftCentroids, rightCentroids;
        PrimitiveRef* split = first;
        if (axis >= 0 && mapping.spreads(axis) && count > parallelPartitionSize && threads > 1) {
            const SideBoxes sides = partitionInParallel(begin, end, mapping, axis, splitBin);
            split = refs_ + sides.split;
            leftBox = sides.left;
            rightBox = sides.right;
            leftCentroids = sides.leftCentroids;
            rightCentroids = sides.rightCentroids;
        } else if (axis >= 0 && mapping.spreads(axis)) {
            split = partitionSerially(first, last, mapping, axis, splitBin, leftBox, rightBox, leftCentroids, rightCentroids);
        }
        // Every centroid on one side (they coincide, or a flat box left no plane): halve by count so
        // that leaves still respect the cap.
        if (split == first || split == last) {
            split = first + count / 2;
            leftBox = rightBox = leftCentroids = rightCentroids = Box4{};
            for (PrimitiveRef* p = first; p != last; ++p) {
                (p < split ? leftBox : rightBox).grow(p->lower, p->upper);
                (p < split ? leftCentroids : rightCentroids).grow(p->centroid());
            }
        }
        const auto mid = static_cast<std::uint32_t>(split - refs_);
        const std::uint32_t pair = out.appendPair();
        built.node.firstChildOrPrimitive = pair;
        const auto place = [&out, pair](int child, const BuiltNode& node) {
            out.nodes[pair + child] = node.node;
            if (out.costs != nullptr) {
                out.costs[pair + child] = node.predictedCost;
            }
        };
        if (count > parallelSubtreeSize) {
            // The right subtree is a task that writes its node into its slot of this run; nobody
            // waits for it but the task group of the whole build, so that a thread never idles
            // waiting for one subtree while others are queued.
            std::unique_ptr<NodeRun> rightRun = out.carve(end - mid);
            NodeRun* const run = rightRun.get();
            AABBoxTree::Node* const slot = out.nodes + pair + 1;
            float* const costSlot = out.costs != nullptr ? out.costs + pair + 1 : nullptr;
            const int rightThreads = std::max(1, threads / 2);
#pragma omp task firstprivate(mid, end, rightBox, rightCentroids, run, slot, costSlot, rightThreads)
            {
                const BuiltNode right = buildNode(*run, mid, end, rightBox, rightCentroids, rightThreads);
                *slot = right.node;
                if (costSlot != nullptr) {
                    *costSlot = right.predictedCost;
                }
            }
            place(0, buildNode(out, begin, mid, leftBox, leftCentroids, std::max(1, threads - threads / 2)));
            out.inserts.push_back({out.size, pair + 1, 0, std::move(rightRun)});
        } else {
            place(0, buildNode(out, begin, mid, leftBox, leftCentroids, 1));
            place(1, buildNode(out, mid, end, rightBox, rightCentroids, 1));
        }
        return built;
    }

private:
    struct SideBoxes {
        std::uint32_t split;  // the first primitive of the right side
        Box4 left, right, leftCentroids, rightCentroids;
    };

    // The serial partition's loop below, as tasks over chunks, with the same result record for
    // record. That loop examines the records as a stream: after a left record the next from the
    // front, after a right one the next from the back; left records fill the node from the front
    // and right ones from the back, each in the order examined. Say nLeft records go left, the
    // front part [begin, begin + nLeft) holds m right records (at p_1 < ... < p_m) and the back part
    // as many left ones (at q_1 > ... > q_m; q_0 = end). Following the stream, the loop leaves every
    // left record of the front part in place, puts the k-th left record of the back part at p_k,
    // moves every right record at x > begin + nLeft of the back part to x - 1, the k-th right record
    // of the front part to q_(k-1) - 1 and, when it goes right, the record at begin + nLeft to
    // q_m - 1 (it is the one the front cursor meets after the last left record). Each record's
    // place follows from counts per chunk, so the chunks are moved independently.
    SideBoxes partitionInParallel(std::uint32_t begin, std::uint32_t end, const BinMapping& mapping, int axis,
                                  int splitBin) {
        const std::uint32_t chunks = (end - begin + parallelBinningChunk - 1) / parallelBinningChunk;
        const auto chunkBegin = [&](std::uint32_t chunk) { return begin + chunk * parallelBinningChunk; };
        const auto chunkEnd = [&](std::uint32_t chunk) { return std::min(end, begin + (chunk + 1) * parallelBinningChunk); };
        std::uint8_t* const goesRight = scratch_.goesRight.get();
        // Each chunk's sides: which record goes where, the left count and the side boxes.
        std::vector<SideBoxes> parts(chunks);
#pragma omp taskgroup
        for (std::uint32_t chunk = 0; chunk < chunks; ++chunk) {
#pragma omp task default(shared) firstprivate(chunk)
            {
                SideBoxes& part = parts[chunk];
                std::uint32_t left = 0;
                const __m128 splitAt = _mm_set1_ps(static_cast<float>(splitBin));
                const int axisBit = 1 << axis;
                for (std::uint32_t x = chunkBegin(chunk); x < chunkEnd(chunk); ++x) {
                    const PrimitiveRef& p = refs_[x];
                    const __m128 centroid = p.centroid();
                    const bool right = (mapping.binsBelow(centroid, splitAt) & axisBit) == 0;
                    goesRight[x] = right ? 1 : 0;
                    (right ? part.right : part.left).grow(p.lower, p.upper);
                    (right ? part.rightCentroids : part.leftCentroids).grow(centroid);
                    left += right ? 0 : 1;
                }
                part.split = left;
            }
        }
        SideBoxes sides{begin, {}, {}, {}, {}};
        for (const SideBoxes& part : parts) {
            sides.split += part.split;
            sides.left.grow(part.left);
            sides.right.grow(part.right);
            sides.leftCentroids.grow(part.leftCentroids);
            sides.rightCentroids.grow(part.rightCentroids);
        }
        const std::uint32_t split = sides.split;
        // Per chunk, the right records of the front part before it (all chunks before the one that
        // holds `split` lie in the front part) and the left records after it (all chunks after that
        // one lie in the back part).
        std::vector<std::uint32_t> rightBefore(chunks, 0);
        std::vector<std::uint32_t> leftAfter(chunks, 0);
        for (std::uint32_t chunk = 1; chunk < chunks; ++chunk) {
            const std::uint32_t size = chunkEnd(chunk - 1) - chunkBegin(chunk - 1);
            rightBefore[chunk] = rightBefore[chunk - 1] + size - parts[chunk - 1].split;
        }
        for (std::uint32_t chunk = chunks - 1; chunk-- > 0;) {
            leftAfter[chunk] = leftAfter[chunk + 1] + parts[chunk + 1].split;
        }
        // front[k] = p_(k+1) and back[k] = q_(k+1), stored in the node's range of one array: m is no
        // more than the front part's size or the back part's.
        std::uint32_t* const front = scratch_.positions.get() + begin;
        std::uint32_t* const back = scratch_.positions.get() + split;
        std::vector<std::uint32_t> misplaced(chunks, 0);
#pragma omp taskgroup
        for (std::uint32_t chunk = 0; chunk < chunks; ++chunk) {
#pragma omp task default(shared) firstprivate(chunk)
            {
                std::uint32_t rightRank = rightBefore[chunk];
                std::uint32_t leftSeen = 0;
                std::uint32_t found = 0;
                for (std::uint32_t x = chunkBegin(chunk); x < chunkEnd(chunk); ++x) {
                    if (goesRight[x] != 0) {
                        if (x < split) {
                            front[rightRank++] = x;
                            ++found;
                        }
                    } else {
                        ++leftSeen;
                        if (x >= split) {
                            back[leftAfter[chunk] + parts[chunk].split - leftSeen] = x;
                        }
                    }
                }
                misplaced[chunk] = found;
            }
        }
        std::uint32_t m = 0;
        for (const std::uint32_t found : misplaced) {
            m += found;
        }
        // The right part is assembled in a scratch copy, since its records move by one place and
        // chunks would overwrite records their neighbours have yet to read.
        PrimitiveRef* const rightPart = scratch_.rightPart.get();
        const std::uint32_t backChunks = (end - split + parallelBinningChunk - 1) / parallelBinningChunk;
        const std::uint32_t pairChunks = (m + parallelBinningChunk - 1) / parallelBinningChunk;
#pragma omp taskgroup
        {
            for (std::uint32_t chunk = 0; chunk < pairChunks; ++chunk) {
#pragma omp task default(shared) firstprivate(chunk)
                {
                    const std::uint32_t to = std::min(m, (chunk + 1) * parallelBinningChunk);
                    for (std::uint32_t k = chunk * parallelBinningChunk; k < to; ++k) {
                        rightPart[(k == 0 ? end : back[k - 1]) - 1] = refs_[front[k]];
                        refs_[front[k]] = refs_[back[k]];
                    }
                }
            }
            for (std::uint32_t chunk = 0; chunk < backChunks; ++chunk) {
#pragma omp task default(shared) firstprivate(chunk)
                {
                    const std::uint32_t from = split + chunk * parallelBinningChunk;
                    const std::uint32_t to = std::min(end, from + parallelBinningChunk);
                    for (std::uint32_t x = from; x < to; ++x) {
                        if (goesRight[x] != 0) {
                            rightPart[x == split ? (m == 0 ? end : back[m - 1]) - 1 : x - 1] = refs_[x];
                        }
                    }
                }
            }
        }
#pragma omp taskgroup
        for (std::uint32_t chunk = 0; chunk < backChunks; ++chunk) {
#pragma omp task default(shared) firstprivate(chunk)
            {
                const std::uint32_t from = split + chunk * parallelBinningChunk;
                const std::uint32_t to = std::min(end, from + parallelBinningChunk);
                std::memcpy(static_cast<void*>(refs_ + from), rightPart + from, (to - from) * sizeof(PrimitiveRef));
            }
        }
        return sides;
    }

    // The bins of primitives [first, last): in chunks, as tasks, for the nodes at the top.
    Bins binned(const PrimitiveRef* first, const PrimitiveRef* last, const BinMapping& mapping) const {
        Bins bins(mapping.bins());
        const auto count = static_cast<std::uint32_t>(last - first);
        if (count <= 4 * parallelBinningChunk) {
            bins.add(first, last, mapping);
            return bins;
        }
        const std::uint32_t chunks = (count + parallelBinningChunk - 1) / parallelBinningChunk;
        std::vector<Bins> parts(chunks, Bins(mapping.bins()));
        // A task group, not a taskwait: a taskwait would also wait for the subtree tasks this task
        // spawned before (a sibling's whole subtree), leaving this thread idle meanwhile.
#pragma omp taskgroup
        {
        for (std::uint32_t chunk = 0; chunk < chunks; ++chunk) {
            const PrimitiveRef* from = first + static_cast<std::size_t>(chunk) * parallelBinningChunk;
            const PrimitiveRef* to = chunk + 1 == chunks ? last : from + parallelBinningChunk;
#pragma omp task default(shared) firstprivate(chunk, from, to)
            parts[chunk].add(from, to, mapping);
        }
        }
        for (const Bins& part : parts) {
            bins.merge(part, mapping.bins());
        }
        return bins;
    }

    // A leaf of primitives [begin, end): their input indices go to the primitive order.
    BuiltNode leaf(BuiltNode built, std::uint32_t begin, std::uint32_t end) {
        built.node.primitiveCount = end - begin;
        for (std::uint32_t i = begin; i < end; ++i) {
            order_[i] = refs_[i].index();
        }
        return built;
    }

    PrimitiveRef* refs_;
    PartitionScratch scratch_;
    std::vector<std::uint32_t>& order_;
    std::uint32_t primitives_;  // the root's
    std::uint32_t leafCap_;
    std::uint32_t wideLeafSize_;  // 0: none
    AABBoxTree::Builder kind_;
};

// Appends `run`, with the runs inserted into it in their places, to `nodes` (and its predicted costs
// to `costs` when given), turning run-local child indices into array indices; `nodes` holds `base`
// nodes before. The nodes arrive in array order, so the array is written once, front to back.
void appendRun(const NodeRun& run, AABBoxTree::NodeArray& nodes, std::vector<float>* costs) {
    const auto base = static_cast<std::uint32_t>(nodes.size());
    // The array index of the run's own node i: base + i + the nodes of the runs inserted before it.
    const auto indexOf = [&](std::uint32_t i) {
        std::uint32_t index = base + i;
        for (const NodeRun::Insert& insert : run.inserts) {
            if (insert.ownNodesBefore > i) {
                break;
            }
            index += insert.totalNodes;
        }
        return index;
    };
    std::size_t nextInsert = 0;
    for (std::uint32_t i = 0; i <= run.size; ++i) {
        for (; nextInsert < run.inserts.size() && run.inserts[nextInsert].ownNodesBefore == i; ++nextInsert) {
            appendRun(*run.inserts[nextInsert].run, nodes, costs);
        }
        if (i == run.size) {
            break;
        }
        AABBoxTree::Node node = run.nodes[i];
        if (!node.isLeaf()) {
            node.firstChildOrPrimitive = indexOf(node.firstChildOrPrimitive);
        }
        nodes.push_back(node);
        if (costs != nullptr) {
            costs->push_back(run.costs[i]);
        }
    }
    // The children of an inserted run's parent are the run's first nodes (an empty run's parent is a
    // leaf).
    std::uint32_t inserted = 0;
    for (const NodeRun::Insert& insert : run.inserts) {
        if (insert.run->size != 0) {
            nodes[indexOf(insert.parent)].firstChildOrPrimitive = base + insert.ownNodesBefore + inserted;
        }
        inserted += insert.totalNodes;
    }
}

}  // namespace

void AABBoxTree::build(const std::vector<AABB>& primitiveBounds, int maxLeafSize, Builder builder,
                       std::vector<float>* predictedSplitCosts, std::uint32_t wideLeafSize) {
    nodes_.clear();
    primitiveOrder_.clear();
    wideLeafSize_ = wideLeafSize;
    if (predictedSplitCosts != nullptr) {
        predictedSplitCosts->clear();
    }
    if (primitiveBounds.empty()) {
        return;
    }
    const auto count = static_cast<std::uint32_t>(primitiveBounds.size());
    const bool parallel = count > parallelSubtreeSize;
    // Left uninitialized (PrimitiveRef is trivial): the threads write their chunks, and so fault in
    // their pages, in parallel.
    const ScratchArray<PrimitiveRef> refs = scratchArray<PrimitiveRef>(count);
    // Written once per build, by the leaves; advised before it is touched, as the scratch is.
    reserveOnHugePages(primitiveOrder_, count);
    primitiveOrder_.resize(count);
    TreeBuild work(refs.get(), primitiveOrder_, count, static_cast<std::uint32_t>(std::max(1, maxLeafSize)), wideLeafSize,
                   builder);
    // The root, the padding after it, and at most 2 n - 2 nodes below the root. Left uninitialized
    // (a Node is trivial): only the nodes built are written.
    const std::size_t scratchSize = 2 * static_cast<std::size_t>(count);
    const ScratchArray<Node> scratchNodes = scratchArray<Node>(scratchSize);
    const ScratchArray<float> scratchCosts = predictedSplitCosts != nullptr ? scratchArray<float>(scratchSize) : nullptr;
    NodeRun run(scratchNodes.get(), scratchCosts.get(), static_cast<std::uint32_t>(scratchSize));
    run.appendPair();
    if (predictedSplitCosts != nullptr) {
        run.costs[paddingNode] = std::numeric_limits<float>::quiet_NaN();
    }
    // The primitives' records, and the bounds of their boxes and of their centroids, in chunks.
    const auto chunks = static_cast<std::int64_t>((count + parallelBinningChunk - 1) / parallelBinningChunk);
    std::vector<Box4> chunkBoxes(static_cast<std::size_t>(chunks));
    std::vector<Box4> chunkCentroids(static_cast<std::size_t>(chunks));
#pragma omp parallel if (parallel)
    {
#pragma omp for schedule(static)
        for (std::int64_t chunk = 0; chunk < chunks; ++chunk) {
            const auto from = static_cast<std::uint32_t>(chunk) * parallelBinningChunk;
            const std::uint32_t to = std::min(count, from + parallelBinningChunk);
            Box4 box;
            Box4 centroids;
            for (std::uint32_t i = from; i < to; ++i) {
                const AABB& bounds = primitiveBounds[i];
                alignas(16) float lower[4] = {bounds.min.x, bounds.min.y, bounds.min.z, 0.0f};
                std::memcpy(&lower[3], &i, sizeof i);
                PrimitiveRef& ref = refs[i];
                ref.lower = _mm_load_ps(lower);
                ref.upper = _mm_setr_ps(bounds.max.x, bounds.max.y, bounds.max.z, 0.0f);
                box.grow(ref.lower, ref.upper);
                centroids.grow(ref.centroid());
            }
            chunkBoxes[static_cast<std::size_t>(chunk)] = box;
            chunkCentroids[static_cast<std::size_t>(chunk)] = centroids;
        }
#pragma omp single
        {
            Box4 box;
            Box4 centroids;
            for (std::size_t chunk = 0; chunk < chunkBoxes.size(); ++chunk) {
                box.grow(chunkBoxes[chunk]);
                centroids.grow(chunkCentroids[chunk]);
            }
            const int threads = omp_get_num_threads();
            work.preparePartitions(count, threads);
            BuiltNode root;
#pragma omp taskgroup
            root = work.buildNode(run, 0, count, box, centroids, threads);
            run.nodes[0] = root.node;
            run.nodes[paddingNode] = Node{root.node.boundsMin, 0, root.node.boundsMax, 0};
            if (predictedSplitCosts != nullptr) {
                run.costs[0] = root.predictedCost;
            }
            reserveOnHugePages(nodes_, run.countNodes());
            if (predictedSplitCosts != nullptr) {
                predictedSplitCosts->reserve(nodes_.capacity());
            }
            appendRun(run, nodes_, predictedSplitCosts);
        }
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
