#pragma once

#include "tessera/core/Ray.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <utility>

namespace tessera {

// One triangle of a soup: positions, per-vertex normals and uvs, and an index into the soup's
// material table (the report's layout).
struct Triangle {
    glm::vec3 p[3];
    glm::vec3 n[3];
    glm::vec2 uv[3];
    int materialIndex = 0;

    glm::vec3 geometricNormal() const;  // (p1 - p0) x (p2 - p0), not normalized
    glm::vec3 centroid() const { return (p[0] + p[1] + p[2]) * (1.0f / 3.0f); }
};

// Möller and Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection", JGT 2(1).
// Returns true for a hit with 0 < t < tMax, giving t and the barycentrics (b1, b2) of p1 and p2.
// A ray in the triangle's plane (determinant exactly zero) and a degenerate triangle never hit.
// With cullBackfaces, neither does a ray arriving at the back, where (p1 - p0) x (p2 - p0) points
// away from the ray's origin side (the determinant is then negative).
inline bool intersectMollerTrumbore(const Ray& ray, const glm::vec3& p0, const glm::vec3& p1,
                                    const glm::vec3& p2, float tMax, float& t, float& b1, float& b2,
                                    bool cullBackfaces = false) {
    const glm::vec3 edge1 = p1 - p0;
    const glm::vec3 edge2 = p2 - p0;
    const glm::vec3 pvec = glm::cross(ray.direction, edge2);
    const float determinant = glm::dot(edge1, pvec);
    if (determinant == 0.0f || (cullBackfaces && determinant < 0.0f)) {
        return false;  // in the triangle's plane, no area, or a culled back face
    }
    // The tests run on u, v and t scaled by |determinant|, so that the one division happens only for
    // a ray that hits.
    const float sign = std::copysign(1.0f, determinant);
    const float scale = std::fabs(determinant);
    const glm::vec3 tvec = ray.origin - p0;
    const float u = glm::dot(tvec, pvec) * sign;
    if (u < 0.0f || u > scale) {
        return false;
    }
    const glm::vec3 qvec = glm::cross(tvec, edge1);
    const float v = glm::dot(ray.direction, qvec) * sign;
    if (v < 0.0f || u + v > scale) {
        return false;
    }
    const float distance = glm::dot(edge2, qvec) * sign;
    if (!(distance > 0.0f && distance < tMax * scale)) {
        return false;
    }
    const float inverse = 1.0f / scale;
    t = distance * inverse;
    if (!(t < tMax)) {
        return false;  // rounding of the scaled comparison
    }
    b1 = u * inverse;
    b2 = v * inverse;
    return true;
}

// Woop, Benthin and Wald 2013, "Watertight Ray/Triangle Intersection", JCGT 2(1): the triangle is
// sheared into the ray's space, where the ray runs along +z from the origin, and the three 2D edge
// functions decide the hit. Each edge function depends only on its edge's two vertices, computed
// the same way for both triangles that share the edge, so a ray through an edge or a vertex hits at
// least one of the triangles around it: closed meshes have no cracks. Where an edge function is
// exactly zero the three are recomputed in double precision, as the paper recommends, so that the
// sign of the tie is exact.
// The ray data each test needs is computed once per ray.
class WatertightRay {
public:
    explicit WatertightRay(const Ray& ray) {
        // kz: the dimension where the direction is largest in magnitude; kx, ky the other two, swapped
        // when d[kz] < 0 so that the winding (and with it the sign of the edge functions) is kept.
        const glm::vec3 magnitude = glm::abs(ray.direction);
        kz_ = magnitude.x > magnitude.y ? (magnitude.x > magnitude.z ? 0 : 2) : (magnitude.y > magnitude.z ? 1 : 2);
        kx_ = kz_ == 2 ? 0 : kz_ + 1;
        ky_ = kx_ == 2 ? 0 : kx_ + 1;
        if (ray.direction[kz_] < 0.0f) {
            std::swap(kx_, ky_);
        }
        shearX_ = ray.direction[kx_] / ray.direction[kz_];
        shearY_ = ray.direction[ky_] / ray.direction[kz_];
        shearZ_ = 1.0f / ray.direction[kz_];
        originX_ = ray.origin[kx_];
        originY_ = ray.origin[ky_];
        originZ_ = ray.origin[kz_];
    }

    // Returns true for a hit with 0 < t < tMax, giving t and the barycentrics (b1, b2) of p1 and p2.
    // Degenerate triangles and rays in the triangle's plane never hit. With cullBackfaces, a ray
    // arriving at the back ((p1 - p0) x (p2 - p0) pointing away from its origin side) never hits.
    bool intersect(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, float tMax, float& t, float& b1,
                   float& b2, bool cullBackfaces = false) const {
        // The corners relative to the origin, in the permuted axes. The components are read through
        // pointers (glm's vec3::operator[] is a switch on the index, which the compiler cannot turn
        // into one load); the arithmetic is the paper's, operation for operation.
        const float* const q0 = glm::value_ptr(p0);
        const float* const q1 = glm::value_ptr(p1);
        const float* const q2 = glm::value_ptr(p2);
        const float az = q0[kz_] - originZ_;
        const float bz = q1[kz_] - originZ_;
        const float cz = q2[kz_] - originZ_;
        const float ax = (q0[kx_] - originX_) - shearX_ * az;
        const float ay = (q0[ky_] - originY_) - shearY_ * az;
        const float bx = (q1[kx_] - originX_) - shearX_ * bz;
        const float by = (q1[ky_] - originY_) - shearY_ * bz;
        const float cx = (q2[kx_] - originX_) - shearX_ * cz;
        const float cy = (q2[ky_] - originY_) - shearY_ * cz;
        // Edge functions; u weighs p0 (edge p1 p2), v weighs p1, w weighs p2.
        float u = cx * by - cy * bx;
        float v = ax * cy - ay * cx;
        float w = bx * ay - by * ax;
        if (u == 0.0f || v == 0.0f || w == 0.0f) {
            u = static_cast<float>(static_cast<double>(cx) * by - static_cast<double>(cy) * bx);
            v = static_cast<float>(static_cast<double>(ax) * cy - static_cast<double>(ay) * cx);
            w = static_cast<float>(static_cast<double>(bx) * ay - static_cast<double>(by) * ax);
        }
        // A front face (the ray against (p1 - p0) x (p2 - p0)) has all three positive in this frame.
        const bool anyNegative = u < 0.0f || v < 0.0f || w < 0.0f;
        const bool anyPositive = u > 0.0f || v > 0.0f || w > 0.0f;
        if ((anyNegative && anyPositive) || (cullBackfaces && anyNegative)) {
            return false;
        }
        const float determinant = u + v + w;
        if (determinant == 0.0f) {
            return false;
        }
        // t * determinant: a hit behind the origin (opposite signs) is rejected before the division.
        // Whether t < tMax is decided on t itself, not on t * determinant against tMax * determinant
        // (the paper's early out, whose rounding can reject a triangle whose t is below tMax by an
        // ULP): so the closest of a set of triangles is found whatever order a walk tests them in
        // (the binary tree, the wide tree's blocks of four), up to triangles of exactly equal t.
        const float scaledT = shearZ_ * (u * az + v * bz + w * cz);
        if (determinant < 0.0f ? scaledT >= 0.0f : scaledT <= 0.0f) {
            return false;
        }
        const float inverse = 1.0f / determinant;
        t = scaledT * inverse;
        if (!(t > 0.0f && t < tMax)) {
            return false;
        }
        b1 = v * inverse;
        b2 = w * inverse;
        return true;
    }

    // The ray's frame, for the four-lane form of the test (TriangleBlock.hpp): the permuted axes,
    // the shear constants and the origin's coordinates along kx, ky, kz.
    int kx() const { return kx_; }
    int ky() const { return ky_; }
    int kz() const { return kz_; }
    float shearX() const { return shearX_; }
    float shearY() const { return shearY_; }
    float shearZ() const { return shearZ_; }
    float originX() const { return originX_; }
    float originY() const { return originY_; }
    float originZ() const { return originZ_; }

private:
    int kx_ = 0;
    int ky_ = 1;
    int kz_ = 2;
    float shearX_ = 0.0f;
    float shearY_ = 0.0f;
    float shearZ_ = 1.0f;
    float originX_ = 0.0f;  // the origin's coordinates along kx, ky, kz
    float originY_ = 0.0f;
    float originZ_ = 0.0f;
};

// The one-shot form, for tests and callers with a single triangle.
inline bool intersectWatertight(const Ray& ray, const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                                float tMax, float& t, float& b1, float& b2, bool cullBackfaces = false) {
    return WatertightRay(ray).intersect(p0, p1, p2, tMax, t, b1, b2, cullBackfaces);
}

// Which ray/triangle test a mesh uses: watertight (the default) or the report's Möller-Trumbore,
// kept so that the bench can show what watertightness costs.
enum class TriangleTest { watertight, mollerTrumbore };

}  // namespace tessera
