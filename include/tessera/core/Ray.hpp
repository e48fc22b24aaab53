#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tessera {

// A ray origin + t * direction. In world space the direction has unit length; in an object's local
// space it is the world direction carried through the inverse transform and is NOT renormalized, so
// that a hit distance t means the same point in both spaces.
struct Ray {
    glm::vec3 origin{0.0f};
    glm::vec3 direction{0.0f, 0.0f, 1.0f};

    glm::vec3 at(float t) const { return origin + t * direction; }
};

// Moves a surface point off the surface so that a ray leaving from it cannot hit that surface again.
// Wächter and Binder 2019, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems,
// ch. 6: each coordinate is pushed along the normal by a fixed number of float ULPs of itself, which
// covers the rounding of a hit point computed to a few ULPs (tessera's are: interpolated on
// triangles, re-projected onto spheres, planes and cones); a coordinate too close to zero for ULPs to
// mean anything is pushed by a tiny fraction of the scene's size instead. The paper fixes that
// fraction for scenes of unit size; here it is relative to `sceneScale`, so a scene shrunk to 1e-4
// gets the same offsets, relative to itself, as one of unit size.
// Contract: `normal` has unit length and points to the side the new ray leaves toward; sceneScale > 0
// is the extent of the scene's geometry (Scene::scale()).
inline glm::vec3 offsetRayOrigin(const glm::vec3& point, const glm::vec3& normal, float sceneScale = 1.0f);

// The origin for a ray that leaves `point` in `direction`, offset to the side of `geometricNormal`
// that the direction points into.
inline glm::vec3 offsetRayOriginToward(const glm::vec3& point, const glm::vec3& geometricNormal,
                                       const glm::vec3& direction, float sceneScale = 1.0f);

// The two above are inline: the renderer calls them for every hit it shades, and out of line
// (src/core/Ray.cpp until 2026-12-25) they were 66.5 M of scenes/default.json's 1,230.0 M
// instructions at 200 x 200 (docs/performance.md, "The analytic shapes in packets").
namespace rayoffset {

inline std::int32_t floatBits(float value) {
    std::int32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return bits;
}

inline float bitsToFloat(std::int32_t bits) {
    float value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
}

// The constants of Wächter and Binder's Listing 6-1, for a scene of unit size: below `originRegion`
// in magnitude a coordinate has too few significant ULPs, so it moves by `floatScale` * normal
// instead; elsewhere it moves by `intScale` * normal ULPs of itself. The paper's intScale of 256
// allows for hit points computed as o + t d; tessera's hit points are projected back onto their
// surfaces (or interpolated from a triangle's corners), to a few ULPs, and 256 ULPs at coordinates
// near 1e5 are 2 world units, more than the objects of a unit-size scene placed there. 32 ULPs is the
// smallest power of two with which tests/geometry/StabilityTest.cpp finds no self-hit on any primitive, also
// under transforms (with 16, rays starting just inside a cone hit its side again: the cone's
// quadratic classifies a point a few ULPs inside less precisely than its hit points are placed).
// It still moves coordinates near 1e5 by 0.25 units, which is why a unit-size scene translated
// there loses some contact-shadow pixels (see that test).
constexpr float originRegion = 1.0f / 32.0f;
constexpr float floatScale = 1.0f / 65536.0f;
constexpr float intScale = 32.0f;

#if defined(__SSE2__)
// offsetRayOrigin on the three coordinates at once, one per lane of an SSE2 register (the fourth lane
// is carried along and dropped), with the scalar form's every operation in the same order, so the
// same bits for every input on which the scalar form is defined (tests/core/RayOffsetTest.cpp keeps
// the scalar form and compares):
// - cvttps2dq truncates toward zero, as static_cast<std::int32_t> does (cvttss2si). The two would
//   differ only where |intScale * n| >= 2^31, which both turn into 0x80000000 and C++ leaves
//   undefined; with |n| <= 1 the product is at most 32 in magnitude, so it never arises.
// - `coordinate < 0 ? -ulps : ulps` is (ulps ^ m) - m with m the all-ones mask of cmpltps, which is
//   false for -0 and NaN as `<` is; the integer add on the float's bits wraps, where the scalar
//   int add is defined only without overflow (it cannot overflow for a coordinate outside
//   originRegion * sceneScale unless that threshold is below 32 subnormal ULPs, sceneScale < ~1e-42).
// - fabs clears the sign bit (andnot), and the two results are selected bit by bit (and/andnot/or).
// - floatScale * sceneScale is rounded once in a scalar register before the lanes' product, as the
//   scalar form's left-to-right (floatScale * sceneScale) * n; nothing here is fused (baseline x86-64
//   has no FMA, and the AVX-512 kernel's file, which has, is compiled with -ffp-contract=off).
inline __m128 offsetLanes(__m128 point, __m128 normal, float sceneScale) {
    const __m128i ulps = _mm_cvttps_epi32(_mm_mul_ps(_mm_set1_ps(intScale), normal));
    const __m128i negative = _mm_castps_si128(_mm_cmplt_ps(point, _mm_setzero_ps()));
    const __m128i signedUlps = _mm_sub_epi32(_mm_xor_si128(ulps, negative), negative);
    const __m128 byUlps = _mm_castsi128_ps(_mm_add_epi32(_mm_castps_si128(point), signedUlps));
    const __m128 byFraction = _mm_add_ps(point, _mm_mul_ps(_mm_set1_ps(floatScale * sceneScale), normal));
    const __m128 magnitude = _mm_andnot_ps(_mm_set1_ps(-0.0f), point);
    const __m128 nearZero = _mm_cmplt_ps(magnitude, _mm_set1_ps(originRegion * sceneScale));
    return _mm_or_ps(_mm_and_ps(nearZero, byFraction), _mm_andnot_ps(nearZero, byUlps));
}

inline __m128 lanesOf(const glm::vec3& v) { return _mm_setr_ps(v.x, v.y, v.z, 0.0f); }

inline glm::vec3 vec3Of(__m128 lanes) {
    alignas(16) float values[4];
    _mm_store_ps(values, lanes);
    return {values[0], values[1], values[2]};
}
#else
inline float offsetCoordinate(float coordinate, float normalComponent, float sceneScale) {
    const auto ulps = static_cast<std::int32_t>(intScale * normalComponent);
    // The add wraps as unsigned: for -0 with a negative normal component (and the negative subnormals
    // nearest 0 with a positive one) the signed sum would overflow, in the branch the select below
    // discards; the register form above adds its lanes the same wrapping way.
    const auto step = static_cast<std::uint32_t>(coordinate < 0.0f ? -ulps : ulps);
    const float byUlps =
        bitsToFloat(static_cast<std::int32_t>(static_cast<std::uint32_t>(floatBits(coordinate)) + step));
    return std::fabs(coordinate) < originRegion * sceneScale ? coordinate + floatScale * sceneScale * normalComponent
                                                             : byUlps;
}
#endif

}  // namespace rayoffset

#if defined(__SSE2__)
inline glm::vec3 offsetRayOrigin(const glm::vec3& point, const glm::vec3& normal, float sceneScale) {
    return rayoffset::vec3Of(
        rayoffset::offsetLanes(rayoffset::lanesOf(point), rayoffset::lanesOf(normal), sceneScale));
}

// The flip to the direction's side is the sign bit of every lane (the bits of -geometricNormal).
inline glm::vec3 offsetRayOriginToward(const glm::vec3& point, const glm::vec3& geometricNormal,
                                       const glm::vec3& direction, float sceneScale) {
    const __m128 flip = glm::dot(direction, geometricNormal) < 0.0f ? _mm_set1_ps(-0.0f) : _mm_setzero_ps();
    return rayoffset::vec3Of(rayoffset::offsetLanes(
        rayoffset::lanesOf(point), _mm_xor_ps(rayoffset::lanesOf(geometricNormal), flip), sceneScale));
}
#else
inline glm::vec3 offsetRayOrigin(const glm::vec3& point, const glm::vec3& normal, float sceneScale) {
    return {rayoffset::offsetCoordinate(point.x, normal.x, sceneScale),
            rayoffset::offsetCoordinate(point.y, normal.y, sceneScale),
            rayoffset::offsetCoordinate(point.z, normal.z, sceneScale)};
}

inline glm::vec3 offsetRayOriginToward(const glm::vec3& point, const glm::vec3& geometricNormal,
                                       const glm::vec3& direction, float sceneScale) {
    return offsetRayOrigin(point, glm::dot(direction, geometricNormal) < 0.0f ? -geometricNormal : geometricNormal,
                           sceneScale);
}
#endif

}  // namespace tessera
