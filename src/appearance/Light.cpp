#include "tessera/appearance/Light.hpp"

namespace tessera {

glm::vec3 PointLight::irradianceAt(float distanceSquared) const {
    return color * (intensity / distanceSquared);
}

}  // namespace tessera
