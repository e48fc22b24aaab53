#include "tessera/geometry/TriangleSoup.hpp"

#include <glm/geometric.hpp>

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
    corners_.reserve(count);
    shading_.reserve(count);
    for (std::uint32_t index : tree_.takePrimitiveOrder()) {
        const auto& v = mesh.triangles[index];
        corners_.push_back({mesh.positions[v[0]], mesh.positions[v[1]], mesh.positions[v[2]]});
        shading_.push_back({v, mesh.materials.empty() ? 0 : mesh.materials[index]});
    }
}

Triangle TriangleSoup::triangle(std::size_t i) const {
    Triangle t;
    t.p[0] = corners_[i].p0;
    t.p[1] = corners_[i].p1;
    t.p[2] = corners_[i].p2;
    for (int corner = 0; corner < 3; ++corner) {
        const std::uint32_t vertex = shading_[i].vertices[static_cast<std::size_t>(corner)];
        t.n[corner] = vertexNormals_.empty() ? glm::vec3(0.0f) : vertexNormals_[vertex];
        t.uv[corner] = vertexUvs_.empty() ? glm::vec2(0.0f) : vertexUvs_[vertex];
    }
    t.materialIndex = shading_[i].material;
    return t;
}

std::size_t TriangleSoup::memoryBytes() const {
    return corners_.capacity() * sizeof(Corners) + shading_.capacity() * sizeof(ShadingRecord) +
           vertexNormals_.capacity() * sizeof(glm::vec3) + vertexUvs_.capacity() * sizeof(glm::vec2) +
           tree_.nodes().capacity() * sizeof(AABBoxTree::Node) +
           tree_.primitiveOrder().capacity() * sizeof(std::uint32_t);
}

namespace {

// The two ray/triangle tests behind one call signature, so that the traversal is written once and
// instantiated for each; the choice is made once per ray.
struct MollerTrumboreTest {
    const Ray& ray;
    bool intersect(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, float tMax, float& t, float& b1,
                   float& b2, bool cull) const {
        return intersectMollerTrumbore(ray, p0, p1, p2, tMax, t, b1, b2, cull);
    }
};

}  // namespace

bool TriangleSoup::intersectLocal(const Ray& ray, float tMax, LocalHit& hit) const {
    return test_ == TriangleTest::watertight ? closestHit(ray, WatertightRay(ray), tMax, hit)
                                             : closestHit(ray, MollerTrumboreTest{ray}, tMax, hit);
}

bool TriangleSoup::occludedLocal(const Ray& ray, float tMax) const {
    return test_ == TriangleTest::watertight ? anyHit(ray, WatertightRay(ray), tMax)
                                             : anyHit(ray, MollerTrumboreTest{ray}, tMax);
}

template <class RayTriangleTest>
bool TriangleSoup::closestHit(const Ray& ray, const RayTriangleTest& hitTest, float tMax, LocalHit& hit) const {
    std::size_t nearest = corners_.size();
    float b1 = 0.0f;
    float b2 = 0.0f;
    float tBest = tMax;
    tree_.traverse(ray, tBest, [&](std::uint32_t first, std::uint32_t count, float& tLimit) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            float t, u, v;
            const Corners& c = corners_[i];
            if (hitTest.intersect(c.p0, c.p1, c.p2, tLimit, t, u, v, cullBackfaces_)) {
                tLimit = t;
                nearest = i;
                b1 = u;
                b2 = v;
            }
        }
        return false;
    });
    if (nearest == corners_.size()) {
        return false;
    }
    const Corners& c = corners_[nearest];
    const ShadingRecord& record = shading_[nearest];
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
    return true;
}

template <class RayTriangleTest>
bool TriangleSoup::anyHit(const Ray& ray, const RayTriangleTest& hitTest, float tMax) const {
    bool blocked = false;
    float tLimit = tMax;
    tree_.traverse(ray, tLimit, [&](std::uint32_t first, std::uint32_t count, float& limit) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            float t, u, v;
            const Corners& c = corners_[i];
            if (hitTest.intersect(c.p0, c.p1, c.p2, limit, t, u, v, cullBackfaces_)) {
                blocked = true;
                return true;  // the first occluder ends the search
            }
        }
        return false;
    });
    return blocked;
}

AABB TriangleSoup::localBounds() const {
    return tree_.bounds();
}

}  // namespace tessera
