#include "tessera/core/Transform.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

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
