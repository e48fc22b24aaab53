#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <vector>

namespace tessera {

// One point drawn on an area light for a shading point x.
struct AreaLightSample {
    glm::vec3 point{0.0f};      // on the emitter's surface
    glm::vec3 normal{0.0f};     // the emitter's unit normal there, on its emitting side
    glm::vec3 direction{0.0f};  // unit, from x toward `point`
    float distance = 0.0f;      // from x to `point`
    // The sample's estimate of the irradiance the emitters give a surface at x that faces
    // `direction`: Le * cos(theta_light) / (distance^2 * pdf), with pdf the density of `point` over
    // the area of all emitters (the choice of emitter included). Averaging it over samples and
    // weighting each by cos(theta_surface) estimates E(x) = integral of Le cos cos / d^2 dA.
    glm::vec3 irradiance{0.0f};
};

// The emitting surfaces of a scene, in render space, sampled for direct light (next-event
// estimation): Shirley, Wang and Zimmerman 1996, "Monte Carlo Techniques for Direct Lighting
// Calculations", ACM TOG 15(1). An emitter is chosen in proportion to its power (area times the
// luminance of its radiance), then a point on it:
// - a triangle uniformly by area, by the square-root parametrization (Shirley et al. 1996, sec. 3.3;
//   pbrt-v3's UniformSampleTriangle): p = (1 - sqrt(u1)) p0 + sqrt(u1) (1 - u2) p1 + sqrt(u1) u2 p2;
// - a sphere uniformly over the cone of directions it subtends from x (Shirley et al. 1996,
//   sec. 3.2; pbrt-v3's Sphere::Sample), which wastes no sample on its far side.
// Triangles emit on their front side only, the side (p1 - p0) x (p2 - p0) points to (pbrt's
// DiffuseAreaLight without two-sided); spheres outward. Radiance is constant over each emitter.
class AreaLights {
public:
    // Emitters with no area or no radiance are not added (they give no light).
    void addTriangle(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, const glm::vec3& radiance);
    void addSphere(const glm::vec3& center, float radius, const glm::vec3& radiance);

    bool empty() const { return emitters_.empty(); }
    std::size_t triangleCount() const { return triangles_; }
    std::size_t sphereCount() const { return emitters_.size() - triangles_; }

    // Draws a point for the shading point x from u in [0, 1)^2: u.x picks the emitter by the power
    // distribution and, remapped to [0, 1) within the emitter's share (pbrt-v4's SampleDiscrete),
    // joins u.y to place the point, so that stratified u stay stratified over the emitters' area.
    // Returns false when the point gives x no light: it faces away from x, or x is inside the sphere.
    bool sample(const glm::vec3& x, const glm::vec2& u, AreaLightSample& sample) const;

private:
    enum class Shape { triangle, sphere };
    struct Emitter {
        Shape shape;
        glm::vec3 origin;  // p0, or the sphere's center
        glm::vec3 edge1;   // p1 - p0; for a sphere (radius, 0, 0)
        glm::vec3 edge2;   // p2 - p0
        glm::vec3 radiance;
        float area;
    };

    void add(const Emitter& emitter);
    bool sampleTriangle(const Emitter& triangle, const glm::vec3& x, const glm::vec2& u, AreaLightSample& s) const;
    bool sampleSphere(const Emitter& sphere, const glm::vec3& x, const glm::vec2& u, AreaLightSample& s) const;

    std::vector<Emitter> emitters_;
    std::vector<double> cumulativePower_;  // cumulativePower_[i]: emitters 0..i
    std::size_t triangles_ = 0;
};

}  // namespace tessera
