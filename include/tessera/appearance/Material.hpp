#pragma once

#include "tessera/appearance/Texture.hpp"

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <memory>
#include <string>

namespace tessera {

// The texture maps a material can have, one per map member of Material below; what each is called
// where (scene key, MTL statement, effect) is the table of appearance/TextureMaps.hpp.
enum class MapSlot { diffuse, ambientOcclusion, specular, shininess, roughness, normal, bump, opacity };

constexpr std::size_t mapSlotCount = static_cast<std::size_t>(MapSlot::opacity) + 1;

// How a tangent-space normal map stores its green channel.
enum class NormalMapConvention {
    opengl,   // +Y: green grows toward +v (the bitangent); Blender, Substance's "OpenGL" export
    directx,  // -Y: green grows toward -v; Unreal, Substance's "DirectX" export
};

// A Blinn-Phong surface with Whitted-style mirror reflection and Fresnel refraction.
// Shading (Renderer.cpp, docs/scene-format.md):
//   L = (1 - reflectivity - transparency) * (ambientLight * ambient * ao * albedo + sum_lights diffuse)
//       + sum_lights specular + reflectivity * L_mirror
//       + transparency * (F * L_reflected + (1 - F) * L_refracted) + emission
// with albedo = texture(uv) when a texture is set and `diffuse` otherwise, and each other map, where
// set, taking the place of (or scaling) its constant as its comment says.
struct Material {
    std::string name;
    glm::vec3 ambient{1.0f};    // how much of the scene's ambient light the surface takes
    glm::vec3 diffuse{0.8f};
    glm::vec3 specular{0.0f};
    float shininess = 32.0f;    // Blinn-Phong exponent
    float reflectivity = 0.0f;  // mirror fraction, [0, 1]
    float transparency = 0.0f;  // refracting fraction, [0, 1]; reflectivity + transparency <= 1
    float ior = 1.5f;           // index of refraction of the inside, relative to the outside
    // The fraction of each channel that passes through where the surface is transparent (MTL Tf):
    // it multiplies the refracted light, never the reflected one.
    glm::vec3 transmissionFilter{1.0f};
    glm::vec3 emission{0.0f};   // radiance given off on the front side (MTL Ke); triangles and spheres light others (AreaLights)
    std::shared_ptr<const Texture> texture;  // replaces `diffuse` as the albedo where set (map_Kd)
    // Data maps read their first channel unless said otherwise.
    std::shared_ptr<const Texture> ambientOcclusionMap;  // multiplies the ambient term (map_Ka, "ao")
    std::shared_ptr<const Texture> specularMap;   // color; replaces `specular` (map_Ks)
    std::shared_ptr<const Texture> shininessMap;  // multiplies `shininess` (map_Ns)
    std::shared_ptr<const Texture> roughnessMap;  // shininess = blinnPhongExponent(roughness) (map_Pr)
    std::shared_ptr<const Texture> normalMap;     // tangent-space normal, RGB = (n + 1) / 2 (norm)
    NormalMapConvention normalConvention = NormalMapConvention::opengl;
    std::shared_ptr<const Texture> bumpMap;       // height, times bumpScale scene units (map_bump, bump)
    float bumpScale = 1.0f;                       // MTL -bm
    std::shared_ptr<const Texture> opacityMap;    // cut-out: rays pass where opacity < 1/2 (map_d)
    // The files the maps above were named by (in an MTL, or the scene file), as written, by MapSlot;
    // a name stays where its file failed to load.
    std::array<std::string, mapSlotCount> mapFiles;

    glm::vec3 albedo(const glm::vec2& uv) const { return texture ? texture->evaluate(uv) : diffuse; }
};

// The Blinn-Phong exponent for a roughness in [0, 1] (values outside are clamped): with the
// microfacet slope alpha = roughness^2 (Burley 2012's remapping), Walter et al. 2007, "Microfacet
// Models for Refraction through Rough Surfaces", sec. 5.2, match Phong to Beckmann by
// exponent = 2 / alpha^2 - 2 = 2 / roughness^4 - 2. Capped at maxShininess, which it reaches below
// roughness 0.0376, so that roughness 0 gives a finite mirror-like highlight and roughness 1 gives 0.
float blinnPhongExponent(float roughness);

// The largest Blinn-Phong exponent a material may have (the scene format's bound).
constexpr float maxShininess = 1e6f;

// Mirror direction of `incident` about the unit normal `normal`.
glm::vec3 reflect(const glm::vec3& incident, const glm::vec3& normal);

// Snell's law. `incident` is unit and arrives against `normal` (dot < 0); eta = n_from / n_to.
// Returns false on total internal reflection.
bool refract(const glm::vec3& incident, const glm::vec3& normal, float eta, glm::vec3& refracted);

// Unpolarized Fresnel reflectance of a dielectric interface for the cosine of the incident angle
// (>= 0) and eta = n_from / n_to; 1 under total internal reflection.
float fresnelDielectric(float cosIncident, float eta);

}  // namespace tessera
