#include "tessera/appearance/Material.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace tessera {

float blinnPhongExponent(float roughness) {
    const float r = roughness > 0.0f ? std::min(roughness, 1.0f) : 0.0f;  // NaN reads as 0
    const float r4 = (r * r) * (r * r);
    // 2 / r4 - 2 >= maxShininess exactly when r4 <= 2 / (maxShininess + 2); testing first keeps the
    // division finite (r4 = 0 would give infinity).
    if (r4 <= 2.0f / (maxShininess + 2.0f)) {
        return maxShininess;
    }
    return std::max(0.0f, 2.0f / r4 - 2.0f);
}

glm::vec3 reflect(const glm::vec3& incident, const glm::vec3& normal) {
    return incident - 2.0f * glm::dot(incident, normal) * normal;
}

bool refract(const glm::vec3& incident, const glm::vec3& normal, float eta, glm::vec3& refracted) {
    const float cosIncident = -glm::dot(incident, normal);
    const float sinSquaredTransmitted = eta * eta * (1.0f - cosIncident * cosIncident);
    if (sinSquaredTransmitted >= 1.0f) {
        return false;
    }
    const float cosTransmitted = std::sqrt(1.0f - sinSquaredTransmitted);
    refracted = glm::normalize(eta * incident + (eta * cosIncident - cosTransmitted) * normal);
    return true;
}

float fresnelDielectric(float cosIncident, float eta) {
    if (eta == 1.0f) {
        return 0.0f;  // no interface: the formulas below would leave a rounding residue
    }
    const float sinSquaredTransmitted = eta * eta * (1.0f - cosIncident * cosIncident);
    if (sinSquaredTransmitted >= 1.0f) {
        return 1.0f;
    }
    const float cosTransmitted = std::sqrt(1.0f - sinSquaredTransmitted);
    // Amplitude ratios for light polarized perpendicular (s) and parallel (p) to the plane of
    // incidence, with eta = n_from / n_to (Hecht, "Optics", sec. 4.6).
    const float rs = (eta * cosIncident - cosTransmitted) / (eta * cosIncident + cosTransmitted);
    const float rp = (cosIncident - eta * cosTransmitted) / (cosIncident + eta * cosTransmitted);
    return 0.5f * (rs * rs + rp * rp);
}

}  // namespace tessera
