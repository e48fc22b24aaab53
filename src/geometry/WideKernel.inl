// The ray kernel, written once over a SIMD lane type and included once per instruction set
// (src/geometry/WideKernelSse2.cpp, WideKernelAvx2.cpp, WideKernelAvx512.cpp), each time inside a namespace of
// its own and, for AVX2 and AVX-512, under that instruction set's target attribute, so that the copies never share a symbol.
// The including file defines `Lanes`: the lane count `width` and the operations on a register `F`
// of that many floats (load, loadu (unaligned), store, set1, zero, add, sub, mul, div, min, max, and_, or_, andnot,
// lt, le, gt, ge, eq, mask, signBits), each one IEEE instruction (or a bit operation), so that every lane computes exactly what
// the scalar code computes. It also defines `PacketLanes`, the registers the packet walk tests rays
// in (below, "Packets"): Lanes itself on SSE2 and AVX2, 16 lanes of 512 bits on AVX-512.

constexpr int W = Lanes::width;
using F = Lanes::F;
using Node = typename WideTree<W>::Node;
using Block = TriangleBlock<W>;

// W triangles' corners as the block test reads them: row r (corner r / 3, axis r % 3) starts at
// first + r * stride, lane l of a row at first[r * stride + l] (a TriangleBlock: stride W; a leaf
// of BlockedTriangles: its length).
struct Rows {
    const float* first;
    std::uint32_t stride;

    const float* row(int c, int axis) const { return first + static_cast<std::size_t>(3 * c + axis) * stride; }
    glm::vec3 point(int c, int lane) const { return {row(c, 0)[lane], row(c, 1)[lane], row(c, 2)[lane]}; }
};

// The ray as the W-lane box test wants it: origin and 1 / direction broadcast, and per axis the
// float offsets in a Node of the plane row the ray enters by and the one it leaves by (lower or
// upper, by the sign of 1 / direction, -0 counting as negative; Williams et al. 2005).
struct BoxRay {
    F origin[3];
    F inverse[3];
    std::uint32_t nearRow[3];
    std::uint32_t farRow[3];

    explicit BoxRay(const Ray& ray) : BoxRay(ray.origin, 1.0f / ray.direction) {}
    // `inverse` is 1 / the ray's direction, per component (a packet's rays have it already).
    BoxRay(const glm::vec3& rayOrigin, const glm::vec3& inverseDirection) {
        for (int axis = 0; axis < 3; ++axis) {
            origin[axis] = Lanes::set1(rayOrigin[axis]);
            inverse[axis] = Lanes::set1(inverseDirection[axis]);
            const auto lowerRow = static_cast<std::uint32_t>(offsetof(Node, lower) / 4 + W * axis);
            const auto upperRow = static_cast<std::uint32_t>(offsetof(Node, upper) / 4 + W * axis);
            const bool negative = std::signbit(inverseDirection[axis]);
            nearRow[axis] = negative ? upperRow : lowerRow;
            farRow[axis] = negative ? lowerRow : upperRow;
        }
    }
};

using kernel::pruneEnlargement;  // WideKernel.hpp: why boxes are pruned only beyond tMax times it

// detail::hitNode in each of the W lanes: the same IEEE operations in the same order, so each
// child is entered exactly when AABBoxTree's test enters it. max(a, b) is `a > b ? a : b` and
// min(a, b) is `a < b ? a : b`, returning b when either is NaN (maxps/minps and their AVX forms):
// with the running interval as b (from 0 and tMax), a NaN distance (a ray in a slab plane along an
// axis it does not move on) leaves the interval unchanged, as hitNode's selects do. The exit
// distances are enlarged by 1 + 2 gamma(3) (pbrt-v4, sec. 6.8.2), so the test is conservative in
// every lane. `exitLimit` is tMax * pruneEnlargement in every lane, which the walk keeps between
// its leaves. Returns the mask of children entered (bit i for child i) and their entry distances.
inline int hitChildren(const Node& node, const BoxRay& ray, F exitLimit, F& tEnter) {
    const float* const rows = reinterpret_cast<const float*>(&node);
    F enter = Lanes::zero();
    F exit = exitLimit;
    const F enlargement = Lanes::set1(AABB::exitEnlargement);
    for (int axis = 0; axis < 3; ++axis) {
        const F near = Lanes::mul(Lanes::sub(Lanes::load(rows + ray.nearRow[axis]), ray.origin[axis]), ray.inverse[axis]);
        const F far = Lanes::mul(
            Lanes::mul(Lanes::sub(Lanes::load(rows + ray.farRow[axis]), ray.origin[axis]), ray.inverse[axis]),
            enlargement);
        enter = Lanes::max(near, enter);
        exit = Lanes::min(far, exit);
    }
    tEnter = enter;
    return Lanes::mask(Lanes::le(enter, exit));
}

// WatertightRay::intersect's double-precision fallback, in the lanes of `zeroLanes` of registers of
// the lane type L (Lanes for one ray against a block, PacketLanes for one triangle against rays).
template <class L>
void recomputeInDouble(int zeroLanes, typename L::F ax, typename L::F ay, typename L::F bx, typename L::F by,
                       typename L::F cx, typename L::F cy, typename L::F& u, typename L::F& v, typename L::F& w) {
    constexpr int width = L::width;
    alignas(64) float a[2][width], b[2][width], c[2][width], uu[width], vv[width], ww[width];
    L::store(a[0], ax);
    L::store(a[1], ay);
    L::store(b[0], bx);
    L::store(b[1], by);
    L::store(c[0], cx);
    L::store(c[1], cy);
    L::store(uu, u);
    L::store(vv, v);
    L::store(ww, w);
    for (int lane = 0; lane < width; ++lane) {
        if ((zeroLanes & (1 << lane)) == 0) {
            continue;
        }
        const double x0 = a[0][lane], y0 = a[1][lane], x1 = b[0][lane], y1 = b[1][lane], x2 = c[0][lane],
                     y2 = c[1][lane];
        uu[lane] = static_cast<float>(x2 * y1 - y2 * x1);
        vv[lane] = static_cast<float>(x0 * y2 - y0 * x2);
        ww[lane] = static_cast<float>(x1 * y0 - y1 * x0);
    }
    u = L::load(uu);
    v = L::load(vv);
    w = L::load(ww);
}

// WatertightRay::intersect (Woop, Benthin, Wald 2013, "Watertight Ray/Triangle Intersection",
// JCGT 2(1)) on the W lanes of a block at once: the same IEEE operations in the same order as the
// scalar test, lane by lane, so every lane decides hit or miss and gives t, b1, b2 with the scalar
// test's bits. A lane where an edge function is exactly zero recomputes its three in double
// precision, as the scalar test does (the paper's fallback), so the test stays watertight.
class WatertightLanes {
public:
    WatertightLanes() = default;  // to be assigned before use (a packet's array of them)
    explicit WatertightLanes(const WatertightRay& ray)
        : WatertightLanes(ray.kx(), ray.ky(), ray.kz(), ray.shearX(), ray.shearY(), ray.shearZ(), ray.originX(),
                          ray.originY(), ray.originZ()) {}
    // A WatertightRay's frame given by its values (a packet keeps its rays' frames in arrays).
    WatertightLanes(int kx, int ky, int kz, float shearX, float shearY, float shearZ, float originX, float originY,
                    float originZ)
        : kx_(kx), ky_(ky), kz_(kz), shearX_(Lanes::set1(shearX)), shearY_(Lanes::set1(shearY)),
          shearZ_(Lanes::set1(shearZ)), originX_(Lanes::set1(originX)), originY_(Lanes::set1(originY)),
          originZ_(Lanes::set1(originZ)) {}

    // The nearest hit with 0 < t < tMax among the lanes of `lanes` (bit l for lane l): its lane (the
    // first of equal t), with t, b1, b2; or -1.
    int closest(const Rows& block, int lanes, float tMax, float& t, float& b1, float& b2, bool cull) const {
        Result result;
        int candidates = test(block, lanes, tMax, cull, result);
        if (candidates == 0) {
            return -1;
        }
        alignas(32) float ts[W];
        Lanes::store(ts, result.t);
        int best = __builtin_ctz(static_cast<unsigned>(candidates));
        candidates &= candidates - 1;
        while (candidates != 0) {
            const int lane = __builtin_ctz(static_cast<unsigned>(candidates));
            candidates &= candidates - 1;
            if (ts[lane] < ts[best]) {
                best = lane;
            }
        }
        alignas(32) float inverse[W];
        alignas(32) float v[W];
        alignas(32) float w[W];
        Lanes::store(inverse, result.inverse);
        Lanes::store(v, result.v);
        Lanes::store(w, result.w);
        t = ts[best];
        b1 = v[best] * inverse[best];
        b2 = w[best] * inverse[best];
        return best;
    }

    bool any(const Rows& block, int lanes, float tMax, bool cull) const {
        Result result;
        return test(block, lanes, tMax, cull, result) != 0;
    }

private:
    struct Result {
        F t, inverse, v, w;
    };

    // The lanes of the mask `lanes` that hit, as a bit mask, with their t, 1 / determinant and edge
    // functions v, w.
    int test(const Rows& block, int lanes, float tMax, bool cull, Result& out) const {
        // Rows::row(c, axis) for the permuted axes: corner 0's rows, and each next corner's three
        // rows further (the same addresses, with three multiplications instead of nine).
        const std::size_t stride = block.stride;
        const std::size_t cornerStep = 3 * stride;
        const float* const rowX = block.first + static_cast<std::size_t>(kx_) * stride;
        const float* const rowY = block.first + static_cast<std::size_t>(ky_) * stride;
        const float* const rowZ = block.first + static_cast<std::size_t>(kz_) * stride;
        const F az = Lanes::sub(Lanes::loadu(rowZ), originZ_);
        const F bz = Lanes::sub(Lanes::loadu(rowZ + cornerStep), originZ_);
        const F cz = Lanes::sub(Lanes::loadu(rowZ + 2 * cornerStep), originZ_);
        const F ax = Lanes::sub(Lanes::sub(Lanes::loadu(rowX), originX_), Lanes::mul(shearX_, az));
        const F ay = Lanes::sub(Lanes::sub(Lanes::loadu(rowY), originY_), Lanes::mul(shearY_, az));
        const F bx = Lanes::sub(Lanes::sub(Lanes::loadu(rowX + cornerStep), originX_), Lanes::mul(shearX_, bz));
        const F by = Lanes::sub(Lanes::sub(Lanes::loadu(rowY + cornerStep), originY_), Lanes::mul(shearY_, bz));
        const F cx = Lanes::sub(Lanes::sub(Lanes::loadu(rowX + 2 * cornerStep), originX_), Lanes::mul(shearX_, cz));
        const F cy = Lanes::sub(Lanes::sub(Lanes::loadu(rowY + 2 * cornerStep), originY_), Lanes::mul(shearY_, cz));
        F u = Lanes::sub(Lanes::mul(cx, by), Lanes::mul(cy, bx));
        F v = Lanes::sub(Lanes::mul(ax, cy), Lanes::mul(ay, cx));
        F w = Lanes::sub(Lanes::mul(bx, ay), Lanes::mul(by, ax));
        const int laneMask = lanes;
        const F zero = Lanes::zero();
        const int zeroLanes =
            Lanes::mask(Lanes::or_(Lanes::or_(Lanes::eq(u, zero), Lanes::eq(v, zero)), Lanes::eq(w, zero))) & laneMask;
        if (zeroLanes != 0) {
            recomputeInDouble<Lanes>(zeroLanes, ax, ay, bx, by, cx, cy, u, v, w);
        }
        const F negative = Lanes::or_(Lanes::or_(Lanes::lt(u, zero), Lanes::lt(v, zero)), Lanes::lt(w, zero));
        const F positive = Lanes::or_(Lanes::or_(Lanes::gt(u, zero), Lanes::gt(v, zero)), Lanes::gt(w, zero));
        F reject = cull ? negative : Lanes::and_(negative, positive);
        // Most lanes of most blocks miss here, outside an edge: where every lane does, the rest of
        // the test (which can only reject more) is skipped.
        if ((~Lanes::mask(reject) & laneMask) == 0) {
            return 0;
        }
        const F determinant = Lanes::add(Lanes::add(u, v), w);
        reject = Lanes::or_(reject, Lanes::eq(determinant, zero));
        // t * determinant; behind the origin where the signs differ, and t < tMax decided on t
        // itself, as in the scalar test.
        const F scaledT = Lanes::mul(
            shearZ_, Lanes::add(Lanes::add(Lanes::mul(u, az), Lanes::mul(v, bz)), Lanes::mul(w, cz)));
        const F negativeDeterminant = Lanes::lt(determinant, zero);
        reject = Lanes::or_(reject, Lanes::or_(Lanes::and_(negativeDeterminant, Lanes::ge(scaledT, zero)),
                                               Lanes::andnot(negativeDeterminant, Lanes::le(scaledT, zero))));
        int hits = ~Lanes::mask(reject) & laneMask;
        if (hits == 0) {
            return 0;
        }
        out.inverse = Lanes::div(Lanes::set1(1.0f), determinant);
        out.t = Lanes::mul(scaledT, out.inverse);
        hits &= Lanes::mask(Lanes::and_(Lanes::gt(out.t, zero), Lanes::lt(out.t, Lanes::set1(tMax))));
        out.v = v;
        out.w = w;
        return hits;
    }

    int kx_ = 0, ky_ = 1, kz_ = 2;
    F shearX_, shearY_, shearZ_;
    F originX_, originY_, originZ_;
};

// WatertightLanes for one ray, made when the walk reaches its first leaf: a ray that enters no
// leaf (most misses of a small scene, or of a scene's objects whose boxes a ray only grazes) never
// pays for the frame's divisions and broadcasts. The same test, so the same bits. For closest hits
// (camera and secondary rays); shadow rays make the frame at once (anyHitOf).
class LazyWatertightLanes {
public:
    explicit LazyWatertightLanes(const Ray& ray) : ray_(ray) {}

    int closest(const Rows& block, int lanes, float tMax, float& t, float& b1, float& b2, bool cull) const {
        return frame().closest(block, lanes, tMax, t, b1, b2, cull);
    }

private:
    // Made once, on the first call (a cache: the test it gives is a function of the ray alone).
    const WatertightLanes& frame() const {
        if (!made_) {
            frame_ = WatertightLanes(WatertightRay(ray_));
            made_ = true;
        }
        return frame_;
    }

    const Ray& ray_;
    mutable bool made_ = false;
    mutable WatertightLanes frame_;
};

// Moller-Trumbore lane by lane in lane order (the first of equal t wins, as in the W-lane test),
// kept for the bench's comparison of what watertightness costs. `lanes` is a mask, as above.
struct MollerTrumboreLanes {
    const Ray& ray;
    int closest(const Rows& block, int lanes, float tMax, float& t, float& b1, float& b2, bool cull) const {
        int best = -1;
        for (int lane = 0; lane < W; ++lane) {
            if ((lanes >> lane & 1) == 0) {
                continue;
            }
            float tHit = 0.0f, u = 0.0f, v = 0.0f;
            if (intersectMollerTrumbore(ray, block.point(0, lane), block.point(1, lane), block.point(2, lane), tMax,
                                        tHit, u, v, cull)) {
                tMax = tHit;
                t = tHit;
                b1 = u;
                b2 = v;
                best = lane;
            }
        }
        return best;
    }
    bool any(const Rows& block, int lanes, float tMax, bool cull) const {
        float t = 0.0f, b1 = 0.0f, b2 = 0.0f;
        return closest(block, lanes, tMax, t, b1, b2, cull) >= 0;
    }
};

// An entry of a walk's stack: a child (node index or leaf reference, and the leaf's count, 0 for a
// node) and the distance at which the ray enters its box.
struct StackEntry {
    std::uint32_t reference;
    std::uint32_t count;
    float tEnter;
};

// A walk's stack: each node pushes at most W - 1 entries, so the fixed part covers trees of depth
// 128 / (W - 1); deeper ones (a midpoint split of clustered centroids) spill into `overflow`.
// `size_` counts both parts, so a push or pop of the fixed part (every walk of a tree of ordinary
// depth) tests one integer.
template <class Entry>
class WalkStack {
public:
    void push(const Entry& entry) {
        if (size_ < fixedCapacity) {
            fixed_[size_] = entry;
        } else {
            overflow_.push_back(entry);
        }
        ++size_;
    }
    bool pop(Entry& entry) {
        if (size_ == 0) {
            return false;
        }
        --size_;
        if (size_ < fixedCapacity) {
            entry = fixed_[size_];
        } else {
            entry = overflow_.back();
            overflow_.pop_back();
        }
        return true;
    }

private:
    static constexpr int fixedCapacity = 128;
    Entry fixed_[fixedCapacity];
    std::vector<Entry> overflow_;
    int size_ = 0;
};

// The walk of a WideTree<W> from `start` (the root, or an inner node or leaf where a packet's walk
// hands one ray over): visits the leaves whose boxes the ray enters before tMax, hit children
// nearest first, pruning by the current tMax. `visitLeaf(reference, count, tMax)` tests a leaf's
// primitives, may lower tMax, and returns true to stop the walk (any-hit queries).
template <class VisitLeaf>
void traverseFrom(const WideTree<W>& tree, const BoxRay& boxRay, StackEntry current, float& tMax,
                  VisitLeaf&& visitLeaf) {
    const auto& nodes = tree.nodes();
    // An entry entered beyond the current tMax (times pruneEnlargement: `limit`, which only a leaf
    // can lower) is skipped when popped.
    float limit = tMax * pruneEnlargement;
    F exitLimit = Lanes::set1(limit);
    WalkStack<StackEntry> stack;
    for (;;) {
        if (current.count != 0) {
            if (visitLeaf(current.reference, current.count, tMax)) {
                return;
            }
            limit = tMax * pruneEnlargement;
            exitLimit = Lanes::set1(limit);
        } else {
            const Node& node = nodes[current.reference];
            F enterLanes;
            int hits = hitChildren(node, boxRay, exitLimit, enterLanes);
            if (hits != 0) {
                alignas(32) float enter[W];
                Lanes::store(enter, enterLanes);
                const auto take = [&] {
                    const int lane = __builtin_ctz(static_cast<unsigned>(hits));
                    hits &= hits - 1;
                    return StackEntry{node.reference[lane], node.count[lane], enter[lane]};
                };
                // The hit children by entry distance, ties in child order (so the walk is the same
                // on every run): the nearest is visited next, the others pushed farthest first.
                // One and two hits, the common cases, take no sort.
                StackEntry nearest = take();
                if (hits == 0) {
                    current = nearest;
                    continue;
                }
                StackEntry second = take();
                if (second.tEnter < nearest.tEnter) {
                    std::swap(nearest, second);
                }
                if (hits == 0) {
                    stack.push(second);
                    current = nearest;
                    continue;
                }
                StackEntry hit[W] = {nearest, second};
                int hitCount = 2;
                while (hits != 0) {
                    const StackEntry entry = take();
                    int slot = hitCount++;
                    while (slot > 0 && hit[slot - 1].tEnter > entry.tEnter) {
                        hit[slot] = hit[slot - 1];
                        --slot;
                    }
                    hit[slot] = entry;
                }
                for (int i = hitCount - 1; i > 0; --i) {
                    stack.push(hit[i]);
                }
                current = hit[0];
                continue;
            }
        }
        do {
            if (!stack.pop(current)) {
                return;
            }
        } while (current.tEnter > limit);
    }
}

// The walk from the root; a tree without nodes is one leaf, entered through its bounds.
template <class VisitLeaf>
void traverse(const WideTree<W>& tree, const Ray& ray, float& tMax, VisitLeaf&& visitLeaf) {
    if (tree.nodes().empty()) {
        if (tree.rootCount() != 0) {
            float tNear = 0.0f;
            if (tree.bounds().intersect(ray, 1.0f / ray.direction, tMax, tNear)) {
                visitLeaf(tree.rootReference(), tree.rootCount(), tMax);
            }
        }
        return;
    }
    traverseFrom(tree, BoxRay(ray), StackEntry{0, 0, 0.0f}, tMax, visitLeaf);
}

// The least float above a positive finite t: a test whose limit is strict (t < tMax) accepts t
// itself under this limit, so that a triangle at exactly the best t so far can still win its tie.
inline float justAbove(float t) {
    std::uint32_t bits;
    std::memcpy(&bits, &t, sizeof bits);
    ++bits;
    std::memcpy(&t, &bits, sizeof bits);
    return t;
}

// Calls `testLanes(rows, firstTriangle, lanes)` for each group of up to W triangles of the leaf of
// triangles [first, first + count) (BlockedTriangles' layout: rows of stride count), with the mask
// of its lanes; stops when testLanes returns true.
template <class TestLanes>
inline bool forEachLeafGroup(const BlockedTriangles<W>& mesh, std::uint32_t first, std::uint32_t count,
                             TestLanes&& testLanes) {
    const float* const rows = mesh.corners.data() + 9 * static_cast<std::size_t>(first);
    for (std::uint32_t start = 0; start < count; start += W) {
        const auto lanes = static_cast<int>(std::min<std::uint32_t>(W, count - start));
        if (testLanes(Rows{rows + start, count}, first + start, (1 << lanes) - 1)) {
            return true;
        }
    }
    return false;
}

// The triangles of one leaf against one ray, keeping in `hit` the triangle of least t and, among
// triangles of equal t, the least tree order. That rule makes the closest hit a function of the ray
// and the triangles alone, not of the order a walk visits leaves in: the single-ray walk, the
// packet walk and the 4- and 8-wide trees all return the same triangle. `tLimit` is the caller's
// strict limit until a hit is found, then the best t, which a tie may equal.
template <class BlockTest>
inline void closestInLeaf(const BlockedTriangles<W>& mesh, std::uint32_t first, std::uint32_t count,
                          const BlockTest& blockTest, bool cull, float& tLimit, bool& found, BlockHit& hit) {
    forEachLeafGroup(mesh, first, count, [&](const Rows& rows, std::uint32_t groupFirst, int lanes) {
        float t = 0.0f, b1 = 0.0f, b2 = 0.0f;
        const int lane = blockTest.closest(rows, lanes, found ? justAbove(tLimit) : tLimit, t, b1, b2, cull);
        const std::uint32_t triangle = groupFirst + static_cast<std::uint32_t>(lane);
        if (lane >= 0 && (!found || t < hit.t || triangle < hit.triangle)) {
            tLimit = t;
            hit = BlockHit{triangle, static_cast<std::uint32_t>(rows.first - mesh.corners.data()) +
                                         static_cast<std::uint32_t>(lane),
                           rows.stride, t, b1, b2};
            found = true;
        }
        return false;
    });
}

// Whether any triangle of a leaf is hit before tLimit.
template <class BlockTest>
inline bool anyInLeaf(const BlockedTriangles<W>& mesh, std::uint32_t first, std::uint32_t count,
                      const BlockTest& blockTest, bool cull, float tLimit) {
    return forEachLeafGroup(mesh, first, count, [&](const Rows& rows, std::uint32_t, int lanes) {
        return blockTest.any(rows, lanes, tLimit, cull);
    });
}

template <class BlockTest>
bool closestHitWith(const BlockedTriangles<W>& mesh, const Ray& ray, float tMax, bool cull, const BlockTest& blockTest,
                    BlockHit& hit) {
    bool found = false;
    traverse(mesh.tree, ray, tMax, [&](std::uint32_t first, std::uint32_t count, float& tLimit) {
        closestInLeaf(mesh, first, count, blockTest, cull, tLimit, found, hit);
        return false;
    });
    return found;
}

template <class BlockTest>
bool anyHitWith(const BlockedTriangles<W>& mesh, const Ray& ray, float tMax, bool cull, const BlockTest& blockTest) {
    bool blocked = false;
    traverse(mesh.tree, ray, tMax, [&](std::uint32_t first, std::uint32_t count, float& tLimit) {
        blocked = anyInLeaf(mesh, first, count, blockTest, cull, tLimit);
        return blocked;  // the first occluder ends the search
    });
    return blocked;
}

inline bool closestHitOf(const BlockedTriangles<W>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test,
                         BlockHit& hit) {
    return test == TriangleTest::watertight
               ? closestHitWith(mesh, ray, tMax, cull, LazyWatertightLanes(ray), hit)
               : closestHitWith(mesh, ray, tMax, cull, MollerTrumboreLanes{ray}, hit);
}

// A shadow ray makes its watertight frame before the walk: nearly every one reaches a leaf (it
// starts on a surface), and the lazy frame's test at each leaf cost more than the frames it saved on
// icosphere7 and the kitchen, less on Cornell-Water (docs/performance.md, "Single rays, third step").
inline bool anyHitOf(const BlockedTriangles<W>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test) {
    return test == TriangleTest::watertight ? anyHitWith(mesh, ray, tMax, cull, WatertightLanes(WatertightRay(ray)))
                                            : anyHitWith(mesh, ray, tMax, cull, MollerTrumboreLanes{ray});
}

inline int closestInBlockOf(const Block& block, int lanes, const Ray& ray, float tMax, bool cull, float& t, float& b1,
                            float& b2) {
    return WatertightLanes(WatertightRay(ray)).closest(Rows{&block.corner[0][0][0], W}, (1 << lanes) - 1, tMax, t, b1,
                                                       b2, cull);
}

// ---- Packets: a packet's rays walk the tree together ----
//
// The hybrid walk of Embree (Benthin, Wald, Woop, Ernst, Mark 2012, "Combining Single and Packet-Ray
// Tracing for Arbitrary Ray Distributions on the Intel MIC Architecture"): the packet goes down the
// tree with the mask of its rays that entered each node, testing a node's children against the
// packet's rays P at a time in the SIMD lanes of PacketLanes (Wald et al. 2001; P is W on SSE2 and
// AVX2, 16 on AVX-512, whose 8-wide tree is AVX2's), and where a subtree is entered by only a few
// rays they walk it one by one with the single-ray walk above. A node's children that no ray of the
// packet can enter are first set aside for the whole packet by an interval test over the packet's
// origins and directions (childrenThePacketMayEnter), conservative against the per-ray test. Which
// child a ray enters is decided by hitChildren's operations lane for lane, and a leaf is tested per ray by the same block test
// and tie rule (closestInLeaf) or, for the rays of one permutation of the watertight frame's axes
// where that takes fewer tests, one triangle against P of them at a time (closestInLeafAcross,
// the same operations and rule), so each ray ends with the single-ray walk's hit.

using Mask = RayPacket::Mask;
// The packet's registers of rays: PacketLanes has Lanes' operations on registers `F` of `width`
// floats (those the packet code uses), comparisons that give a lane mask `M`, `mask(M)` its bits,
// `select(M, a, b)`, `signMask(F)`, the lanes whose sign bit is set, and `leastLane(F)`, the least of
// the lanes by minima in a tree (the same value as in lane order where no lane is NaN or -0).
constexpr int P = PacketLanes::width;
using PF = PacketLanes::F;
using PM = PacketLanes::M;
static_assert(RayPacket::capacity % P == 0, "a packet fills whole registers");

// A subtree (or a whole mesh) entered by at most this many of a packet's rays is walked by them one
// at a time: the packet's test of a node costs W box tests per register of P rays it touches, the
// single walk one per ray, but handing over costs each ray its own setup and stack. Since the
// packet's interval test made the node tests cheaper, 4 takes fewer instructions than 2 on
// Cornell-Water, the kitchen and icosphere7, and no more time (docs/performance.md, "Cornell-Water's
// leaves").
constexpr int singleRayThreshold = 4;

// The mask of lanes [0, size) of a packet.
inline Mask lanesBelow(int size) {
    return size >= RayPacket::capacity ? ~Mask{0} : (Mask{1} << size) - 1;
}

// The rays of `rays` in register g of P lanes, as the bits of its lanes.
inline unsigned registerLanes(Mask rays, int g) {
    return static_cast<unsigned>(rays >> (g * P)) & static_cast<unsigned>((Mask{1} << P) - 1);
}

// A packet's rays as the packet's box tests want them, in registers of P rays: origin, 1 / direction
// and its sign (the lanes where negative, -0 counting as negative as in BoxRay) by axis, and each
// ray's live limit. Made once per packet and walk: the reciprocals are taken P at a time (divps is
// the scalar division in every lane) and serve every node, the single-leaf tree's box and the rays
// handed to the single-ray walk. Lanes that are not active get the limit -inf, which no box test
// passes.
struct PacketRays {
    static constexpr int capacity = RayPacket::capacity;
    alignas(64) float origin[3][capacity];
    alignas(64) float inverse[3][capacity];
    alignas(64) float tMax[capacity];
    PM negative[3][capacity / P];
    int registerCount = 0;
    Mask active = 0;  // the packet's active lanes below its size
    // Whether every active ray has the same sign of 1 / direction on each axis (a camera tile, most
    // shadow packets), and which: then the box test takes each axis's near and far plane once for
    // the packet instead of selecting them lane by lane, computing the same values.
    bool uniformSigns = true;
    bool negativeAxis[3] = {false, false, false};
    // The packet's interval (Wald, Boulos, Shirley 2007, sec. 4.2; Reshetov, Soupikov, Hurley 2005),
    // for childrenThePacketMayEnter: per axis the least and greatest origin and 1 / direction of the
    // rays whose limit is above -inf (no other ray enters a box), broadcast to the W lanes of a node's
    // children, and the greatest limit times pruneEnlargement (limits only fall during a walk, so these
    // bound every later subset of the rays too). `boundedAxis[axis]` where those rays' 1 / direction
    // on the axis is finite, nonzero and of one sign and their origins finite; the test uses only
    // those axes.
    F originLow[3], originHigh[3], inverseLow[3], inverseHigh[3];
    F limitHigh;
    bool boundedAxis[3] = {false, false, false};
    bool intervalTest = false;  // some axis is bounded

    explicit PacketRays(const RayPacket& packet)
        : registerCount((packet.size + P - 1) / P), active(packet.active & lanesBelow(packet.size)) {
        const int lanes = registerCount * P;
        const float minusInf = -std::numeric_limits<float>::infinity();
        copyRays(packet);
        for (int i = packet.size; i < lanes; ++i) {  // the last register's padding
            for (int axis = 0; axis < 3; ++axis) {
                origin[axis][i] = 0.0f;
                inverse[axis][i] = 1.0f;  // a direction until divided
            }
        }
        std::copy(packet.tMax, packet.tMax + packet.size, tMax);
        std::fill(tMax + packet.size, tMax + lanes, minusInf);
        for (Mask m = ~active & lanesBelow(packet.size); m != 0; m &= m - 1) {
            tMax[__builtin_ctzll(m)] = minusInf;
        }
        const PF one = PacketLanes::set1(1.0f);
        Mask negativeRays[3] = {0, 0, 0};
        for (int g = 0; g < registerCount; ++g) {
            for (int axis = 0; axis < 3; ++axis) {
                const PF inv = PacketLanes::div(one, PacketLanes::load(inverse[axis] + g * P));
                PacketLanes::store(inverse[axis] + g * P, inv);
                negative[axis][g] = PacketLanes::signMask(inv);
                negativeRays[axis] |= static_cast<Mask>(PacketLanes::mask(negative[axis][g])) << (g * P);
            }
        }
        bool uniformAxis[3];
        for (int axis = 0; axis < 3; ++axis) {
            const Mask negativeActive = negativeRays[axis] & active;
            negativeAxis[axis] = negativeActive != 0;
            uniformAxis[axis] = negativeActive == 0 || negativeActive == active;
            uniformSigns = uniformSigns && uniformAxis[axis];
        }
        makeInterval(uniformAxis);
    }

    unsigned group(Mask rays, int g) const { return registerLanes(rays, g); }

private:
    // The packet's origins and directions into origin and inverse (a direction until divided), lane
    // by lane: four rays at a time as a 4 x 6 transpose in SSE registers, which every x86-64 has (a
    // Ray is six floats, origin then direction), the rest one by one. The copy was a third of a
    // walk over a scene's few objects (docs/performance.md, "The top-level walk").
    void copyRays(const RayPacket& packet) {
        static_assert(sizeof(Ray) == 6 * sizeof(float) && offsetof(Ray, direction) == 3 * sizeof(float),
                      "a Ray is its origin and direction, six floats");
        const auto* floats = reinterpret_cast<const float*>(packet.ray);
        int i = 0;
        for (; i + 4 <= packet.size; i += 4) {
            const float* at = floats + 6 * i;
            __m128 a = _mm_loadu_ps(at);        // ray i: origin x y z, direction x
            __m128 b = _mm_loadu_ps(at + 6);    // ray i + 1
            __m128 c = _mm_loadu_ps(at + 12);   // ray i + 2
            __m128 d = _mm_loadu_ps(at + 18);   // ray i + 3
            _MM_TRANSPOSE4_PS(a, b, c, d);
            _mm_storeu_ps(origin[0] + i, a);
            _mm_storeu_ps(origin[1] + i, b);
            _mm_storeu_ps(origin[2] + i, c);
            _mm_storeu_ps(inverse[0] + i, d);
            // Direction y z of rays i and i + 1, then of i + 2 and i + 3.
            const __m128 low = _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(at + 4)),
                                            reinterpret_cast<const __m64*>(at + 10));
            const __m128 high = _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(at + 16)),
                                             reinterpret_cast<const __m64*>(at + 22));
            _mm_storeu_ps(inverse[1] + i, _mm_shuffle_ps(low, high, _MM_SHUFFLE(2, 0, 2, 0)));
            _mm_storeu_ps(inverse[2] + i, _mm_shuffle_ps(low, high, _MM_SHUFFLE(3, 1, 3, 1)));
        }
        for (; i < packet.size; ++i) {
            for (int axis = 0; axis < 3; ++axis) {
                origin[axis][i] = packet.ray[i].origin[axis];
                inverse[axis][i] = packet.ray[i].direction[axis];
            }
        }
    }

    // The greatest lane of a register (the least of the negated lanes, negated: both exact).
    static float greatestLane(PF a) { return -PacketLanes::leastLane(PacketLanes::sub(PacketLanes::zero(), a)); }

    void makeInterval(const bool uniformAxis[3]) {
        const float inf = std::numeric_limits<float>::infinity();
        const PF plusInf = PacketLanes::set1(inf);
        const PF minusInf = PacketLanes::set1(-inf);
        PF low[6] = {plusInf, plusInf, plusInf, plusInf, plusInf, plusInf};  // origins, then inverses
        PF high[6] = {minusInf, minusInf, minusInf, minusInf, minusInf, minusInf};
        PF limit = minusInf;
        const unsigned allLanes = (1u << P) - 1;
        for (int g = 0; g < registerCount; ++g) {
            const unsigned lanes = group(active, g);
            if (lanes == 0) {
                continue;
            }
            const PF tMaxes = PacketLanes::load(tMax + g * P);
            const PM out = PacketLanes::eq(tMaxes, minusInf);  // lanes that enter no box
            const auto outLanes = static_cast<unsigned>(PacketLanes::mask(out));
            if (lanes == allLanes && outLanes == 0) {
                // Every lane enters boxes (most registers): no lane to leave out. The sum of the six
                // quantities and the limit is NaN in each lane where one of them is, so a sum without
                // NaN proves there is none; a NaN sum (also from inf - inf, as for a ray of limit
                // +inf whose direction has a -0, or from an overflow) asks each quantity.
                PF sum = tMaxes;
                for (int q = 0; q < 6; ++q) {
                    const PF value = PacketLanes::load((q < 3 ? origin[q] : inverse[q - 3]) + g * P);
                    sum = PacketLanes::add(sum, value);
                    low[q] = PacketLanes::min(value, low[q]);
                    high[q] = PacketLanes::max(value, high[q]);
                }
                if (PacketLanes::mask(PacketLanes::eq(sum, sum)) != static_cast<int>(allLanes)) {
                    PM ordered = PacketLanes::eq(tMaxes, tMaxes);
                    for (int q = 0; q < 6; ++q) {
                        const PF value = PacketLanes::load((q < 3 ? origin[q] : inverse[q - 3]) + g * P);
                        ordered = PacketLanes::and_(ordered, PacketLanes::eq(value, value));
                    }
                    if (PacketLanes::mask(ordered) != static_cast<int>(allLanes)) {
                        return;  // a NaN, which min and max would drop: no interval test for this packet
                    }
                }
            } else {
                PM ordered = PacketLanes::eq(tMaxes, tMaxes);
                for (int q = 0; q < 6; ++q) {
                    const PF value = PacketLanes::load((q < 3 ? origin[q] : inverse[q - 3]) + g * P);
                    ordered = PacketLanes::and_(ordered, PacketLanes::eq(value, value));
                    low[q] = PacketLanes::min(PacketLanes::select(out, plusInf, value), low[q]);
                    high[q] = PacketLanes::max(PacketLanes::select(out, minusInf, value), high[q]);
                }
                if ((~static_cast<unsigned>(PacketLanes::mask(ordered)) & ~outLanes & lanes) != 0) {
                    return;  // as above, for the lanes that enter boxes
                }
            }
            limit = PacketLanes::max(tMaxes, limit);
        }
        for (int axis = 0; axis < 3; ++axis) {
            const float originLeast = PacketLanes::leastLane(low[axis]);
            const float originGreatest = greatestLane(high[axis]);
            const float inverseLeast = PacketLanes::leastLane(low[3 + axis]);
            const float inverseGreatest = greatestLane(high[3 + axis]);
            originLow[axis] = Lanes::set1(originLeast);
            originHigh[axis] = Lanes::set1(originGreatest);
            inverseLow[axis] = Lanes::set1(inverseLeast);
            inverseHigh[axis] = Lanes::set1(inverseGreatest);
            // Finite, nonzero and of one sign, with finite origins, so that no box distance of these
            // rays on this axis is NaN (a box coordinate may be infinite).
            const bool oneSign = negativeAxis[axis] ? inverseGreatest < 0.0f : inverseLeast > 0.0f;
            boundedAxis[axis] = uniformAxis[axis] && oneSign && inverseLeast > -inf && inverseGreatest < inf &&
                                originLeast > -inf && originGreatest < inf;
            intervalTest = intervalTest || boundedAxis[axis];
        }
        limitHigh = Lanes::set1(greatestLane(limit) * pruneEnlargement);
    }

public:
    // Ray i alone, for the single-ray walk.
    BoxRay boxRay(int i) const {
        return BoxRay({origin[0][i], origin[1][i], origin[2][i]}, {inverse[0][i], inverse[1][i], inverse[2][i]});
    }
};

// AABB::intersect of the box [lower, upper] (each coordinate broadcast) against register g of the
// packet's rays, starting from the exit distance `exit`: the same IEEE operations in the same order
// for each ray (near and far plane chosen per lane by the sign of 1 / direction, a select that
// computes nothing, or once for the packet where the signs are uniform). Returns the lanes that
// enter and their entry distances in `enter`.
template <bool UniformSigns>
inline PM enterBox(const PF lower[3], const PF upper[3], const PacketRays& rays, int g, PF exit, PF& enter) {
    const PF enlargement = PacketLanes::set1(AABB::exitEnlargement);
    enter = PacketLanes::zero();
    for (int axis = 0; axis < 3; ++axis) {
        const PF origin = PacketLanes::load(rays.origin[axis] + g * P);
        const PF inverse = PacketLanes::load(rays.inverse[axis] + g * P);
        PF near, far;
        if (UniformSigns) {
            const bool negative = rays.negativeAxis[axis];
            near = PacketLanes::mul(PacketLanes::sub(negative ? upper[axis] : lower[axis], origin), inverse);
            far = PacketLanes::mul(PacketLanes::mul(PacketLanes::sub(negative ? lower[axis] : upper[axis], origin), inverse),
                                   enlargement);
        } else {
            const PM negative = rays.negative[axis][g];
            const PF tLower = PacketLanes::mul(PacketLanes::sub(lower[axis], origin), inverse);
            const PF tUpper = PacketLanes::mul(PacketLanes::sub(upper[axis], origin), inverse);
            near = PacketLanes::select(negative, tUpper, tLower);
            far = PacketLanes::mul(PacketLanes::select(negative, tLower, tUpper), enlargement);
        }
        enter = PacketLanes::max(near, enter);
        exit = PacketLanes::min(far, exit);
    }
    return PacketLanes::le(enter, exit);
}

// The children of `node` that some ray of the packet may enter, by the packet's interval (PacketRays)
// in the W lanes of the children, Wald, Boulos, Shirley 2007's interval test of a box against a
// packet: a bit clear only where no ray whose origin and 1 / direction lie in the interval enters
// the child by enterBox, so the per-ray test is needed only for the children of set bits. Proof, per
// bounded axis a with 1 / direction of one sign: a ray's near distance is fl(fl(plane - o) * inv)
// and its far distance fl(fl(fl(plane - o) * inv) * enlargement), monotone in o and, for a fixed
// first factor, in inv, with correctly rounded operations, which are monotone (x <= y gives
// fl(x) <= fl(y)); so the same operations on the interval's ends bound them: the near distance from
// below by the lesser of (plane - o at the end that makes it least) times either end of inv, the far
// distance from above likewise. No distance is NaN (boundedAxis), so the ray's enter is the greatest
// of 0 and its near distances, at least enterLow below, and its exit, the least of its limit times
// pruneEnlargement and its far distances, at most exitHigh (an axis left out only lowers the first
// bound and raises the second). Where enterLow > exitHigh every such ray's enter > exit: enterBox rejects.
inline int childrenThePacketMayEnter(const Node& node, const PacketRays& rays) {
    F enterLow = Lanes::zero();
    F exitHigh = rays.limitHigh;
    const F enlargement = Lanes::set1(AABB::exitEnlargement);
    for (int axis = 0; axis < 3; ++axis) {
        if (!rays.boundedAxis[axis]) {
            continue;
        }
        const F lower = Lanes::load(node.lower[axis]);
        const F upper = Lanes::load(node.upper[axis]);
        // 1 / direction >= 0: near plane lower, least at the greatest origin; far plane upper,
        // greatest at the least origin. Negative: the planes swap, and so do the origins' ends.
        const bool negative = rays.negativeAxis[axis];
        const F nearOffset = negative ? Lanes::sub(upper, rays.originLow[axis]) : Lanes::sub(lower, rays.originHigh[axis]);
        const F farOffset = negative ? Lanes::sub(lower, rays.originHigh[axis]) : Lanes::sub(upper, rays.originLow[axis]);
        const F nearLow = Lanes::min(Lanes::mul(nearOffset, rays.inverseLow[axis]),
                                     Lanes::mul(nearOffset, rays.inverseHigh[axis]));
        const F farHigh = Lanes::mul(Lanes::max(Lanes::mul(farOffset, rays.inverseLow[axis]),
                                                Lanes::mul(farOffset, rays.inverseHigh[axis])),
                                     enlargement);
        enterLow = Lanes::max(nearLow, enterLow);
        exitHigh = Lanes::min(farHigh, exitHigh);
    }
    return Lanes::mask(Lanes::le(enterLow, exitHigh));
}

// hitChildren with the roles of the lanes turned: each child's box against the packet's rays in
// `rays`, P per register, by enterBox from each ray's limit times pruneEnlargement, so that a ray
// enters a child here exactly when hitChildren lets it. childRays[c]: the rays entering child c;
// childEnter[c]: the least entry distance among them (for the visiting order and for pruning).
template <bool UniformSigns>
inline void packetHitChildren(const Node& node, const PacketRays& rays, Mask active, Mask childRays[W],
                              float childEnter[W]) {
    const PF infinity = PacketLanes::set1(std::numeric_limits<float>::infinity());
    const PF prune = PacketLanes::set1(pruneEnlargement);
    const int mayEnter = rays.intervalTest ? childrenThePacketMayEnter(node, rays) : (1 << W) - 1;
    for (int c = 0; c < W; ++c) {
        childRays[c] = 0;
        if ((mayEnter >> c & 1) == 0 || !(node.lower[0][c] <= node.upper[0][c])) {
            continue;  // no ray of the packet enters it, or an empty slot, which every ray misses
        }
        PF lower[3], upper[3];
        for (int axis = 0; axis < 3; ++axis) {
            lower[axis] = PacketLanes::set1(node.lower[axis][c]);
            upper[axis] = PacketLanes::set1(node.upper[axis][c]);
        }
        PF least = infinity;
        for (int g = 0; g < rays.registerCount; ++g) {
            const unsigned group = rays.group(active, g);
            if (group == 0) {
                continue;
            }
            PF enter;
            const PM entered = enterBox<UniformSigns>(lower, upper, rays, g,
                                                      PacketLanes::mul(PacketLanes::load(rays.tMax + g * P), prune), enter);
            const unsigned bits = static_cast<unsigned>(PacketLanes::mask(entered)) & group;
            if (bits != 0) {
                childRays[c] |= static_cast<Mask>(bits) << (g * P);
                least = PacketLanes::min(PacketLanes::select(entered, enter, infinity), least);
            }
        }
        if (childRays[c] != 0) {
            // No lane of `least` is NaN or -0 (entry distances start at +0 and only grow), so the
            // order of the minima does not matter.
            childEnter[c] = PacketLanes::leastLane(least);
        }
    }
}

// The rays of `active` that enter `box` before their limits: AABB::intersect for each, as the
// single-ray walk tests the box of a tree that is one leaf (no enlargement of the limit).
inline Mask raysEnteringBox(const AABB& box, const PacketRays& rays, Mask active) {
    PF lower[3], upper[3];
    for (int axis = 0; axis < 3; ++axis) {
        lower[axis] = PacketLanes::set1(box.min[axis]);
        upper[axis] = PacketLanes::set1(box.max[axis]);
    }
    Mask entered = 0;
    for (int g = 0; g < rays.registerCount; ++g) {
        const unsigned group = rays.group(active, g);
        if (group == 0) {
            continue;
        }
        PF enter;
        const PF limit = PacketLanes::load(rays.tMax + g * P);
        const PM hit = rays.uniformSigns ? enterBox<true>(lower, upper, rays, g, limit, enter)
                                         : enterBox<false>(lower, upper, rays, g, limit, enter);
        entered |= static_cast<Mask>(static_cast<unsigned>(PacketLanes::mask(hit)) & group) << (g * P);
    }
    return entered;
}

// The rays of `active` whose live limit reaches tEnter: the others cannot enter a box entered no
// nearer than tEnter (the single walk's pruning, per ray).
inline Mask raysReaching(const PacketRays& rays, Mask active, float tEnter) {
    const PF enter = PacketLanes::set1(tEnter);
    const PF prune = PacketLanes::set1(pruneEnlargement);
    Mask reaching = 0;
    for (int g = 0; g < rays.registerCount; ++g) {
        const unsigned group = rays.group(active, g);
        if (group != 0) {
            const PF limit = PacketLanes::mul(PacketLanes::load(rays.tMax + g * P), prune);
            const unsigned bits = static_cast<unsigned>(PacketLanes::mask(PacketLanes::ge(limit, enter)));
            reaching |= static_cast<Mask>(bits & group) << (g * P);
        }
    }
    return reaching;
}

// ---- The leaf test across rays ----
//
// WatertightRay::intersect with the roles of the lanes turned: one triangle, its corners broadcast,
// against P rays of a packet in the lanes of PacketLanes, each lane with its own ray's shear
// constants and origin. The permuted axes kx, ky, kz pick which corner coordinates are read, so the
// rays of a register must share them (the same dominant axis of the direction and the same sign
// along it: Woop, Benthin, Wald 2013, sec. 3). The operations are WatertightLanes::test's, in its
// order, lane for lane, so each ray's hit, t, b1 and b2 have the bits of its own test.

// The watertight frames of a packet's rays (WatertightRay's permuted axes, shear constants and the
// origin along kx, ky, kz), an array per quantity with a lane per ray, each made when its ray first
// reaches a leaf. The rays of one permutation (`rays[p]`: p = 2 kz, plus 1 where the direction is
// negative along kz, which swaps kx and ky) can be tested across; every ray also gets
// WatertightLanes for the ray-by-ray test, made from the same values when first needed.
struct PacketFrames {
    static constexpr int capacity = RayPacket::capacity;
    static constexpr int permutations = 6;
    alignas(64) float shearX[capacity];
    alignas(64) float shearY[capacity];
    alignas(64) float shearZ[capacity];
    alignas(64) float originX[capacity];
    alignas(64) float originY[capacity];
    alignas(64) float originZ[capacity];
    std::uint8_t permutation[capacity];
    WatertightLanes lanes[capacity];
    Mask rays[permutations] = {0, 0, 0, 0, 0, 0};
    Mask made = 0;
    Mask laned = 0;  // the rays whose `lanes` are made
    unsigned clearedRegisters = 0;  // bit g: lanes [g P, g P + P) are set, made or zero

    // The permuted axes kx, ky, kz of permutation p (WatertightRay's choice).
    static void axes(int p, int& kx, int& ky, int& kz) {
        kz = p / 2;
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        if (p % 2 != 0) {
            std::swap(kx, ky);
        }
    }

    // Makes the frames of the rays of `newRays` not made yet.
    void make(const RayPacket& packet, Mask newRays) {
        for (Mask m = newRays & ~made; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            const int g = i / P;
            if (((clearedRegisters >> g) & 1u) == 0) {
                // The lanes of rays without a frame take part in the arithmetic (their results are
                // masked off), so they hold zeros rather than whatever the stack held.
                for (float* quantity : {shearX, shearY, shearZ, originX, originY, originZ}) {
                    PacketLanes::store(quantity + g * P, PacketLanes::zero());
                }
                clearedRegisters |= 1u << g;
            }
            const WatertightRay frame(packet.ray[i]);
            shearX[i] = frame.shearX();
            shearY[i] = frame.shearY();
            shearZ[i] = frame.shearZ();
            originX[i] = frame.originX();
            originY[i] = frame.originY();
            originZ[i] = frame.originZ();
            const int kz = frame.kz();
            const int p = 2 * kz + (frame.kx() == (kz == 2 ? 0 : kz + 1) ? 0 : 1);
            permutation[i] = static_cast<std::uint8_t>(p);
            rays[p] |= Mask{1} << i;
        }
        made |= newRays;
    }

    // Ray i's test against a block (contract: its frame is made).
    const WatertightLanes& alone(int i) {
        if (((laned >> i) & 1u) == 0) {
            int kx = 0, ky = 0, kz = 0;
            axes(permutation[i], kx, ky, kz);
            lanes[i] = WatertightLanes(kx, ky, kz, shearX[i], shearY[i], shearZ[i], originX[i], originY[i], originZ[i]);
            laned |= Mask{1} << i;
        }
        return lanes[i];
    }
};

// Whether testing the leaf's `count` triangles against the rays of `rays` (which share a
// permutation) one triangle against a register of rays at a time pays, against each ray testing
// the leaf's blocks of W triangles: a triangle against a register is taken as half the cost of a
// ray against a block (that has the nearest lane to find and the leaf's loop for each ray), the
// weight of 1, 2 and 4 that gave the fewest instructions on Cornell-Water (docs/performance.md,
// "Packets, the leaf test across rays").
inline bool acrossPays(Mask rays, std::uint32_t count) {
    int registers = 0;
    for (int g = 0; g < RayPacket::capacity / P; ++g) {
        registers += registerLanes(rays, g) != 0 ? 1 : 0;
    }
    const std::uint32_t blocks = (count + W - 1) / W;
    return count * static_cast<std::uint32_t>(registers) <
           2 * static_cast<std::uint32_t>(__builtin_popcountll(rays)) * blocks;
}

// A register of rays' frames, loaded once for the triangles of a leaf.
struct FrameRegister {
    PF shearX, shearY, shearZ, originX, originY, originZ;
    FrameRegister(const PacketFrames& frames, int g)
        : shearX(PacketLanes::load(frames.shearX + g * P)), shearY(PacketLanes::load(frames.shearY + g * P)),
          shearZ(PacketLanes::load(frames.shearZ + g * P)), originX(PacketLanes::load(frames.originX + g * P)),
          originY(PacketLanes::load(frames.originY + g * P)), originZ(PacketLanes::load(frames.originZ + g * P)) {}
};

// The lanes of `lanes` (bit l: lane l of the register) whose ray hits triangle `j` of the leaf at
// `rows` (BlockedTriangles' layout, rows of stride `stride`) with 0 < t, and for them t, 1 /
// determinant and the edge functions v, w. Whether t is below each ray's limit is the caller's.
// With `stopAtEdges` the test returns as soon as the edge signs reject every lane (the rest can
// only reject more, so no lane's result changes); whether that pays depends on the query
// (docs/performance.md, "Shadow packets' leaves on the icospheres").
struct AcrossResult {
    PF t, inverse, v, w;
};
template <bool stopAtEdges>
inline unsigned triangleAcrossRays(const float* rows, std::size_t stride, std::uint32_t j, int kx, int ky, int kz,
                                   const FrameRegister& ray, unsigned lanes, bool cull, AcrossResult& out) {
    // The corner coordinate on `axis` of corner c, broadcast.
    const auto corner = [&](int c, int axis) {
        return PacketLanes::set1(rows[static_cast<std::size_t>(3 * c + axis) * stride + j]);
    };
    const PF az = PacketLanes::sub(corner(0, kz), ray.originZ);
    const PF bz = PacketLanes::sub(corner(1, kz), ray.originZ);
    const PF cz = PacketLanes::sub(corner(2, kz), ray.originZ);
    const PF ax = PacketLanes::sub(PacketLanes::sub(corner(0, kx), ray.originX), PacketLanes::mul(ray.shearX, az));
    const PF ay = PacketLanes::sub(PacketLanes::sub(corner(0, ky), ray.originY), PacketLanes::mul(ray.shearY, az));
    const PF bx = PacketLanes::sub(PacketLanes::sub(corner(1, kx), ray.originX), PacketLanes::mul(ray.shearX, bz));
    const PF by = PacketLanes::sub(PacketLanes::sub(corner(1, ky), ray.originY), PacketLanes::mul(ray.shearY, bz));
    const PF cx = PacketLanes::sub(PacketLanes::sub(corner(2, kx), ray.originX), PacketLanes::mul(ray.shearX, cz));
    const PF cy = PacketLanes::sub(PacketLanes::sub(corner(2, ky), ray.originY), PacketLanes::mul(ray.shearY, cz));
    PF u = PacketLanes::sub(PacketLanes::mul(cx, by), PacketLanes::mul(cy, bx));
    PF v = PacketLanes::sub(PacketLanes::mul(ax, cy), PacketLanes::mul(ay, cx));
    PF w = PacketLanes::sub(PacketLanes::mul(bx, ay), PacketLanes::mul(by, ax));
    const PF zero = PacketLanes::zero();
    const unsigned zeroLanes =
        static_cast<unsigned>(PacketLanes::mask(PacketLanes::or_(
            PacketLanes::or_(PacketLanes::eq(u, zero), PacketLanes::eq(v, zero)), PacketLanes::eq(w, zero)))) &
        lanes;
    if (zeroLanes != 0) {
        recomputeInDouble<PacketLanes>(static_cast<int>(zeroLanes), ax, ay, bx, by, cx, cy, u, v, w);
    }
    const PM negative = PacketLanes::or_(PacketLanes::or_(PacketLanes::lt(u, zero), PacketLanes::lt(v, zero)),
                                         PacketLanes::lt(w, zero));
    const PM positive = PacketLanes::or_(PacketLanes::or_(PacketLanes::gt(u, zero), PacketLanes::gt(v, zero)),
                                         PacketLanes::gt(w, zero));
    PM reject = cull ? negative : PacketLanes::and_(negative, positive);
    if (stopAtEdges && (~static_cast<unsigned>(PacketLanes::mask(reject)) & lanes) == 0) {
        return 0;
    }
    const PF determinant = PacketLanes::add(PacketLanes::add(u, v), w);
    reject = PacketLanes::or_(reject, PacketLanes::eq(determinant, zero));
    const PF scaledT = PacketLanes::mul(
        ray.shearZ, PacketLanes::add(PacketLanes::add(PacketLanes::mul(u, az), PacketLanes::mul(v, bz)),
                                     PacketLanes::mul(w, cz)));
    const PM negativeDeterminant = PacketLanes::lt(determinant, zero);
    reject = PacketLanes::or_(
        reject, PacketLanes::or_(PacketLanes::and_(negativeDeterminant, PacketLanes::ge(scaledT, zero)),
                                 PacketLanes::andnot(negativeDeterminant, PacketLanes::le(scaledT, zero))));
    unsigned hits = ~static_cast<unsigned>(PacketLanes::mask(reject)) & lanes;
    if (hits == 0) {
        return 0;
    }
    out.inverse = PacketLanes::div(PacketLanes::set1(1.0f), determinant);
    out.t = PacketLanes::mul(scaledT, out.inverse);
    out.v = v;
    out.w = w;
    return hits & static_cast<unsigned>(PacketLanes::mask(PacketLanes::gt(out.t, zero)));
}

// closestInLeaf for each ray of `rays` (which share the permutation p), the leaf's triangles taken one at
// a time against a register of rays: a ray takes triangle j where t < its limit, or where t equals
// the best t so far and j comes first in tree order (a hit of an earlier leaf may have a later
// index), which is closestInLeaf's rule, so each ray keeps the same triangle, t, b1 and b2.
inline void closestInLeafAcross(const BlockedTriangles<W>& mesh, std::uint32_t first, std::uint32_t count,
                                const PacketFrames& frames, int p, Mask rays, bool cull, float* tMax, Mask& found,
                                BlockHit* hits) {
    int kx = 0, ky = 0, kz = 0;
    PacketFrames::axes(p, kx, ky, kz);
    const float* const rows = mesh.corners.data() + 9 * static_cast<std::size_t>(first);
    const auto corner = static_cast<std::uint32_t>(rows - mesh.corners.data());
    for (int g = 0; g < RayPacket::capacity / P; ++g) {
        const auto lanes = registerLanes(rays, g);
        if (lanes == 0) {
            continue;
        }
        const FrameRegister ray(frames, g);
        PF limit = PacketLanes::load(tMax + g * P);
        for (std::uint32_t j = 0; j < count; ++j) {
            AcrossResult result;
            const unsigned hit = triangleAcrossRays<true>(rows, count, j, kx, ky, kz, ray, lanes, cull,
                                                          result);
            if (hit == 0) {
                continue;
            }
            // Below or at each ray's limit; a tie is taken only by a ray with a hit of a later triangle.
            unsigned candidates = hit & static_cast<unsigned>(PacketLanes::mask(PacketLanes::le(result.t, limit)));
            if (candidates == 0) {
                continue;
            }
            alignas(64) float t[P], inverse[P], v[P], w[P];
            PacketLanes::store(t, result.t);
            PacketLanes::store(inverse, result.inverse);
            PacketLanes::store(v, result.v);
            PacketLanes::store(w, result.w);
            const std::uint32_t triangle = first + j;
            for (; candidates != 0; candidates &= candidates - 1) {
                const int lane = __builtin_ctz(candidates);
                const int i = g * P + lane;
                const bool had = ((found >> i) & 1u) != 0;
                if (t[lane] < tMax[i] || (had && triangle < hits[i].triangle)) {
                    tMax[i] = t[lane];
                    hits[i] = BlockHit{triangle, corner + j, count, t[lane], v[lane] * inverse[lane], w[lane] * inverse[lane]};
                    found |= Mask{1} << i;
                }
            }
            limit = PacketLanes::load(tMax + g * P);
        }
    }
}

// anyInLeaf for each ray of `rays` (which share the permutation p), across rays: the rays blocked before
// their limits, each leaving the test at its first occluder. Without triangleAcrossRays' early
// return: where shadow rays mostly reach the light (the icospheres) it is mispredicted more than
// it saves (docs/performance.md, "Shadow packets' leaves on the icospheres").
inline Mask anyInLeafAcross(const BlockedTriangles<W>& mesh, std::uint32_t first, std::uint32_t count,
                            const PacketFrames& frames, int p, Mask rays, bool cull, const float* tMax) {
    int kx = 0, ky = 0, kz = 0;
    PacketFrames::axes(p, kx, ky, kz);
    const float* const rows = mesh.corners.data() + 9 * static_cast<std::size_t>(first);
    Mask blocked = 0;
    for (int g = 0; g < RayPacket::capacity / P; ++g) {
        auto lanes = registerLanes(rays, g);
        if (lanes == 0) {
            continue;
        }
        const FrameRegister ray(frames, g);
        const PF limit = PacketLanes::load(tMax + g * P);
        for (std::uint32_t j = 0; j < count && lanes != 0; ++j) {
            AcrossResult result;
            const unsigned hit = triangleAcrossRays<false>(rows, count, j, kx, ky, kz, ray, lanes, cull,
                                                          result);
            if (hit == 0) {
                continue;
            }
            const unsigned occluded = hit & static_cast<unsigned>(PacketLanes::mask(PacketLanes::lt(result.t, limit)));
            blocked |= static_cast<Mask>(occluded) << (g * P);
            lanes &= ~occluded;
        }
    }
    return blocked;
}

// The hybrid walk of a packet through a WideTree<W>. `visitLeaf(reference, count, rays, tMax)`
// tests a leaf against the rays of the mask `rays`, may lower their limits tMax[i], and returns the
// rays whose walk ends (any-hit queries: an occluder found); those take no further part.
template <class VisitLeaf>
void traversePacket(const WideTree<W>& tree, PacketRays& rays, VisitLeaf&& visitLeaf) {
    Mask live = rays.active;
    const auto finish = [&](Mask done) {
        live &= ~done;
        for (Mask d = done; d != 0; d &= d - 1) {
            rays.tMax[__builtin_ctzll(d)] = -std::numeric_limits<float>::infinity();
        }
    };
    if (tree.nodes().empty()) {
        if (tree.rootCount() != 0) {
            const Mask entered = raysEnteringBox(tree.bounds(), rays, live);
            if (entered != 0) {
                finish(visitLeaf(tree.rootReference(), tree.rootCount(), entered, rays.tMax));
            }
        }
        return;
    }
    struct Entry {
        std::uint32_t reference;
        std::uint32_t count;
        Mask rays;
        float tEnter;
    };
    const auto& nodes = tree.nodes();
    WalkStack<Entry> stack;
    Entry current{0, 0, live, 0.0f};
    for (;;) {
        if (current.count != 0) {
            finish(visitLeaf(current.reference, current.count, current.rays, rays.tMax));
        } else if (__builtin_popcountll(current.rays) <= singleRayThreshold) {
            for (Mask m = current.rays; m != 0; m &= m - 1) {
                const int i = __builtin_ctzll(m);
                const Mask ray = Mask{1} << i;
                bool ended = false;
                traverseFrom(tree, rays.boxRay(i), StackEntry{current.reference, 0, 0.0f}, rays.tMax[i],
                             [&](std::uint32_t reference, std::uint32_t count, float&) {
                                 ended = (visitLeaf(reference, count, ray, rays.tMax) & ray) != 0;
                                 return ended;
                             });
                if (ended) {
                    finish(ray);
                }
            }
        } else {
            Mask childRays[W];
            float childEnter[W];
            if (rays.uniformSigns) {
                packetHitChildren<true>(nodes[current.reference], rays, current.rays, childRays, childEnter);
            } else {
                packetHitChildren<false>(nodes[current.reference], rays, current.rays, childRays, childEnter);
            }
            const Node& node = nodes[current.reference];
            Entry hit[W];
            int hitCount = 0;
            for (int c = 0; c < W; ++c) {
                if (childRays[c] == 0) {
                    continue;
                }
                // Nearest first, ties in child order.
                const Entry entry{node.reference[c], node.count[c], childRays[c], childEnter[c]};
                int slot = hitCount++;
                while (slot > 0 && hit[slot - 1].tEnter > entry.tEnter) {
                    hit[slot] = hit[slot - 1];
                    --slot;
                }
                hit[slot] = entry;
            }
            if (hitCount > 0) {
                for (int i = hitCount - 1; i > 0; --i) {
                    stack.push(hit[i]);
                }
                current = hit[0];
                continue;
            }
        }
        do {
            if (live == 0 || !stack.pop(current)) {
                return;
            }
            current.rays = raysReaching(rays, current.rays & live, current.tEnter);
        } while (current.rays == 0);
    }
}

// The closest hit of each active ray of the packet: the mask of rays that hit, with hits[i] for each.
// Only the watertight test has a packet form; the bench's Moller-Trumbore meshes trace lane by lane,
// as do packets of at most singleRayThreshold active rays.
inline Mask closestHitsOf(const BlockedTriangles<W>& mesh, const RayPacket& packet, bool cull, TriangleTest test,
                          BlockHit* hits) {
    Mask found = 0;
    if (test != TriangleTest::watertight || __builtin_popcountll(packet.active) <= singleRayThreshold) {
        for (int i = 0; i < packet.size; ++i) {
            if (((packet.active >> i) & 1u) != 0 && closestHitOf(mesh, packet.ray[i], packet.tMax[i], cull, test, hits[i])) {
                found |= Mask{1} << i;
            }
        }
        return found;
    }
    // Each ray's frame for the watertight test, made when the ray reaches its first leaf.
    PacketFrames frames;
    PacketRays rays(packet);
    traversePacket(mesh.tree, rays, [&](std::uint32_t first, std::uint32_t count, Mask entered, float* tMax) {
        frames.make(packet, entered);
        // The rays of each permutation across where that pays (never for a single ray, such as
        // one the packet walk handed to the single-ray walk), the others ray by ray.
        Mask alone = entered;
        for (int p = 0; p < PacketFrames::permutations && (alone & (alone - 1)) != 0; ++p) {
            const Mask across = alone & frames.rays[p];
            if (across != 0 && acrossPays(across, count)) {
                closestInLeafAcross(mesh, first, count, frames, p, across, cull, tMax, found, hits);
                alone &= ~across;
            }
        }
        for (Mask m = alone; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            bool hit = (found >> i) & 1u;
            closestInLeaf(mesh, first, count, frames.alone(i), cull, tMax[i], hit, hits[i]);
            found |= hit ? Mask{1} << i : 0;
        }
        return Mask{0};
    });
    return found;
}

// Whether each active ray of the packet is blocked: the mask of blocked rays.
inline Mask anyHitsOf(const BlockedTriangles<W>& mesh, const RayPacket& packet, bool cull, TriangleTest test) {
    Mask blocked = 0;
    if (test != TriangleTest::watertight || __builtin_popcountll(packet.active) <= singleRayThreshold) {
        for (int i = 0; i < packet.size; ++i) {
            if (((packet.active >> i) & 1u) != 0 && anyHitOf(mesh, packet.ray[i], packet.tMax[i], cull, test)) {
                blocked |= Mask{1} << i;
            }
        }
        return blocked;
    }
    // Each ray's frame for the watertight test, made when the ray reaches its first leaf.
    PacketFrames frames;
    PacketRays rays(packet);
    traversePacket(mesh.tree, rays, [&](std::uint32_t first, std::uint32_t count, Mask entered, float* tMax) {
        frames.make(packet, entered);
        Mask alone = entered;  // as for closest hits
        Mask done = 0;
        for (int p = 0; p < PacketFrames::permutations && (alone & (alone - 1)) != 0; ++p) {
            const Mask across = alone & frames.rays[p];
            if (across != 0 && acrossPays(across, count)) {
                done |= anyInLeafAcross(mesh, first, count, frames, p, across, cull, tMax);
                alone &= ~across;
            }
        }
        for (Mask m = alone; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            if (anyInLeaf(mesh, first, count, frames.alone(i), cull, tMax[i])) {
                done |= Mask{1} << i;
            }
        }
        blocked |= done;
        return done;
    });
    return blocked;
}
