#include "tessera/core/Transform.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cstddef>

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

namespace tessera {

Transform::Transform(const glm::mat4& worldFromLocal)
    : worldFromLocal_(worldFromLocal),
      localFromWorld_(glm::inverse(worldFromLocal)),
      normalToWorld_(glm::transpose(glm::inverse(glm::mat3(worldFromLocal)))),
      identity_(worldFromLocal == glm::mat4(1.0f)) {}

Transform Transform::fromComponents(const glm::vec3& translate, const glm::vec3& rotateDegrees,
                                    const glm::vec3& scale) {
    glm::mat4 m = glm::translate(glm::mat4(1.0f), translate);
    m = glm::rotate(m, glm::radians(rotateDegrees.z), glm::vec3(0.0f, 0.0f, 1.0f));
    m = glm::rotate(m, glm::radians(rotateDegrees.y), glm::vec3(0.0f, 1.0f, 0.0f));
    m = glm::rotate(m, glm::radians(rotateDegrees.x), glm::vec3(1.0f, 0.0f, 0.0f));
    m = glm::scale(m, scale);
    return Transform(m);
}

// The columns of localFromWorld_ broadcast against one ray at a time: lane k of each SSE2 product
// and sum is row k of pointThrough's or vectorThrough's, with the same operands in the same order,
// (c0 x + c1 y) + (c2 z + c3) and (c0 x + c1 y) + c2 z, so each coordinate has the bits of
// toLocal(). This translation unit has no FMA to fuse them (the baseline ISA; CMakeLists.txt).
// A ray is its six floats, the origin's and then the direction's.
void Transform::toLocal(const Ray* worldRays, std::uint64_t lanes, Ray* localRays) const {
    if (identity_) {
        for (std::uint64_t m = lanes; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            localRays[i] = worldRays[i];
        }
        return;
    }
#if defined(__SSE2__)
    static_assert(sizeof(Ray) == 6 * sizeof(float) && offsetof(Ray, direction) == 3 * sizeof(float),
                  "a ray is the six floats of its origin and direction");
    const __m128 c0 = _mm_loadu_ps(&localFromWorld_[0][0]);
    const __m128 c1 = _mm_loadu_ps(&localFromWorld_[1][0]);
    const __m128 c2 = _mm_loadu_ps(&localFromWorld_[2][0]);
    const __m128 c3 = _mm_loadu_ps(&localFromWorld_[3][0]);
    for (std::uint64_t m = lanes; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        const float* world = reinterpret_cast<const float*>(worldRays + i);
        const __m128 low = _mm_loadu_ps(world);       // origin x, y, z, direction x
        const __m128 high = _mm_loadu_ps(world + 2);  // origin z, direction x, y, z
        const __m128 origin =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, _mm_shuffle_ps(low, low, _MM_SHUFFLE(0, 0, 0, 0))),
                                  _mm_mul_ps(c1, _mm_shuffle_ps(low, low, _MM_SHUFFLE(1, 1, 1, 1)))),
                       _mm_add_ps(_mm_mul_ps(c2, _mm_shuffle_ps(low, low, _MM_SHUFFLE(2, 2, 2, 2))), c3));
        const __m128 direction =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, _mm_shuffle_ps(low, low, _MM_SHUFFLE(3, 3, 3, 3))),
                                  _mm_mul_ps(c1, _mm_shuffle_ps(high, high, _MM_SHUFFLE(2, 2, 2, 2)))),
                       _mm_mul_ps(c2, _mm_shuffle_ps(high, high, _MM_SHUFFLE(3, 3, 3, 3))));
        // Back to six floats: (origin x, y, z, direction x), then (direction y, z).
        const __m128 zx = _mm_shuffle_ps(origin, direction, _MM_SHUFFLE(0, 0, 2, 2));  // oz, oz, dx, dx
        float* local = reinterpret_cast<float*>(localRays + i);
        _mm_storeu_ps(local, _mm_shuffle_ps(origin, zx, _MM_SHUFFLE(2, 0, 1, 0)));
        _mm_storel_pi(reinterpret_cast<__m64*>(local + 4), _mm_shuffle_ps(direction, direction, _MM_SHUFFLE(3, 3, 2, 1)));
    }
#else
    for (std::uint64_t m = lanes; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        localRays[i] = toLocal(worldRays[i]);
    }
#endif
}

namespace {

#if defined(__SSE2__)
// Vec3s k < count (at most four), the k-th at `in` + k * stride bytes, as three registers of their
// x, y and z coordinates (lane k: vec3 k). The lanes from count on are zero and never stored.
// Each of the four rows by its own name, not an array indexed by a loop, so that they stay in
// registers.
__m128 loadRow(const char* in, std::size_t stride, int k, int count) {
    if (k >= count) {
        return _mm_setzero_ps();
    }
    const float* v = reinterpret_cast<const float*>(in + static_cast<std::size_t>(k) * stride);
    return _mm_movelh_ps(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(v)), _mm_load_ss(v + 2));
}

void loadAcross(const char* in, std::size_t stride, int count, __m128& x, __m128& y, __m128& z) {
    __m128 row0 = loadRow(in, stride, 0, count);
    __m128 row1 = loadRow(in, stride, 1, count);
    __m128 row2 = loadRow(in, stride, 2, count);
    __m128 row3 = loadRow(in, stride, 3, count);
    _MM_TRANSPOSE4_PS(row0, row1, row2, row3);
    x = row0;
    y = row1;
    z = row2;
}

void storeRow(__m128 row, int k, int count, glm::vec3* out) {
    if (k < count) {
        float* v = &out[k].x;
        _mm_storel_pi(reinterpret_cast<__m64*>(v), row);
        _mm_store_ss(v + 2, _mm_movehl_ps(row, row));
    }
}

// The inverse of loadAcross: lane k of x, y and z into out[k], for k < count.
void storeAcross(__m128 x, __m128 y, __m128 z, int count, glm::vec3* out) {
    __m128 w = _mm_setzero_ps();
    _MM_TRANSPOSE4_PS(x, y, z, w);
    storeRow(x, 0, count, out);
    storeRow(y, 1, count, out);
    storeRow(z, 2, count, out);
    storeRow(w, 3, count, out);
}

// m times four vec3s across lanes: coordinate r of each is (m[0][r] x + m[1][r] y) + (m[2][r] z +
// m[3][r]) with the translation (pointThrough's order) and (m[0][r] x + m[1][r] y) + m[2][r] z without
// (vectorThrough's), and normalised as glm::normalize does, v * (1 / sqrt((x x + y y) + z z))
// (GLM's compute_dot and compute_inversesqrt): the same operands in the same order as the scalar
// maps, each rounded once (no FMA in this translation unit), so each lane has their bits.
template <bool translate, bool normalize, class Matrix>
void mapAcross(const Matrix& m, const glm::vec3* in, std::size_t stride, int count, glm::vec3* out) {
    // The entries broadcast once (the stores to `out`, floats, could alias the matrix for the
    // compiler, which would then load them again for every four vec3s).
    __m128 entry[4][3];
    for (int column = 0; column < (translate ? 4 : 3); ++column) {
        for (int row = 0; row < 3; ++row) {
            entry[column][row] = _mm_set1_ps(m[column][row]);
        }
    }
    const char* bytes = reinterpret_cast<const char*>(in);
    for (int first = 0; first < count; first += 4) {
        const int n = std::min(4, count - first);
        __m128 x;
        __m128 y;
        __m128 z;
        loadAcross(bytes + static_cast<std::size_t>(first) * stride, stride, n, x, y, z);
        __m128 r[3];
        for (int row = 0; row < 3; ++row) {
            const __m128 xy = _mm_add_ps(_mm_mul_ps(entry[0][row], x), _mm_mul_ps(entry[1][row], y));
            __m128 zw = _mm_mul_ps(entry[2][row], z);
            if constexpr (translate) {
                zw = _mm_add_ps(zw, entry[3][row]);
            }
            r[row] = _mm_add_ps(xy, zw);
        }
        if constexpr (normalize) {
            const __m128 lengthSquared =
                _mm_add_ps(_mm_add_ps(_mm_mul_ps(r[0], r[0]), _mm_mul_ps(r[1], r[1])), _mm_mul_ps(r[2], r[2]));
            const __m128 inverseLength = _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(lengthSquared));
            for (__m128& coordinate : r) {
                coordinate = _mm_mul_ps(coordinate, inverseLength);
            }
        }
        storeAcross(r[0], r[1], r[2], n, out + first);
    }
}
#endif

// The vec3 k of a structure array's field (Transform::pointsToWorld).
const glm::vec3& strided(const glm::vec3* in, std::size_t stride, int k) {
    return *reinterpret_cast<const glm::vec3*>(reinterpret_cast<const char*>(in) + static_cast<std::size_t>(k) * stride);
}

// The body of Transform's three packet maps: `count` vec3s through m across lanes (mapAcross) where
// the build has SSE2 and the transform is not the identity, otherwise each through `one`, the
// scalar map whose bits mapAcross gives.
template <bool translate, bool normalize, class Matrix, class One>
void mapEach([[maybe_unused]] bool identity, [[maybe_unused]] const Matrix& m, One&& one, const glm::vec3* in,
             std::size_t stride, int count, glm::vec3* out) {
#if defined(__SSE2__)
    if (!identity) {
        mapAcross<translate, normalize>(m, in, stride, count, out);
        return;
    }
#endif
    for (int k = 0; k < count; ++k) {
        out[k] = one(strided(in, stride, k));
    }
}

}  // namespace

void Transform::pointsToWorld(const glm::vec3* in, std::size_t inStride, int count, glm::vec3* out) const {
    mapEach<true, false>(identity_, worldFromLocal_, [this](const glm::vec3& p) { return pointToWorld(p); }, in,
                         inStride, count, out);
}

void Transform::vectorsToWorld(const glm::vec3* in, std::size_t inStride, int count, glm::vec3* out) const {
    mapEach<false, false>(identity_, worldFromLocal_, [this](const glm::vec3& v) { return vectorToWorld(v); }, in,
                          inStride, count, out);
}

void Transform::normalsToWorld(const glm::vec3* in, std::size_t inStride, int count, glm::vec3* out) const {
    mapEach<false, true>(identity_, normalToWorld_, [this](const glm::vec3& n) { return normalToWorld(n); }, in,
                         inStride, count, out);
}

AABB Transform::boundsToWorld(const AABB& localBounds) const {
    if (identity_ || !localBounds.bounded()) {
        return localBounds;
    }
    AABB world;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p((corner & 1) ? localBounds.max.x : localBounds.min.x,
                          (corner & 2) ? localBounds.max.y : localBounds.min.y,
                          (corner & 4) ? localBounds.max.z : localBounds.min.z);
        world.grow(pointToWorld(p));
    }
    return world;
}

}  // namespace tessera
