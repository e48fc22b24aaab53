#pragma once

#include "tessera/core/Isa.hpp"
#include "tessera/core/Ray.hpp"
#include "tessera/geometry/RayPacket.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleBlock.hpp"

#include <cstdint>

namespace tessera {

// The nearest hit the kernel found: the triangle (its tree-order index), where its corners lie in
// BlockedTriangles::corners (the coordinate on axis a of corner c at corner + (3 c + a) * stride),
// its t and barycentrics b1, b2.
struct BlockHit {
    std::uint32_t triangle = 0;
    std::uint32_t corner = 0;
    std::uint32_t stride = 0;
    float t = 0.0f;
    float b1 = 0.0f;
    float b2 = 0.0f;
};

// The ray kernel: the walk of a W-wide tree and the tests of its blocks of W triangles, compiled
// once per instruction set from src/geometry/WideKernel.inl. Width 4 is the SSE2 kernel, which every x86-64
// runs; width 8 the AVX2 kernel (contract: called only where supportedIsas() lists Isa::avx2) and,
// in namespace kernel::avx512, the AVX-512 kernel over the same tree. The box test
// is AABBoxTree's robust one in every lane, and the watertight test WatertightRay's in every lane,
// bit for bit (tests/KernelTest.cpp).
namespace kernel {

// The walks prune a box only when the ray enters it beyond the best t so far times this factor:
// both distances are rounded, the entry distance by at most gamma(3) (the subtraction, the
// reciprocal, the product) and a triangle's t by about gamma(7) (the watertight test's az, its
// weighted sum, the shear and the division) where a ray passes through a vertex or an edge on the
// box's face, so the triangle of least t is met whatever order a walk takes; and of equal t the
// first in tree order wins. The hit is then a function of the ray and the triangles, not of the walk
// (single ray or packet, 4 or 8 wide), which tests/geometry/PacketTest.cpp checks.
constexpr float pruneEnlargement = 1.0f + 2.0f * gamma(10);

// Closest hit with 0 < t < tMax; with cull, back faces never hit.
bool closestHit(const BlockedTriangles<4>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test,
                BlockHit& hit);
bool closestHit(const BlockedTriangles<8>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test,
                BlockHit& hit);
// Whether any triangle is hit with 0 < t < tMax.
bool anyHit(const BlockedTriangles<4>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test);
bool anyHit(const BlockedTriangles<8>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test);

// The walk alone, for trees whose leaves the kernel cannot test itself (the scene's tree over its
// objects): `visitLeaf(context, reference, count, tMax)` is called for each leaf the ray enters
// before tMax, nearest child first; it may lower tMax and returns true to stop the walk.
using LeafVisitor = bool (*)(void* context, std::uint32_t reference, std::uint32_t count, float& tMax);
void traverse(const WideTree<4>& tree, const Ray& ray, float& tMax, LeafVisitor visitLeaf, void* context);
void traverse(const WideTree<8>& tree, const Ray& ray, float& tMax, LeafVisitor visitLeaf, void* context);

// Packets (geometry/RayPacket.hpp): the rays of a packet walk the tree together, Embree's hybrid
// way (src/geometry/WideKernel.inl), each ray ending with exactly the hit closestHit / anyHit give it
// alone. Of equal t the triangle first in tree order wins, in both forms and in both widths.
// The mask of active rays that hit, with hits[i] for each (hits has packet.size entries).
RayPacket::Mask closestHits(const BlockedTriangles<4>& mesh, const RayPacket& packet, bool cull, TriangleTest test,
                            BlockHit* hits);
RayPacket::Mask closestHits(const BlockedTriangles<8>& mesh, const RayPacket& packet, bool cull, TriangleTest test,
                            BlockHit* hits);
// The mask of active rays that something blocks.
RayPacket::Mask anyHits(const BlockedTriangles<4>& mesh, const RayPacket& packet, bool cull, TriangleTest test);
RayPacket::Mask anyHits(const BlockedTriangles<8>& mesh, const RayPacket& packet, bool cull, TriangleTest test);

// The packet walk alone, for the scene's tree over its objects: `visitLeaf(context, reference,
// count, rays, tMax)` is called for each leaf that the rays of the mask `rays` enter; tMax[i] is
// ray i's live limit (starting at packet.tMax[i]), which it may lower; it returns the rays whose
// walk ends (an occluder found).
using PacketLeafVisitor = RayPacket::Mask (*)(void* context, std::uint32_t reference, std::uint32_t count,
                                              RayPacket::Mask rays, float* tMax);
void traverse(const WideTree<4>& tree, const RayPacket& packet, PacketLeafVisitor visitLeaf, void* context);
void traverse(const WideTree<8>& tree, const RayPacket& packet, PacketLeafVisitor visitLeaf, void* context);

// The watertight test on lanes [0, lanes) of one block at once: the lane of least t (the first of
// equal t) with its t, b1, b2, or -1.
int closestInBlock(const TriangleBlock<4>& block, int lanes, const Ray& ray, float tMax, bool cull, float& t,
                   float& b1, float& b2);
int closestInBlock(const TriangleBlock<8>& block, int lanes, const Ray& ray, float tMax, bool cull, float& t,
                   float& b1, float& b2);

// The same for the 8-wide tree and blocks, by the AVX-512 kernel (contract: called only where
// supportedIsas() lists Isa::avx512): the same hits, bit for bit, as the AVX2 forms above.
namespace avx512 {
bool closestHit(const BlockedTriangles<8>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test,
                BlockHit& hit);
bool anyHit(const BlockedTriangles<8>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test);
void traverse(const WideTree<8>& tree, const Ray& ray, float& tMax, LeafVisitor visitLeaf, void* context);
RayPacket::Mask closestHits(const BlockedTriangles<8>& mesh, const RayPacket& packet, bool cull, TriangleTest test,
                            BlockHit* hits);
RayPacket::Mask anyHits(const BlockedTriangles<8>& mesh, const RayPacket& packet, bool cull, TriangleTest test);
void traverse(const WideTree<8>& tree, const RayPacket& packet, PacketLeafVisitor visitLeaf, void* context);
int closestInBlock(const TriangleBlock<8>& block, int lanes, const Ray& ray, float tMax, bool cull, float& t,
                   float& b1, float& b2);
}  // namespace avx512

// The kernel of `isa` for a tree of its width (treeWidth(isa)): sse2's for the 4-wide tree, avx2's or
// avx512's for the 8-wide one. The callers that hold a mesh built for an instruction set
// (TreeSettings::isa) call these.
inline bool closestHit(Isa, const BlockedTriangles<4>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test,
                       BlockHit& hit) {
    return closestHit(mesh, ray, tMax, cull, test, hit);
}
inline bool closestHit(Isa isa, const BlockedTriangles<8>& mesh, const Ray& ray, float tMax, bool cull,
                       TriangleTest test, BlockHit& hit) {
    return isa == Isa::avx512 ? avx512::closestHit(mesh, ray, tMax, cull, test, hit)
                              : closestHit(mesh, ray, tMax, cull, test, hit);
}
inline bool anyHit(Isa, const BlockedTriangles<4>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test) {
    return anyHit(mesh, ray, tMax, cull, test);
}
inline bool anyHit(Isa isa, const BlockedTriangles<8>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test) {
    return isa == Isa::avx512 ? avx512::anyHit(mesh, ray, tMax, cull, test) : anyHit(mesh, ray, tMax, cull, test);
}
inline void traverse(Isa, const WideTree<4>& tree, const Ray& ray, float& tMax, LeafVisitor visitLeaf, void* context) {
    traverse(tree, ray, tMax, visitLeaf, context);
}
inline void traverse(Isa isa, const WideTree<8>& tree, const Ray& ray, float& tMax, LeafVisitor visitLeaf,
                     void* context) {
    isa == Isa::avx512 ? avx512::traverse(tree, ray, tMax, visitLeaf, context)
                       : traverse(tree, ray, tMax, visitLeaf, context);
}
inline RayPacket::Mask closestHits(Isa, const BlockedTriangles<4>& mesh, const RayPacket& packet, bool cull,
                                   TriangleTest test, BlockHit* hits) {
    return closestHits(mesh, packet, cull, test, hits);
}
inline RayPacket::Mask closestHits(Isa isa, const BlockedTriangles<8>& mesh, const RayPacket& packet, bool cull,
                                   TriangleTest test, BlockHit* hits) {
    return isa == Isa::avx512 ? avx512::closestHits(mesh, packet, cull, test, hits)
                              : closestHits(mesh, packet, cull, test, hits);
}
inline RayPacket::Mask anyHits(Isa, const BlockedTriangles<4>& mesh, const RayPacket& packet, bool cull,
                               TriangleTest test) {
    return anyHits(mesh, packet, cull, test);
}
inline RayPacket::Mask anyHits(Isa isa, const BlockedTriangles<8>& mesh, const RayPacket& packet, bool cull,
                               TriangleTest test) {
    return isa == Isa::avx512 ? avx512::anyHits(mesh, packet, cull, test) : anyHits(mesh, packet, cull, test);
}
inline void traverse(Isa, const WideTree<4>& tree, const RayPacket& packet, PacketLeafVisitor visitLeaf,
                     void* context) {
    traverse(tree, packet, visitLeaf, context);
}
inline void traverse(Isa isa, const WideTree<8>& tree, const RayPacket& packet, PacketLeafVisitor visitLeaf,
                     void* context) {
    isa == Isa::avx512 ? avx512::traverse(tree, packet, visitLeaf, context) : traverse(tree, packet, visitLeaf, context);
}
inline int closestInBlock(Isa, const TriangleBlock<4>& block, int lanes, const Ray& ray, float tMax, bool cull, float& t,
                          float& b1, float& b2) {
    return closestInBlock(block, lanes, ray, tMax, cull, t, b1, b2);
}
inline int closestInBlock(Isa isa, const TriangleBlock<8>& block, int lanes, const Ray& ray, float tMax, bool cull,
                          float& t, float& b1, float& b2) {
    return isa == Isa::avx512 ? avx512::closestInBlock(block, lanes, ray, tMax, cull, t, b1, b2)
                              : closestInBlock(block, lanes, ray, tMax, cull, t, b1, b2);
}

}  // namespace kernel

}  // namespace tessera
