// The kernel's entry points (tessera/geometry/WideKernel.hpp), written once for every instruction
// set: src/geometry/WideKernelSse2.cpp, WideKernelAvx2.cpp and WideKernelAvx512.cpp each compile
// WideKernel.inl into a namespace of their own, name it `compiled` inside namespace kernel (for
// AVX-512, kernel::avx512, since its width is AVX2's), and include this file there, so that each
// defines the functions of its width compiled::W.

bool closestHit(const BlockedTriangles<compiled::W>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test,
                BlockHit& hit) {
    return compiled::closestHitOf(mesh, ray, tMax, cull, test, hit);
}

bool anyHit(const BlockedTriangles<compiled::W>& mesh, const Ray& ray, float tMax, bool cull, TriangleTest test) {
    return compiled::anyHitOf(mesh, ray, tMax, cull, test);
}

void traverse(const WideTree<compiled::W>& tree, const Ray& ray, float& tMax, LeafVisitor visitLeaf, void* context) {
    compiled::traverse(tree, ray, tMax, [&](std::uint32_t reference, std::uint32_t count, float& tLimit) {
        return visitLeaf(context, reference, count, tLimit);
    });
}

RayPacket::Mask closestHits(const BlockedTriangles<compiled::W>& mesh, const RayPacket& packet, bool cull,
                            TriangleTest test, BlockHit* hits) {
    return compiled::closestHitsOf(mesh, packet, cull, test, hits);
}

RayPacket::Mask anyHits(const BlockedTriangles<compiled::W>& mesh, const RayPacket& packet, bool cull,
                        TriangleTest test) {
    return compiled::anyHitsOf(mesh, packet, cull, test);
}

void traverse(const WideTree<compiled::W>& tree, const RayPacket& packet, PacketLeafVisitor visitLeaf, void* context) {
    compiled::PacketRays rays(packet);
    compiled::traversePacket(tree, rays,
                             [&](std::uint32_t reference, std::uint32_t count, RayPacket::Mask entered, float* tMax) {
                                 return visitLeaf(context, reference, count, entered, tMax);
                             });
}

int closestInBlock(const TriangleBlock<compiled::W>& block, int lanes, const Ray& ray, float tMax, bool cull, float& t,
                   float& b1, float& b2) {
    return compiled::closestInBlockOf(block, lanes, ray, tMax, cull, t, b1, b2);
}
