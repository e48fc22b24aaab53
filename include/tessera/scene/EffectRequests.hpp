#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace tessera {

// The effects a Whitted tracer can pay for at a hit or a pixel. The renderer traces only those a
// scene calls for (analyzeEffects); the scene file's "effects" and `--effects` can turn them off for
// a preview, and `--effects=all` forces the general path that does every effect's work at every hit.
// docs/scene-format.md lists them with the rule that decides each.
enum class Effect {
    shadows,              // a shadow ray toward each light from each lit hit
    reflection,           // mirror rays, and the Fresnel-reflected rays of glass
    refraction,           // rays transmitted through glass
    texture,              // a material's diffuse `texture`, looked up at each hit's uv
    ambientOcclusionMap,  // "ao" / MTL map_Ka, scaling the ambient term
    specularMap,          // "specular_map" / MTL map_Ks
    roughnessMap,         // "roughness", "shininess_map" / MTL map_Pr, map_Ns: the exponent per hit
    normalMap,            // "normal" / MTL norm: tangent-space normals
    bumpMap,              // "bump" / MTL bump, map_bump: height fields
    opacityMap,           // "opacity" / MTL map_d: cut-outs that camera, shadow and secondary rays respect
    textureFiltering,     // trilinear mip-map lookups of image maps over each ray cone's footprint (off: bilinear)
    smoothShading,        // interpolated mesh vertex normals; reported only (meshes choose it)
    antiAliasing,         // the n x n samples of spp > 1 (off: one sample at each pixel center)
    lightFalloff,         // the 1/d^2 of point lights (off: irradiance = color * intensity)
    areaLights,           // light from emitting triangles and spheres, sampled with shadow rays of its own
};

constexpr std::size_t effectCount = static_cast<std::size_t>(Effect::areaLights) + 1;

// Every effect, in the order above (the order of every listing).
constexpr std::array<Effect, effectCount> allEffects = {
    Effect::shadows,    Effect::reflection,   Effect::refraction, Effect::texture,
    Effect::ambientOcclusionMap, Effect::specularMap, Effect::roughnessMap, Effect::normalMap,
    Effect::bumpMap,    Effect::opacityMap,   Effect::textureFiltering, Effect::smoothShading, Effect::antiAliasing,
    Effect::lightFalloff, Effect::areaLights,
};

// The name in scene files, on the command line and in the stats JSON: "shadows", "normal_map", ...
const char* effectName(Effect effect);
// All names, for "did you mean" suggestions.
std::vector<std::string> effectNames();
// False for an unknown name.
bool findEffect(const std::string& name, Effect& effect);

// What a scene file or the command line asks of one effect.
enum class EffectMode {
    automatic,  // on exactly when the scene needs it
    off,        // never, even where the scene needs it (a preview)
    forced,     // its work at every hit, needed or not (the general path)
};

struct EffectRequest {
    EffectMode mode = EffectMode::automatic;
    std::string by;  // who asked, for the reason: "the scene file", "--effects"; empty when automatic
};

using EffectRequests = std::array<EffectRequest, effectCount>;

// Why `mode` cannot be asked of `effect` (smooth shading is reported only), or "" when it can.
std::string effectModeProblem(Effect effect, EffectMode mode);

// Applies a comma-separated list to `requests`, left to right: `-name` turns an effect off, `name` or
// `+name` forces it, `all` forces every effect that can be forced. Throws a usage error (exit code 2)
// naming `flag` for an unknown name (with "did you mean") or an effect that cannot take the request.
void applyEffectList(const std::string& list, const std::string& flag, EffectRequests& requests);

// The requests of `earlier` (the scene file) with those of `later` (the command line) in their place
// wherever `later` asks anything.
EffectRequests combineRequests(const EffectRequests& earlier, const EffectRequests& later);

}  // namespace tessera
