#pragma once

#include <glm/vec3.hpp>

namespace tessera {

// A ray origin + t * direction. In world space the direction has unit length; in an object's local
// space it is the world direction carried through the inverse transform and is NOT renormalized, so
// that a hit distance t means the same point in both spaces.
struct Ray {
    glm::vec3 origin{0.0f};
    glm::vec3 direction{0.0f, 0.0f, 1.0f};

    glm::vec3 at(float t) const { return origin + t * direction; }
};

// Moves a surface point off the surface so that a ray leaving from it cannot hit that surface again.
// Wächter and Binder 2019, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems,
// ch. 6: each coordinate is pushed along the normal by a fixed number of float ULPs of itself, which
// covers the rounding of a hit point computed to a few ULPs (tessera's are: interpolated on
// triangles, re-projected onto spheres, planes and cones); a coordinate too close to zero for ULPs to
// mean anything is pushed by a tiny fraction of the scene's size instead. The paper fixes that
// fraction for scenes of unit size; here it is relative to `sceneScale`, so a scene shrunk to 1e-4
// gets the same offsets, relative to itself, as one of unit size.
// Contract: `normal` has unit length and points to the side the new ray leaves toward; sceneScale > 0
// is the extent of the scene's geometry (Scene::scale()).
glm::vec3 offsetRayOrigin(const glm::vec3& point, const glm::vec3& normal, float sceneScale = 1.0f);

// The origin for a ray that leaves `point` in `direction`, offset to the side of `geometricNormal`
// that the direction points into.
glm::vec3 offsetRayOriginToward(const glm::vec3& point, const glm::vec3& geometricNormal,
                                const glm::vec3& direction, float sceneScale = 1.0f);

}  // namespace tessera
