#include "tessera/geometry/TriangleSoup.hpp"

#include "tessera/core/HugePages.hpp"
#include "tessera/geometry/WideKernel.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace tessera {

namespace {

// Meshes of more triangles than this make their boxes and shading records on all threads
// (AABBoxTree's threshold for a subtree task).
constexpr std::size_t parallelMesh = 8192;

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

// The arrays of a soup built over `mesh`'s triangles: the binary SAH tree, collapsed to the wide one
// of the tree settings' kernel, and the shading records in its order.
TriangleSoup::Parts buildParts(Mesh mesh, const TreeSettings& tree) {
    TriangleSoup::Parts parts;
    parts.isa = tree.isa;
    parts.vertexNormals = std::move(mesh.normals);
    parts.vertexUvs = std::move(mesh.uvs);
    parts.vertexNormals.shrink_to_fit();  // the loader's vectors grew by push_back
    parts.vertexUvs.shrink_to_fit();
    const std::size_t count = mesh.triangles.size();
    const auto signedCount = static_cast<std::int64_t>(count);
    const bool parallel = count > parallelMesh;
    // The boxes (24 bytes a triangle) and the shading records (16) are written once per build;
    // advised onto huge pages before anything touches them, as the tree's arrays are ("The builder's
    // fifth step" in docs/performance.md). Their sizes and capacities are those of before.
    std::vector<AABB> bounds;
    reserveOnHugePages(bounds, count);
    bounds.resize(count);
#pragma omp parallel for schedule(static) if (parallel)
    for (std::int64_t i = 0; i < signedCount; ++i) {
        for (std::uint32_t vertex : mesh.triangles[static_cast<std::size_t>(i)]) {
            bounds[static_cast<std::size_t>(i)].grow(mesh.positions[vertex]);
        }
    }
    // The binary tree lives only until it is collapsed: the kernel walks the wide one, whose leaves
    // hold up to its width of triangles, so the binary nodes below those leaves are not built.
    AABBoxTree binary;
    binary.build(bounds, tree.maxLeafSize, tree.builder, nullptr, static_cast<std::uint32_t>(treeWidth(tree.isa)));
    const std::vector<std::uint32_t> order = binary.takePrimitiveOrder();
    reserveOnHugePages(parts.shading, count);
    parts.shading.resize(count);  // unwritten (DefaultInitAllocator): the loop below writes every record
#pragma omp parallel for schedule(static) if (parallel)
    for (std::int64_t i = 0; i < signedCount; ++i) {
        const std::uint32_t index = order[static_cast<std::size_t>(i)];
        parts.shading[static_cast<std::size_t>(i)] = {mesh.triangles[index],
                                                      mesh.materials.empty() ? 0 : mesh.materials[index]};
    }
    if (treeWidth(parts.isa) == 8) {
        parts.wide.build(binary, mesh.positions, mesh.triangles, order);
    } else {
        parts.narrow.build(binary, mesh.positions, mesh.triangles, order);
    }
    return parts;
}

// The record of the kernel's hit: all that describeHit reads.
void recordOf(const BlockHit& found, HitRecord& record) {
    record.t = found.t;
    record.primitive = found.triangle;
    record.corner = found.corner;
    record.stride = found.stride;
    record.b1 = found.b1;
    record.b2 = found.b2;
}

// The triangles' materials, each once, ascending (Object::primitiveMaterials): one pass that keeps
// a run of one material as one entry (a mesh's triangles of a material mostly lie together), then
// the sort of those few.
std::vector<int> materialsOf(const TriangleSoup::ShadingRecords& shading) {
    std::vector<int> materials;
    for (const TriangleSoup::ShadingRecord& record : shading) {
        if (materials.empty() || materials.back() != record.material) {
            materials.push_back(record.material);
        }
    }
    std::sort(materials.begin(), materials.end());
    materials.erase(std::unique(materials.begin(), materials.end()), materials.end());
    return materials;
}

}  // namespace

TriangleSoup::TriangleSoup(const std::vector<Triangle>& triangles, const TreeSettings& tree, bool cullBackfaces,
                           TriangleTest test)
    : TriangleSoup(meshOf(triangles), tree, cullBackfaces, test) {}

TriangleSoup::TriangleSoup(Mesh mesh, const TreeSettings& tree, bool cullBackfaces, TriangleTest test)
    : parts_(std::make_shared<const Parts>(buildParts(std::move(mesh), tree))), cullBackfaces_(cullBackfaces), test_(test) {
    setPrimitiveMaterials(materialsOf(parts_->shading));
}

TriangleSoup::TriangleSoup(Parts parts, bool cullBackfaces, TriangleTest test)
    : parts_(std::make_shared<const Parts>(std::move(parts))), cullBackfaces_(cullBackfaces), test_(test) {
    const std::vector<Isa> isas = supportedIsas();
    if (std::find(isas.begin(), isas.end(), parts_->isa) == isas.end()) {
        throw std::invalid_argument(std::string("built for the ") + isaName(parts_->isa) +
                                    " kernel, which this CPU cannot run");
    }
    const std::size_t count = parts_->shading.size();
    const bool wide = treeWidth(parts_->isa) == 8;
    const bool otherEmpty = wide ? parts_->narrow.corners.empty() && parts_->narrow.tree.nodes().empty()
                                 : parts_->wide.corners.empty() && parts_->wide.tree.nodes().empty();
    if (!otherEmpty) {
        throw std::invalid_argument(std::string("a tree of the other width beside the ") + isaName(parts_->isa) + " one");
    }
    if (wide) {
        parts_->wide.checkConsistency(count);
    } else {
        parts_->narrow.checkConsistency(count);
    }
    // The scene's tree over its objects is built from this box, which must be finite.
    const AABB box = localBounds();
    const bool finite = std::isfinite(box.min.x) && std::isfinite(box.min.y) && std::isfinite(box.min.z) &&
                        std::isfinite(box.max.x) && std::isfinite(box.max.y) && std::isfinite(box.max.z);
    if (count != 0 && !(finite && box.min.x <= box.max.x && box.min.y <= box.max.y && box.min.z <= box.max.z)) {
        throw std::invalid_argument("the tree's bounds are not a finite box");
    }
    for (std::size_t i = 0; i < count; ++i) {
        for (const std::uint32_t vertex : parts_->shading[i].vertices) {
            if ((!parts_->vertexNormals.empty() && vertex >= parts_->vertexNormals.size()) ||
                (!parts_->vertexUvs.empty() && vertex >= parts_->vertexUvs.size())) {
                throw std::invalid_argument("triangle " + std::to_string(i) + " names vertex " + std::to_string(vertex) +
                                            ", past the vertex normals or uvs");
            }
        }
    }
    setPrimitiveMaterials(materialsOf(parts_->shading));
}

glm::vec3 TriangleSoup::corner(std::size_t i, int c) const {
    return treeWidth(parts_->isa) == 8 ? parts_->wide.corner(i, c) : parts_->narrow.corner(i, c);
}

Triangle TriangleSoup::triangle(std::size_t i) const {
    Triangle t;
    const ShadingRecord& record = parts_->shading[i];
    for (int c = 0; c < 3; ++c) {
        t.p[c] = corner(i, c);
        const std::uint32_t vertex = record.vertices[static_cast<std::size_t>(c)];
        t.n[c] = parts_->vertexNormals.empty() ? glm::vec3(0.0f) : parts_->vertexNormals[vertex];
        t.uv[c] = parts_->vertexUvs.empty() ? glm::vec2(0.0f) : parts_->vertexUvs[vertex];
    }
    t.materialIndex = record.material;
    return t;
}

bool TriangleSoup::hasVertexNormals() const {
    if (parts_->vertexNormals.empty()) {
        return false;
    }
    for (const ShadingRecord& record : parts_->shading) {
        for (const std::uint32_t vertex : record.vertices) {
            const glm::vec3& n = parts_->vertexNormals[vertex];
            if (glm::dot(n, n) > 0.0f) {
                return true;
            }
        }
    }
    return false;
}

std::size_t TriangleSoup::memoryBytes() const {
    return parts_->narrow.memoryBytes() + parts_->wide.memoryBytes() + parts_->shading.capacity() * sizeof(ShadingRecord) +
           parts_->vertexNormals.capacity() * sizeof(glm::vec3) + parts_->vertexUvs.capacity() * sizeof(glm::vec2);
}

bool TriangleSoup::findLocal(const Ray& ray, float tMax, HitRecord& record) const {
    return treeWidth(parts_->isa) == 8 ? closestHit(parts_->wide, ray, tMax, record)
                                       : closestHit(parts_->narrow, ray, tMax, record);
}

void TriangleSoup::describeLocal(const Ray&, const HitRecord& record, Uv uv, LocalHit& hit) const {
    if (treeWidth(parts_->isa) == 8) {
        describeHit(parts_->wide, record, uv, hit);
    } else {
        describeHit(parts_->narrow, record, uv, hit);
    }
}

bool TriangleSoup::occludedLocal(const Ray& ray, float tMax) const {
    return treeWidth(parts_->isa) == 8 ? kernel::anyHit(parts_->isa, parts_->wide, ray, tMax, cullBackfaces_, test_)
                                   : kernel::anyHit(parts_->isa, parts_->narrow, ray, tMax, cullBackfaces_, test_);
}

template <int W>
bool TriangleSoup::closestHit(const BlockedTriangles<W>& mesh, const Ray& ray, float tMax, HitRecord& record) const {
    BlockHit found;
    if (!kernel::closestHit(parts_->isa, mesh, ray, tMax, cullBackfaces_, test_, found)) {
        return false;
    }
    recordOf(found, record);
    return true;
}

RayPacket::Mask TriangleSoup::findLocalPacket(const RayPacket& rays, HitRecord* records) const {
    return treeWidth(parts_->isa) == 8 ? closestHits(parts_->wide, rays, records) : closestHits(parts_->narrow, rays, records);
}

RayPacket::Mask TriangleSoup::occludedLocalPacket(const RayPacket& rays) const {
    return treeWidth(parts_->isa) == 8 ? kernel::anyHits(parts_->isa, parts_->wide, rays, cullBackfaces_, test_)
                                   : kernel::anyHits(parts_->isa, parts_->narrow, rays, cullBackfaces_, test_);
}

template <int W>
RayPacket::Mask TriangleSoup::closestHits(const BlockedTriangles<W>& mesh, const RayPacket& rays, HitRecord* records) const {
    BlockHit found[RayPacket::capacity];
    const RayPacket::Mask hit = kernel::closestHits(parts_->isa, mesh, rays, cullBackfaces_, test_, found);
    for (RayPacket::Mask m = hit; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        recordOf(found[i], records[i]);
    }
    return hit;
}

template <int W>
void TriangleSoup::describeHit(const BlockedTriangles<W>& mesh, const HitRecord& found, Uv uv, LocalHit& hit) const {
    const float* const rows = mesh.corners.data() + found.corner;
    const auto point = [&](int corner) {
        const auto row = [&](int axis) { return rows[static_cast<std::size_t>(3 * corner + axis) * found.stride]; };
        return glm::vec3(row(0), row(1), row(2));
    };
    struct {
        glm::vec3 p0, p1, p2;
    } const c{point(0), point(1), point(2)};
    const ShadingRecord& record = parts_->shading[found.primitive];
    const float b1 = found.b1;
    const float b2 = found.b2;
    const float tBest = found.t;
    const float b0 = 1.0f - b1 - b2;
    hit.t = tBest;
    // Interpolating the corners is accurate to a few ULPs, unlike o + t d (the offset relies on it).
    hit.point = b0 * c.p0 + b1 * c.p1 + b2 * c.p2;
    hit.geometricNormal = glm::cross(c.p1 - c.p0, c.p2 - c.p0);
    hit.shadingNormal = hit.geometricNormal;
    hit.oneNormal = true;
    if (!parts_->vertexNormals.empty()) {
        const glm::vec3 interpolated = b0 * parts_->vertexNormals[record.vertices[0]] + b1 * parts_->vertexNormals[record.vertices[1]] +
                                       b2 * parts_->vertexNormals[record.vertices[2]];
        // A zero (or cancelling) file normal falls back to the geometric one. Where the file has
        // normals they say which side is outside, whatever the winding: the geometric normal is turned
        // to their side, as pbrt-v4 does (sec. 6.5.3), so glass in a mesh wound clockwise still knows
        // entering from leaving.
        if (glm::dot(interpolated, interpolated) > 0.0f) {
            hit.shadingNormal = interpolated;
            hit.oneNormal = false;
            if (glm::dot(interpolated, hit.geometricNormal) < 0.0f) {
                hit.geometricNormal = -hit.geometricNormal;
            }
        }
    }
    // Without uvs, where nothing reads them (Uv::skippable: the three vertex uvs are not loaded), or
    // where the uv triangle is degenerate, uv and dp/du, dp/dv are zero.
    hit.dpdu = glm::vec3(0.0f);
    hit.dpdv = glm::vec3(0.0f);
    if (parts_->vertexUvs.empty() || uv == Uv::skippable) {
        hit.uv = glm::vec2(0.0f);
    } else {
        const glm::vec2& uv0 = parts_->vertexUvs[record.vertices[0]];
        const glm::vec2& uv1 = parts_->vertexUvs[record.vertices[1]];
        const glm::vec2& uv2 = parts_->vertexUvs[record.vertices[2]];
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
    return treeWidth(parts_->isa) == 8 ? parts_->wide.tree.bounds() : parts_->narrow.tree.bounds();
}

}  // namespace tessera
