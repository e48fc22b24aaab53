#include "tessera/scene/Camera.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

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

}  // namespace tessera
