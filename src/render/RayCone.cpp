#include "tessera/render/RayCone.hpp"

#include <glm/trigonometric.hpp>

#include <cmath>

namespace tessera {

RayCone cameraRayCone(const CameraSettings& camera, int imageHeight, int samplesPerSide) {
    const double halfHeight = std::tan(static_cast<double>(glm::radians(camera.fovDegrees)) / 2.0);
    const double pixelSpread = std::atan(2.0 * halfHeight / static_cast<double>(imageHeight));
    return {0.0f, static_cast<float>(pixelSpread / static_cast<double>(samplesPerSide))};
}

}  // namespace tessera
