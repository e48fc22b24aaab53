#include "tessera/geometry/TriangleSoup.hpp"

#include "tessera/geometry/WideKernel.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tessera {

namespace {

Mesh meshOf(const std::vector<Triangle>& triangles) {
    Mesh mesh;
    for (const Triangle& triangle : triangles) {
        const auto first = static_cast<std::uint32_t>(mesh.positions.size());
        for (int corner = 0; corner < 3; ++corner) {
            mesh.positions.push_back(triangle.p[corner]);
            mesh.normals.push_back(triangle.n[corner]);
            mesh.uvs.push_back(triangle.uv[corner]);
        }
        mesh.triangles.push_back({first, first + 1, first + 2});
        mesh.materials.push_back(triangle.materialIndex);
    }
    return mesh;
}

}  // namespace

TriangleSoup::TriangleSoup(const std::vector<Triangle>& triangles, const TreeSettings& tree, bool cullBackfaces,
                           TriangleTest test)
    : TriangleSoup(meshOf(triangles), tree, cullBackfaces, test) {}

TriangleSoup::TriangleSoup(Mesh mesh, const TreeSettings& tree, bool cullBackfaces, TriangleTest test)
    : vertexNormals_(std::move(mesh.normals)),
      vertexUvs_(std::move(mesh.uvs)),
      isa_(tree.isa),
      cullBackfaces_(cullBackfaces),
      test_(test) {
    const std::size_t count = mesh.triangles.size();
    std::vector<AABB> bounds(count);
    for (std::size_t i = 0; i < count; ++i) {
        for (std::uint32_t vertex : mesh.triangles[i]) {
            bounds[i].grow(mesh.positions[vertex]);
        }
    }
    tree_.build(bounds, tree.maxLeafSize, tree.builder);
    const std::vector<std::uint32_t> order = tree_.takePrimitiveOrder();
    shading_.reserve(count);
    for (std::uint32_t index : order) {
        shading_.push_back({mesh.triangles[index], mesh.materials.empty() ? 0 : mesh.materials[index]});
    }
    if (isa_ == Isa::avx2) {
        wide_.build(tree_, mesh.positions, mesh.triangles, order);
    } else {
        narrow_.build(tree_, mesh.positions, mesh.triangles, order);
    }
}

TriangleSoup::TriangleSoup(std::vector<ShadingRecord> shading, std::vector<glm::vec3> vertexNormals,
                           std::vector<glm::vec2> vertexUvs, AABBoxTree tree, Isa isa, BlockedTriangles<4> narrow,
                           BlockedTriangles<8> wide, bool cullBackfaces, TriangleTest test)
    : shading_(std::move(shading)),
      vertexNormals_(std::move(vertexNormals)),
      vertexUvs_(std::move(vertexUvs)),
      tree_(std::move(tree)),
      isa_(isa),
      narrow_(std::move(narrow)),
      wide_(std::move(wide)),
      cullBackfaces_(cullBackfaces),
      test_(test) {}

glm::vec3 TriangleSoup::corner(std::size_t i, int c) const {
    if (isa_ == Isa::avx2) {
        const auto [block, lane] = wide_.slotOf(i);
        return wide_.blocks[block].point(c, lane);
    }
    const auto [block, lane] = narrow_.slotOf(i);
    return narrow_.blocks[block].point(c, lane);
}

Triangle TriangleSoup::triangle(std::size_t i) const {
    Triangle t;
    for (int c = 0; c < 3; ++c) {
        t.p[c] = corner(i, c);
        const std::uint32_t vertex = shading_[i].vertices[static_cast<std::size_t>(c)];
        t.n[c] = vertexNormals_.empty() ? glm::vec3(0.0f) : vertexNormals_[vertex];
        t.uv[c] = vertexUvs_.empty() ? glm::vec2(0.0f) : vertexUvs_[vertex];
    }
    t.materialIndex = shading_[i].material;
    return t;
}

std::size_t TriangleSoup::memoryBytes() const {
    return narrow_.memoryBytes() + wide_.memoryBytes() + shading_.capacity() * sizeof(ShadingRecord) +
           vertexNormals_.capacity() * sizeof(glm::vec3) + vertexUvs_.capacity() * sizeof(glm::vec2) +
           tree_.nodes().capacity() * sizeof(AABBoxTree::Node) +
           tree_.primitiveOrder().capacity() * sizeof(std::uint32_t);
}

bool TriangleSoup::intersectLocal(const Ray& ray, float tMax, LocalHit& hit) const {
    return isa_ == Isa::avx2 ? closestHit(wide_, ray, tMax, hit) : closestHit(narrow_, ray, tMax, hit);
}

bool TriangleSoup::occludedLocal(const Ray& ray, float tMax) const {
    return isa_ == Isa::avx2 ? kernel::anyHit(wide_, ray, tMax, cullBackfaces_, test_)
                             : kernel::anyHit(narrow_, ray, tMax, cullBackfaces_, test_);
}

template <int W>
bool TriangleSoup::closestHit(const BlockedTriangles<W>& mesh, const Ray& ray, float tMax, LocalHit& hit) const {
    BlockHit found;
    if (!kernel::closestHit(mesh, ray, tMax, cullBackfaces_, test_, found)) {
        return false;
    }
    describeHit(mesh, found, hit);
    return true;
}

RayPacket::Mask TriangleSoup::intersectLocalPacket(const RayPacket& rays, LocalHit* hits) const {
    return isa_ == Isa::avx2 ? closestHits(wide_, rays, hits) : closestHits(narrow_, rays, hits);
}

RayPacket::Mask TriangleSoup::occludedLocalPacket(const RayPacket& rays) const {
    return isa_ == Isa::avx2 ? kernel::anyHits(wide_, rays, cullBackfaces_, test_)
                             : kernel::anyHits(narrow_, rays, cullBackfaces_, test_);
}

template <int W>
RayPacket::Mask TriangleSoup::closestHits(const BlockedTriangles<W>& mesh, const RayPacket& rays, LocalHit* hits) const {
    BlockHit found[RayPacket::capacity];
    const RayPacket::Mask hit = kernel::closestHits(mesh, rays, cullBackfaces_, test_, found);
    for (RayPacket::Mask m = hit; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        describeHit(mesh, found[i], hits[i]);
    }
    return hit;
}

template <int W>
void TriangleSoup::describeHit(const BlockedTriangles<W>& mesh, const BlockHit& found, LocalHit& hit) const {
    const TriangleBlock<W>& corners = mesh.blocks[found.block];
    struct {
        glm::vec3 p0, p1, p2;
    } const c{corners.point(0, found.lane), corners.point(1, found.lane), corners.point(2, found.lane)};
    const ShadingRecord& record = shading_[mesh.blockFirstTriangle[found.block] + static_cast<std::uint32_t>(found.lane)];
    const float b1 = found.b1;
    const float b2 = found.b2;
    const float tBest = found.t;
    const float b0 = 1.0f - b1 - b2;
    hit.t = tBest;
    // Interpolating the corners is accurate to a few ULPs, unlike o + t d (the offset relies on it).
    hit.point = b0 * c.p0 + b1 * c.p1 + b2 * c.p2;
    hit.geometricNormal = glm::cross(c.p1 - c.p0, c.p2 - c.p0);
    hit.shadingNormal = hit.geometricNormal;
    if (!vertexNormals_.empty()) {
        const glm::vec3 interpolated = b0 * vertexNormals_[record.vertices[0]] + b1 * vertexNormals_[record.vertices[1]] +
                                       b2 * vertexNormals_[record.vertices[2]];
        // A zero (or cancelling) file normal falls back to the geometric one. Where the file has
        // normals they say which side is outside, whatever the winding: the geometric normal is turned
        // to their side, as pbrt-v4 does (sec. 6.5.3), so glass in a mesh wound clockwise still knows
        // entering from leaving.
        if (glm::dot(interpolated, interpolated) > 0.0f) {
            hit.shadingNormal = interpolated;
            if (glm::dot(interpolated, hit.geometricNormal) < 0.0f) {
                hit.geometricNormal = -hit.geometricNormal;
            }
        }
    }
    if (!vertexUvs_.empty()) {
        const glm::vec2& uv0 = vertexUvs_[record.vertices[0]];
        const glm::vec2& uv1 = vertexUvs_[record.vertices[1]];
        const glm::vec2& uv2 = vertexUvs_[record.vertices[2]];
        hit.uv = b0 * uv0 + b1 * uv1 + b2 * uv2;
        // The triangle's own dp/du and dp/dv from its uv differences (pbrt-v4, sec. 6.5.3):
        // [dp02 dp12] = [dpdu dpdv] [duv02 duv12]. Where the uv triangle has no area, or its
        // determinant is all cancellation (below float epsilon of its terms), they stay zero and the
        // tangent frame falls back to one around the normal.
        const glm::vec2 duv02 = uv0 - uv2;
        const glm::vec2 duv12 = uv1 - uv2;
        const float left = duv02.x * duv12.y;
        const float right = duv02.y * duv12.x;
        const float determinant = left - right;
        if (std::fabs(determinant) > std::numeric_limits<float>::epsilon() * (std::fabs(left) + std::fabs(right))) {
            const glm::vec3 dp02 = c.p0 - c.p2;
            const glm::vec3 dp12 = c.p1 - c.p2;
            const float inverse = 1.0f / determinant;
            hit.dpdu = (duv12.y * dp02 - duv02.y * dp12) * inverse;
            hit.dpdv = (duv02.x * dp12 - duv12.x * dp02) * inverse;
        }
    }
    hit.materialIndex = record.material;
}

AABB TriangleSoup::localBounds() const {
    return tree_.bounds();
}

}  // namespace tessera
