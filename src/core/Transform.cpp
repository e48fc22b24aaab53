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

// Four rays at a time, one coordinate of the four in each lane of a register: the 24 floats of
// rays 4g to 4g + 3 (each ray its origin's three and then its direction's) are transposed into six
// registers (origin x, y, z, direction x, y, z), and lane k of row r is (m0r x + m1r y) + (m2r z +
// m3r) for the origin and (m0r x + m1r y) + m2r z for the direction (m: localFromWorld_, m[c][r]
// broadcast), pointThrough's and vectorThrough's operands in their order, each rounded once: this
// translation unit has no FMA to fuse them (the baseline ISA; CMakeLists.txt). So every lane has
// the bits of toLocal(). Mapping the rays of a group outside `lanes` too costs nothing more than
// picking them out, and a packet's active lanes are nearly all of its 64 (Cornell-Water: about 61).
void Transform::toLocal(const Ray* worldRays, std::uint64_t lanes, Ray* localRays) const {
    constexpr std::uint64_t group = 0xF;  // the four lanes of a group
    if (identity_) {
        for (std::uint64_t m = lanes; m != 0;) {
            const int first = __builtin_ctzll(m) & ~3;
            m &= ~(group << first);
            std::copy(worldRays + first, worldRays + first + 4, localRays + first);
        }
        return;
    }
#if defined(__SSE2__)
    static_assert(sizeof(Ray) == 6 * sizeof(float) && offsetof(Ray, direction) == 3 * sizeof(float),
                  "a ray is the six floats of its origin and direction");
    __m128 entry[4][3];
    for (int column = 0; column < 4; ++column) {
        for (int row = 0; row < 3; ++row) {
            entry[column][row] = _mm_set1_ps(localFromWorld_[column][row]);
        }
    }
    for (std::uint64_t m = lanes; m != 0;) {
        const int first = __builtin_ctzll(m) & ~3;
        m &= ~(group << first);
        const float* world = reinterpret_cast<const float*>(worldRays + first);
        // Rays a, b, c, d: r0 = (oax oay oaz dax), r1 = (day daz obx oby), r2 = (obz dbx dby dbz),
        // and r3, r4, r5 the same of c and d.
        const __m128 r0 = _mm_loadu_ps(world);
        const __m128 r1 = _mm_loadu_ps(world + 4);
        const __m128 r2 = _mm_loadu_ps(world + 8);
        const __m128 r3 = _mm_loadu_ps(world + 12);
        const __m128 r4 = _mm_loadu_ps(world + 16);
        const __m128 r5 = _mm_loadu_ps(world + 20);
        const __m128 xyAb = _mm_shuffle_ps(r0, r1, _MM_SHUFFLE(3, 2, 1, 0));  // oax oay obx oby
        const __m128 xyCd = _mm_shuffle_ps(r3, r4, _MM_SHUFFLE(3, 2, 1, 0));
        const __m128 zxAb = _mm_shuffle_ps(r0, r2, _MM_SHUFFLE(1, 0, 3, 2));  // oaz dax obz dbx
        const __m128 zxCd = _mm_shuffle_ps(r3, r5, _MM_SHUFFLE(1, 0, 3, 2));
        const __m128 yzAb = _mm_shuffle_ps(r1, r2, _MM_SHUFFLE(3, 2, 1, 0));  // day daz dby dbz
        const __m128 yzCd = _mm_shuffle_ps(r4, r5, _MM_SHUFFLE(3, 2, 1, 0));
        const __m128 in[6] = {_mm_shuffle_ps(xyAb, xyCd, _MM_SHUFFLE(2, 0, 2, 0)),   // origin x
                              _mm_shuffle_ps(xyAb, xyCd, _MM_SHUFFLE(3, 1, 3, 1)),   // origin y
                              _mm_shuffle_ps(zxAb, zxCd, _MM_SHUFFLE(2, 0, 2, 0)),   // origin z
                              _mm_shuffle_ps(zxAb, zxCd, _MM_SHUFFLE(3, 1, 3, 1)),   // direction x
                              _mm_shuffle_ps(yzAb, yzCd, _MM_SHUFFLE(2, 0, 2, 0)),   // direction y
                              _mm_shuffle_ps(yzAb, yzCd, _MM_SHUFFLE(3, 1, 3, 1))};  // direction z
        __m128 out[6];
        for (int row = 0; row < 3; ++row) {
            out[row] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(entry[0][row], in[0]), _mm_mul_ps(entry[1][row], in[1])),
                                  _mm_add_ps(_mm_mul_ps(entry[2][row], in[2]), entry[3][row]));
            out[3 + row] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(entry[0][row], in[3]), _mm_mul_ps(entry[1][row], in[4])),
                                      _mm_mul_ps(entry[2][row], in[5]));
        }
        // The transpose back: pairs of coordinates of rays a, b and of c, d, then the six rows.
        const __m128 xyAbOut = _mm_unpacklo_ps(out[0], out[1]);
        const __m128 xyCdOut = _mm_unpackhi_ps(out[0], out[1]);
        const __m128 zxAbOut = _mm_unpacklo_ps(out[2], out[3]);
        const __m128 zxCdOut = _mm_unpackhi_ps(out[2], out[3]);
        const __m128 yzAbOut = _mm_unpacklo_ps(out[4], out[5]);
        const __m128 yzCdOut = _mm_unpackhi_ps(out[4], out[5]);
        float* local = reinterpret_cast<float*>(localRays + first);
        _mm_storeu_ps(local, _mm_shuffle_ps(xyAbOut, zxAbOut, _MM_SHUFFLE(1, 0, 1, 0)));
        _mm_storeu_ps(local + 4, _mm_shuffle_ps(yzAbOut, xyAbOut, _MM_SHUFFLE(3, 2, 1, 0)));
        _mm_storeu_ps(local + 8, _mm_shuffle_ps(zxAbOut, yzAbOut, _MM_SHUFFLE(3, 2, 3, 2)));
        _mm_storeu_ps(local + 12, _mm_shuffle_ps(xyCdOut, zxCdOut, _MM_SHUFFLE(1, 0, 1, 0)));
        _mm_storeu_ps(local + 16, _mm_shuffle_ps(yzCdOut, xyCdOut, _MM_SHUFFLE(3, 2, 1, 0)));
        _mm_storeu_ps(local + 20, _mm_shuffle_ps(zxCdOut, yzCdOut, _MM_SHUFFLE(3, 2, 3, 2)));
    }
#else
    for (std::uint64_t m = lanes; m != 0;) {
        const int first = __builtin_ctzll(m) & ~3;
        m &= ~(group << first);
        for (int i = first; i < first + 4; ++i) {
            localRays[i] = toLocal(worldRays[i]);
        }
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
