#pragma once

#include "tessera/geometry/Object.hpp"
#include "tessera/scene/Camera.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>

namespace tessera {

// The cone of directions a ray stands for, carried with the ray along its path so that a texture
// lookup knows the footprint it covers (Akenine-Moller, Nilsson, Andersson, Barre-Brisebois, Toth,
// Karras 2019, "Texture Level of Detail Strategies for Real-Time Ray Tracing", Ray Tracing Gems
// ch. 20). The cone is the small-angle one of the paper: its width grows by
// spreadAngle per unit of distance (2 tan(a / 2) ~ a).
//
// Simplification: the paper's surface spread angle beta (the curvature at a hit, which widens or
// narrows the cone a curved mirror or lens sends on) is taken as 0, as for the flat facets of a
// mesh and for planes; a curved mirror's reflection is then filtered as a flat mirror's would be,
// less than it should be, never more.
struct RayCone {
    float width = 0.0f;        // at the ray's origin, in scene units; 0 for a pinhole camera's rays
    float spreadAngle = 0.0f;  // radians; may be negative for a converging cone

    // The width at distance t along the ray (its absolute value is the footprint's).
    float widthAt(float t) const { return width + spreadAngle * t; }
    // The cone of the mirror ray that leaves the hit at distance t: the paper's w' = w + a t and
    // a' = a + 2 beta, beta = 0. A flat mirror thus continues the cone as the unfolded path would.
    RayCone reflected(float t) const { return {widthAt(t), spreadAngle}; }
    // The cone of the refracted ray that leaves the hit at distance t, with eta = n_from / n_to:
    // the spread scaled by eta (Snell's law for the paraxial rays about the normal, sin x ~ x), and
    // beta = 0. A flat slab thus gives back the spread it took. (Boksansky, Crassin, Akenine-Moller
    // 2021, "Refraction Ray Cones for Texture Level of Detail", Ray Tracing Gems II ch. 10, treat
    // oblique incidence and curvature fully.)
    RayCone refracted(float t, float eta) const { return {widthAt(t), spreadAngle * eta}; }
};

// The cone of a camera ray for one of the n x n samples of a pixel (n = samplesPerSide): width 0 at
// the pinhole and the pixel's spread angle a = atan(2 tan(fov / 2) / H) (the paper's, H the image
// height in pixels) over n, each sample standing for its cell of the grid. The paper keeps a
// constant for every pixel; off the axis a pixel subtends a little less (by cos to cos^2 of its
// angle off the axis), so footprints there come out a little wide. With adaptive sampling n is the
// side of the grid the sample belongs to: each refinement halves the cone (Renderer).
RayCone cameraRayCone(const CameraSettings& camera, int imageHeight, int samplesPerSide);

// The width, in the surface's uv units, of the footprint the cone covers where the ray meets `hit`.
// The cone's section there is |w(t)| across; on the surface it is an ellipse |w| wide and
// |w| / |n . d| long. The paper's level of detail takes the long axis (log2 |w| - log2 |n . d|);
// tessera takes the circle of the ellipse's area, |w| / sqrt(|n . d|), which blurs less across a
// surface seen at a grazing angle and aliases a little along it: on `tessera bench texture-filter`
// it had the lower error on both scenes and every spp (docs/sampling.md has both). The width is
// measured in uv by the scene units one uv unit spans, sqrt(|dp/du x dp/dv|); the texture's texel
// density (ImageTexture::level) is left to the texture. Infinite where the ray grazes the surface,
// not a number where the hit has no uv derivatives; ImageTexture takes either to its coarsest or its
// finest level. Contract: `direction` is unit.
// Inline (texture21): Renderer calls it for every lookup of a trilinear render; inlined, the render
// takes 11 instructions a lookup fewer, a fifth of the 54 of its body (docs/sampling.md).
inline float uvFootprint(const RayCone& cone, const SurfaceHit& hit, const glm::vec3& direction) {
    const float cosine = std::fabs(glm::dot(hit.geometricNormal, direction));
    const float across = std::fabs(cone.widthAt(hit.t)) / std::sqrt(cosine);
    const float unitsPerUv = std::sqrt(glm::length(glm::cross(hit.dpdu, hit.dpdv)));
    return across / unitsPerUv;
}

}  // namespace tessera
