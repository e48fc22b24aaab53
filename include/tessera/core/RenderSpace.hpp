#pragma once

#include <glm/vec3.hpp>

namespace tessera {

// The space tessera renders in: world space translated so that the camera's eye is the origin,
// pbrt-v4's "camera-world" rendering space (Pharr, Jakob and Humphreys, Physically Based Rendering,
// 4th ed., section 5.1.1). Float spacing grows with distance from the origin, so putting the origin
// at the eye spends the precision of 32-bit floats on what the camera sees: a scene translated far
// from the world origin (1e5, say) renders as it does at the origin, instead of with its geometry,
// shadow-ray offsets and hit points rounded to the spacing there (2^-7 at 1e5).
//
// The scene loader applies it as it reads the file: every world position is read in double,
// translated, and only then rounded to float, so a position is rounded once, in render space.
// Directions and sizes do not change.
struct RenderSpace {
    glm::dvec3 worldOrigin{0.0};  // the world point at the render-space origin: the camera's eye

    glm::vec3 fromWorld(const glm::dvec3& worldPoint) const { return glm::vec3(worldPoint - worldOrigin); }
    glm::dvec3 toWorld(const glm::vec3& renderPoint) const { return glm::dvec3(renderPoint) + worldOrigin; }
};

}  // namespace tessera
