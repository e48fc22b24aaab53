#pragma once

#include "tessera/core/Ray.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleBlock.hpp"

#include <cstdint>

namespace tessera {

// The nearest hit the kernel found: block and lane of the triangle, its t and barycentrics b1, b2.
struct BlockHit {
    std::uint32_t block = 0;
    int lane = 0;
    float t = 0.0f;
    float b1 = 0.0f;
    float b2 = 0.0f;
};

// The ray kernel: the walk of a W-wide tree and the tests of its blocks of W triangles, compiled
// once per instruction set from src/geometry/WideKernel.inl. Width 4 is the SSE2 kernel, which every x86-64
// runs; width 8 the AVX2 kernel (contract: called only where bestIsa() is Isa::avx2). The box test
// is AABBoxTree's robust one in every lane, and the watertight test WatertightRay's in every lane,
// bit for bit (tests/KernelTest.cpp).
namespace kernel {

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

// The watertight test on lanes [0, lanes) of one block at once: the lane of least t (the first of
// equal t) with its t, b1, b2, or -1.
int closestInBlock(const TriangleBlock<4>& block, int lanes, const Ray& ray, float tMax, bool cull, float& t,
                   float& b1, float& b2);
int closestInBlock(const TriangleBlock<8>& block, int lanes, const Ray& ray, float tMax, bool cull, float& t,
                   float& b1, float& b2);

}  // namespace kernel

}  // namespace tessera
