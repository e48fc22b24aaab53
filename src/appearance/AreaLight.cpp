#include "tessera/appearance/AreaLight.hpp"

#include "tessera/core/OrthonormalBasis.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace tessera {

namespace {

constexpr float pi = 3.14159265358979323846f;

// Rec. 709 luminance: the weight of each channel in an emitter's power.
float luminance(const glm::vec3& c) {
    return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

// The largest float below 1: where a remapped u would round up to 1.
constexpr float belowOne = 0x1.fffffep-1f;

}  // namespace

void AreaLights::add(const Emitter& emitter) {
    const double power = static_cast<double>(emitter.area) * luminance(emitter.radiance);
    if (!(power > 0.0) || !std::isfinite(power)) {
        return;
    }
    emitters_.push_back(emitter);
    cumulativePower_.push_back((cumulativePower_.empty() ? 0.0 : cumulativePower_.back()) + power);
}

void AreaLights::addTriangle(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                             const glm::vec3& radiance) {
    const glm::vec3 edge1 = p1 - p0;
    const glm::vec3 edge2 = p2 - p0;
    const float area = 0.5f * glm::length(glm::cross(edge1, edge2));
    const std::size_t before = emitters_.size();
    add({Shape::triangle, p0, edge1, edge2, radiance, area});
    triangles_ += emitters_.size() - before;
}

void AreaLights::addSphere(const glm::vec3& center, float radius, const glm::vec3& radiance) {
    add({Shape::sphere, center, glm::vec3(radius, 0.0f, 0.0f), glm::vec3(0.0f), radiance, 4.0f * pi * radius * radius});
}

bool AreaLights::sample(const glm::vec3& x, const glm::vec2& u, AreaLightSample& s) const {
    if (emitters_.empty()) {
        return false;
    }
    const double total = cumulativePower_.back();
    const double target = static_cast<double>(u.x) * total;
    const auto found = std::upper_bound(cumulativePower_.begin(), cumulativePower_.end(), target);
    const auto index = static_cast<std::size_t>(
        std::min<std::ptrdiff_t>(found - cumulativePower_.begin(), static_cast<std::ptrdiff_t>(emitters_.size()) - 1));
    const double before = index == 0 ? 0.0 : cumulativePower_[index - 1];
    const double power = cumulativePower_[index] - before;
    const glm::vec2 remapped(std::min(belowOne, static_cast<float>((target - before) / power)), u.y);
    const Emitter& emitter = emitters_[index];
    const bool lit = emitter.shape == Shape::triangle ? sampleTriangle(emitter, x, remapped, s)
                                                      : sampleSphere(emitter, x, remapped, s);
    if (!lit) {
        return false;
    }
    s.irradiance *= static_cast<float>(total / power);  // divided by the probability of this emitter
    return std::isfinite(s.irradiance.x) && std::isfinite(s.irradiance.y) && std::isfinite(s.irradiance.z);
}

bool AreaLights::sampleTriangle(const Emitter& triangle, const glm::vec3& x, const glm::vec2& u,
                                AreaLightSample& s) const {
    const float root = std::sqrt(u.x);
    s.point = triangle.origin + (root * (1.0f - u.y)) * triangle.edge1 + (root * u.y) * triangle.edge2;
    const glm::vec3 toPoint = s.point - x;
    const float distanceSquared = glm::dot(toPoint, toPoint);
    if (!(distanceSquared > 0.0f)) {
        return false;
    }
    s.distance = std::sqrt(distanceSquared);
    s.direction = toPoint / s.distance;
    s.normal = glm::normalize(glm::cross(triangle.edge1, triangle.edge2));
    const float cosLight = -glm::dot(s.normal, s.direction);
    if (!(cosLight > 0.0f)) {
        return false;  // x is behind the emitting side, or in the triangle's plane
    }
    // Uniform by area: pdf = 1 / area.
    s.irradiance = triangle.radiance * (cosLight * triangle.area / distanceSquared);
    return true;
}

bool AreaLights::sampleSphere(const Emitter& sphere, const glm::vec3& x, const glm::vec2& u,
                              AreaLightSample& s) const {
    const float radius = sphere.edge1.x;
    const glm::vec3 toCenter = sphere.origin - x;
    const float centerDistanceSquared = glm::dot(toCenter, toCenter);
    const float sinSquaredMax = radius * radius / centerDistanceSquared;
    if (!(sinSquaredMax < 1.0f)) {
        return false;  // x is inside or on the sphere, which emits outward only
    }
    const float centerDistance = std::sqrt(centerDistanceSquared);
    const glm::vec3 axis = toCenter / centerDistance;
    const float cosMax = std::sqrt(1.0f - sinSquaredMax);
    // 1 - cos(theta_max) written so that it keeps its precision for a small or distant sphere.
    const float oneMinusCosMax = sinSquaredMax / (1.0f + cosMax);
    const float oneMinusCos = u.x * oneMinusCosMax;
    const float cosTheta = 1.0f - oneMinusCos;
    const float sinSquared = std::max(0.0f, oneMinusCos * (2.0f - oneMinusCos));
    const float sinTheta = std::sqrt(sinSquared);
    const float phi = 2.0f * pi * u.y;
    glm::vec3 tangent;
    glm::vec3 bitangent;
    orthonormalBasis(axis, tangent, bitangent);
    s.direction = glm::normalize(sinTheta * std::cos(phi) * tangent + sinTheta * std::sin(phi) * bitangent + cosTheta * axis);
    // The nearer crossing of the sphere along the direction (every direction of the cone meets it;
    // rounding at the cone's rim is clamped onto the tangent point).
    const float halfChord = std::sqrt(std::max(0.0f, radius * radius - centerDistanceSquared * sinSquared));
    s.distance = std::max(0.0f, centerDistance * cosTheta - halfChord);
    s.point = x + s.distance * s.direction;
    s.normal = glm::normalize(s.point - sphere.origin);
    // Uniform over the cone's solid angle 2 pi (1 - cos(theta_max)): Le cos / (d^2 pdf_area) = Le / pdf_solid_angle.
    s.irradiance = sphere.radiance * (2.0f * pi * oneMinusCosMax);
    return s.distance > 0.0f;
}

}  // namespace tessera
