#pragma once

#include "tessera/core/Ray.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <string>

namespace tessera {

struct CameraSettings {
    glm::vec3 eye{0.0f, 0.0f, 5.0f};
    glm::vec3 lookAt{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovDegrees = 45.0f;  // vertical field of view, in (0, 180)
};

// What breaks the Camera contract below, if anything: `key` names the setting as scene files do
// ("look_at", "up", "fov") and `problem` says what is wrong with it. Both are empty for a usable
// camera. The scene loader checks the file's camera with it, and an animation every frame's.
struct CameraDefect {
    std::string key;
    std::string problem;
    explicit operator bool() const { return !key.empty(); }
};
CameraDefect findCameraDefect(const CameraSettings& camera);

// A pinhole camera. For an image W x H and a sample point (sx, sy) in pixel units (x to the right,
// y downward from the top row), with a = W / H and h = tan(fov / 2):
//   direction = normalize((2 sx / W - 1) a h right + (1 - 2 sy / H) h up + forward)
// where forward = normalize(lookAt - eye), right = normalize(forward x up), up = right x forward.
// Pixel (x, y) has its center at (x + 0.5, y + 0.5).
class Camera {
public:
    // Contract: eye != lookAt, up not parallel to the view direction, fov in (0, 180), W, H > 0
    // (SceneLoader checks these and reports them as input errors).
    Camera(const CameraSettings& settings, int width, int height);

    Ray generateRay(float sx, float sy) const;
    // generateRay(positions[k].x, positions[k].y) into rays[k] for k in [0, count), bit for bit,
    // computed for many positions at once (a packet's camera rays).
    void generateRays(const glm::vec2* positions, int count, Ray* rays) const;
    const glm::vec3& forward() const { return forward_; }
    const glm::vec3& right() const { return right_; }
    const glm::vec3& up() const { return up_; }

private:
    glm::vec3 eye_;
    glm::vec3 forward_;
    glm::vec3 right_;
    glm::vec3 up_;
    float halfHeight_;  // h = tan(fov / 2)
    float aspect_;      // a = W / H
    float width_;
    float height_;
};

}  // namespace tessera
