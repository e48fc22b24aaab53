#pragma once

#include <glm/vec3.hpp>

namespace tessera {

// An isotropic point light. The irradiance it gives a surface facing it at distance d is
// color * intensity / d^2 (inverse-square falloff).
struct PointLight {
    glm::vec3 position{0.0f};
    glm::vec3 color{1.0f};
    float intensity = 1.0f;

    // Irradiance on a surface facing the light at squared distance d^2 > 0.
    glm::vec3 irradianceAt(float distanceSquared) const;
};

}  // namespace tessera
