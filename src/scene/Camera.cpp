#include "tessera/scene/Camera.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <emmintrin.h>

#include <algorithm>
#include <cmath>

namespace tessera {

CameraDefect findCameraDefect(const CameraSettings& camera) {
    const glm::vec3 view = camera.lookAt - camera.eye;
    if (!(glm::dot(view, view) > 0.0f)) {
        return {"look_at", "must differ from eye"};
    }
    if (!(glm::dot(camera.up, camera.up) > 0.0f)) {
        return {"up", "must not be zero"};
    }
    // The sine of the angle between view and up; below 1e-6 (2e-4 degrees) the camera's right axis
    // is lost to float rounding and the image orientation is undefined.
    if (!(glm::length(glm::cross(glm::normalize(view), glm::normalize(camera.up))) > 1e-6f)) {
        return {"up", "is parallel to the view direction (look_at - eye); choose an up that is not"};
    }
    if (!(camera.fovDegrees > 0.0f && camera.fovDegrees < 180.0f)) {
        return {"fov", "must be in (0, 180)"};
    }
    return {};
}

Camera::Camera(const CameraSettings& settings, int width, int height)
    : eye_(settings.eye),
      forward_(glm::normalize(settings.lookAt - settings.eye)),
      right_(glm::normalize(glm::cross(forward_, settings.up))),
      up_(glm::cross(right_, forward_)),
      halfHeight_(std::tan(glm::radians(settings.fovDegrees) * 0.5f)),
      aspect_(static_cast<float>(width) / static_cast<float>(height)),
      width_(static_cast<float>(width)),
      height_(static_cast<float>(height)) {}

Ray Camera::generateRay(float sx, float sy) const {
    const float x = (2.0f * sx / width_ - 1.0f) * aspect_ * halfHeight_;
    const float y = (1.0f - 2.0f * sy / height_) * halfHeight_;
    return {eye_, glm::normalize(x * right_ + y * up_ + forward_)};
}

// The packed loads below read two positions as four floats.
static_assert(sizeof(glm::vec2) == 2 * sizeof(float), "glm::vec2 must be two packed floats");

void Camera::generateRays(const glm::vec2* positions, int count, Ray* rays) const {
    // Four positions at a time in SSE registers (every x86-64 has SSE2): generateRay's operations
    // in its order (glm::normalize is v * (1 / sqrt(dot(v, v))), the dot product (x x + y y) + z z),
    // each packed instruction the scalar one in every lane, so the bits are generateRay's.
    constexpr int lanes = 4;
    const auto broadcast = [](float value) { return _mm_set1_ps(value); };
    const __m128 two = broadcast(2.0f), one = broadcast(1.0f);
    const __m128 width = broadcast(width_), height = broadcast(height_);
    const __m128 aspect = broadcast(aspect_), halfHeight = broadcast(halfHeight_);
    const __m128 right[3] = {broadcast(right_.x), broadcast(right_.y), broadcast(right_.z)};
    const __m128 up[3] = {broadcast(up_.x), broadcast(up_.y), broadcast(up_.z)};
    const __m128 forward[3] = {broadcast(forward_.x), broadcast(forward_.y), broadcast(forward_.z)};
    for (int first = 0; first < count; first += lanes) {
        const int n = std::min(lanes, count - first);
        __m128 sx, sy;
        if (n == lanes) {
            // Four whole positions (x, y pairs, glm::vec2 holding two packed floats): two loads,
            // their x and their y apart.
            const __m128 low = _mm_loadu_ps(&positions[first].x);
            const __m128 high = _mm_loadu_ps(&positions[first + 2].x);
            sx = _mm_shuffle_ps(low, high, _MM_SHUFFLE(2, 0, 2, 0));
            sy = _mm_shuffle_ps(low, high, _MM_SHUFFLE(3, 1, 3, 1));
        } else {
            alignas(16) float xs[lanes] = {}, ys[lanes] = {};
            for (int k = 0; k < n; ++k) {
                xs[k] = positions[first + k].x;
                ys[k] = positions[first + k].y;
            }
            sx = _mm_load_ps(xs);
            sy = _mm_load_ps(ys);
        }
        const __m128 x = _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(_mm_div_ps(_mm_mul_ps(two, sx), width), one), aspect), halfHeight);
        const __m128 y = _mm_mul_ps(_mm_sub_ps(one, _mm_div_ps(_mm_mul_ps(two, sy), height)), halfHeight);
        __m128 v[3];
        for (int axis = 0; axis < 3; ++axis) {
            v[axis] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, right[axis]), _mm_mul_ps(y, up[axis])), forward[axis]);
        }
        const __m128 squared =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(v[0], v[0]), _mm_mul_ps(v[1], v[1])), _mm_mul_ps(v[2], v[2]));
        const __m128 inverseLength = _mm_div_ps(one, _mm_sqrt_ps(squared));
        alignas(16) float d[3][lanes];
        for (int axis = 0; axis < 3; ++axis) {
            _mm_store_ps(d[axis], _mm_mul_ps(v[axis], inverseLength));
        }
        for (int k = 0; k < n; ++k) {
            rays[first + k] = {eye_, {d[0][k], d[1][k], d[2][k]}};
        }
    }
}

}  // namespace tessera
