#include "tessera/render/Effects.hpp"

#include "tessera/appearance/TextureMaps.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/Scene.hpp"

#include <algorithm>
#include <cstdio>
#include <iterator>

namespace tessera {

namespace {

std::size_t indexOf(Effect effect) {
    return static_cast<std::size_t>(effect);
}

// The kinds of texture map that `effect` switches: none for an effect that is not a map's, two for
// roughness_map (roughness and shininess maps).
std::vector<const TextureMapKind*> kindsSwitchedBy(Effect effect) {
    std::vector<const TextureMapKind*> kinds;
    for (const TextureMapKind& kind : textureMapKinds()) {
        if (mapEffect(kind.slot) == effect) {
            kinds.push_back(&kind);
        }
    }
    return kinds;
}

// "a texture", "an opacity map", "a shininess map or roughness map".
std::string describeKinds(const std::vector<const TextureMapKind*>& kinds) {
    std::string text;
    for (const TextureMapKind* kind : kinds) {
        text += (text.empty() ? "" : " or ") + std::string(kind->what);
    }
    return (std::string("aeiou").find(text[0]) == std::string::npos ? "a " : "an ") + text;
}

// The statements that name the kinds: "normal, norm" (scene key, MTL statement, its alias), each
// name once ("bump, map_bump": the scene key and the MTL statement are both "bump").
std::string statementsOf(const std::vector<const TextureMapKind*>& kinds) {
    std::string text;
    for (const TextureMapKind* kind : kinds) {
        text += (text.empty() ? "" : ", ") + std::string(kind->sceneKey);
        text += std::string(kind->mtlKeyword) != kind->sceneKey ? std::string(", ") + kind->mtlKeyword : "";
        text += kind->mtlAlias != nullptr ? std::string(", ") + kind->mtlAlias : "";
    }
    return text;
}

// What the analysis reads from the scene: which materials some object uses (a mesh uses those of
// its triangles), and which meshes interpolate vertex normals.
struct SceneSurvey {
    std::vector<const Material*> usedMaterials;  // in the scene's order
    std::size_t smoothMeshes = 0;
    std::size_t meshes = 0;
};

SceneSurvey surveyScene(const Scene& scene) {
    std::vector<bool> used(scene.materials().size(), false);
    SceneSurvey survey;
    for (const auto& object : scene.objects()) {
        const auto* soup = dynamic_cast<const TriangleSoup*>(object.get());
        if (soup == nullptr) {
            used[static_cast<std::size_t>(object->materialIndex())] = true;
            continue;
        }
        ++survey.meshes;
        for (std::size_t i = 0; i < soup->triangleCount(); ++i) {
            used[static_cast<std::size_t>(soup->triangleMaterial(i))] = true;
        }
        survey.smoothMeshes += soup->hasVertexNormals() ? 1 : 0;
    }
    for (std::size_t i = 0; i < used.size(); ++i) {
        if (used[i]) {
            survey.usedMaterials.push_back(&scene.materials()[i]);
        }
    }
    return survey;
}

std::string quotedName(const Material& material) {
    return "'" + (material.name.empty() ? std::string("<default>") : material.name) + "'";
}

// "'a', 'b' and 'c'", or "'a', 'b', 'c' and 4 more" past three names.
std::string nameList(const std::vector<const Material*>& materials) {
    constexpr std::size_t shown = 3;
    std::string text;
    const std::size_t listed = materials.size() > shown + 1 ? shown : materials.size();
    for (std::size_t i = 0; i < listed; ++i) {
        text += (i == 0 ? "" : i + 1 == materials.size() ? " and " : ", ") + quotedName(*materials[i]);
    }
    if (listed < materials.size()) {
        text += " and " + std::to_string(materials.size() - listed) + " more";
    }
    return text;
}

template <class Predicate>
std::vector<const Material*> materialsWhere(const SceneSurvey& survey, Predicate&& predicate) {
    std::vector<const Material*> chosen;
    std::copy_if(survey.usedMaterials.begin(), survey.usedMaterials.end(), std::back_inserter(chosen),
                 [&](const Material* material) { return predicate(*material); });
    return chosen;
}

std::string count(std::size_t n, const char* singular, const char* plural) {
    return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

// A light that cannot light a surface: its irradiance color * intensity / d^2 is zero everywhere.
// (A point light's reach is unbounded: 1/d^2 > 0 at every finite distance.)
bool canLightASurface(const PointLight& light) {
    return light.intensity > 0.0f && std::max({light.color.x, light.color.y, light.color.z}) > 0.0f;
}

void decideLighting(const Scene& scene, EffectSet& effects, std::vector<PointLight>& litLights) {
    for (const PointLight& light : scene.lights()) {
        if (canLightASurface(light)) {
            litLights.push_back(light);
        }
    }
    EffectState& shadows = effects.states[indexOf(Effect::shadows)];
    EffectState& falloff = effects.states[indexOf(Effect::lightFalloff)];
    if (scene.objects().empty()) {
        shadows = falloff = {false, "no object to light"};
    } else if (scene.lights().empty()) {
        shadows = falloff = {false, "no point light"};
    } else if (litLights.empty()) {
        shadows = falloff = {false, "no light has intensity > 0 and color > 0"};
    } else {
        const std::size_t dark = scene.lights().size() - litLights.size();
        const std::string skipped = dark == 0 ? ""
                                    : "; " + count(dark, "light", "lights") + " with intensity or color 0 " +
                                          (dark == 1 ? "costs" : "cost") + " nothing";
        shadows = {true, count(litLights.size(), "light", "lights") + " can light a surface" + skipped};
        falloff = {true, "1/d^2 from " + count(litLights.size(), "point light", "point lights")};
    }
}

// Area lights are the used materials' emission on triangles and spheres (Scene::areaLights).
void decideAreaLights(const Scene& scene, const SceneSurvey& survey, const RenderSettings& settings,
                      EffectSet& effects) {
    const auto emitting = materialsWhere(survey, [](const Material& m) {
        return std::max({m.emission.x, m.emission.y, m.emission.z}) > 0.0f;
    });
    const AreaLights& lights = scene.areaLights();
    const std::size_t unsampled = scene.unsampledEmitters();
    const std::string glowOnly = unsampled == 0 ? ""
                                 : count(unsampled, "emitting plane, cone or stretched sphere", "emitting planes, cones or stretched spheres") +
                                       (unsampled == 1 ? " glows and lights nothing" : " glow and light nothing");
    EffectState& state = effects.states[indexOf(Effect::areaLights)];
    if (lights.empty()) {
        state = {false, emitting.empty() ? "no material used by an object has emission (emission, Ke)"
                        : !glowOnly.empty() ? glowOnly
                                            : "the emission of " + nameList(emitting) + " has no area or no luminance"};
        return;
    }
    std::string shapes;
    if (lights.triangleCount() > 0) {
        shapes = count(lights.triangleCount(), "triangle", "triangles");
    }
    if (lights.sphereCount() > 0) {
        shapes += (shapes.empty() ? "" : " and ") + count(lights.sphereCount(), "sphere", "spheres");
    }
    state = {true, shapes + " of " + nameList(emitting) + ", " +
                       count(static_cast<std::size_t>(settings.lightSamples), "sample", "samples") + " per shading point" +
                       (glowOnly.empty() ? "" : "; " + glowOnly)};
}

void decideSecondaryRays(const SceneSurvey& survey, const RenderSettings& settings, EffectSet& effects) {
    EffectState& reflection = effects.states[indexOf(Effect::reflection)];
    EffectState& refraction = effects.states[indexOf(Effect::refraction)];
    const auto mirrors = materialsWhere(survey, [](const Material& m) { return m.reflectivity > 0.0f; });
    const auto glass = materialsWhere(survey, [](const Material& m) { return m.transparency > 0.0f; });
    if (settings.maxDepth == 0) {
        reflection = refraction = {false, "max_depth 0"};
        return;
    }
    // Glass reflects by Fresnel as well as it refracts (Renderer::addMirrorAndGlass): it needs reflection rays.
    if (mirrors.empty() && glass.empty()) {
        reflection = {false, "no material used by an object is reflective or transparent"};
    } else {
        std::string why = mirrors.empty() ? "" : "reflective: " + nameList(mirrors);
        why += glass.empty() ? "" : std::string(mirrors.empty() ? "" : "; ") + "Fresnel reflection of " + nameList(glass);
        reflection = {true, why};
    }
    refraction = glass.empty() ? EffectState{false, "no material used by an object is transparent"}
                               : EffectState{true, "transparent: " + nameList(glass)};
}

void decideTextures(const SceneSurvey& survey, EffectSet& effects) {
    for (const Effect effect : allEffects) {
        const std::vector<const TextureMapKind*> kinds = kindsSwitchedBy(effect);
        if (kinds.empty()) {
            continue;
        }
        // A map that failed to load is not there (its name alone does not count).
        const auto mapped = materialsWhere(survey, [&](const Material& m) {
            return std::any_of(kinds.begin(), kinds.end(),
                               [&](const TextureMapKind* kind) { return mapOf(m, kind->slot) != nullptr; });
        });
        effects.states[indexOf(effect)] =
            mapped.empty() ? EffectState{false, "no material used by an object has " + describeKinds(kinds) + " (" +
                                                    statementsOf(kinds) + ")"}
                           : EffectState{true, nameList(mapped)};
    }
}

// Texture filtering is about image maps only (procedural textures are not filtered), and only those
// that are looked up: a map whose effect is turned off costs no lookup to filter.
void decideTextureFiltering(const SceneSurvey& survey, const RenderSettings& settings, const EffectRequests& requests,
                            EffectSet& effects) {
    std::size_t imageMaps = 0;
    std::vector<const Material*> filtered;
    for (const Material* material : survey.usedMaterials) {
        bool any = false;
        for (const TextureMapKind& kind : textureMapKinds()) {
            if (requests[indexOf(mapEffect(kind.slot))].mode != EffectMode::off &&
                dynamic_cast<const ImageTexture*>(mapOf(*material, kind.slot).get()) != nullptr) {
                ++imageMaps;
                any = true;
            }
        }
        if (any) {
            filtered.push_back(material);
        }
    }
    EffectState& state = effects.states[indexOf(Effect::textureFiltering)];
    if (imageMaps == 0) {
        state = {false, "no image map is looked up"};
    } else if (settings.textureFilter == TextureFilter::bilinear) {
        state = {false, "render.texture_filter or --texture-filter is bilinear: " +
                            count(imageMaps, "image map", "image maps") + " looked up at full resolution"};
    } else {
        state = {true, "trilinear mip-map lookups of " + count(imageMaps, "image map", "image maps") + " of " +
                           nameList(filtered) + ", footprints from ray cones"};
    }
}

std::string thresholdText(float threshold) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", static_cast<double>(threshold));
    return text;
}

void decideSampling(const SceneSurvey& survey, const RenderSettings& settings, EffectSet& effects) {
    effects.states[indexOf(Effect::smoothShading)] =
        survey.smoothMeshes > 0
            ? EffectState{true, count(survey.smoothMeshes, "mesh interpolates", "meshes interpolate") +
                                    " vertex normals; reported only"}
            : EffectState{false, survey.meshes == 0 ? "no mesh" : "no mesh has vertex normals"};
    const AdaptiveSampling& adaptive = settings.adaptive;
    effects.states[indexOf(Effect::antiAliasing)] =
        adaptive.on ? EffectState{true, "adaptive: " + std::to_string(adaptive.minSpp) + " to " +
                                            std::to_string(adaptive.maxSpp) +
                                            " samples per pixel, more where their standard deviation over their "
                                            "count to the power 1.5 is above " +
                                            thresholdText(adaptive.threshold)}
                    : EffectState{settings.spp > 1,
                                  count(static_cast<std::size_t>(settings.spp), "sample", "samples") + " per pixel"};
}

void applyRequests(const EffectRequests& requests, EffectSet& effects) {
    for (const Effect effect : allEffects) {
        const EffectRequest& request = requests[indexOf(effect)];
        EffectState& state = effects.states[indexOf(effect)];
        if (request.mode == EffectMode::off) {
            state = {false, "turned off by " + request.by};
        } else if (request.mode == EffectMode::forced) {
            state = {true, "forced by " + request.by + (state.on ? "" : "; auto would leave it off: " + state.reason)};
        }
    }
}

}  // namespace

Effect mapEffect(MapSlot slot) {
    // The table names its effects; EffectsTest checks that every name is one (findEffect).
    static const std::array<Effect, mapSlotCount> effects = [] {
        std::array<Effect, mapSlotCount> found{};
        for (const TextureMapKind& kind : textureMapKinds()) {
            findEffect(kind.effect, found[static_cast<std::size_t>(kind.slot)]);
        }
        return found;
    }();
    return effects[static_cast<std::size_t>(slot)];
}

std::string EffectSet::describe(const std::string& indent) const {
    std::string text;
    for (const Effect effect : allEffects) {
        const EffectState& s = state(effect);
        text += (text.empty() ? "" : indent) + effectName(effect) + ": " + (s.on ? "on (" : "off (") + s.reason + ")\n";
    }
    return text + indent + "max_depth: " + bouncesReason + "\n";
}

EffectSet analyzeEffects(const Scene& scene, const RenderSettings& settings, const EffectRequests& requests) {
    const SceneSurvey survey = surveyScene(scene);
    EffectSet effects;
    std::vector<PointLight> litLights;
    decideLighting(scene, effects, litLights);
    decideAreaLights(scene, survey, settings, effects);
    decideSecondaryRays(survey, settings, effects);
    decideTextures(survey, effects);
    decideTextureFiltering(survey, settings, requests, effects);
    decideSampling(survey, settings, effects);
    applyRequests(requests, effects);

    effects.lights = requests[indexOf(Effect::shadows)].mode == EffectMode::forced ? scene.lights() : litLights;
    const bool secondary = effects.on(Effect::reflection) || effects.on(Effect::refraction);
    effects.bouncesUsed = secondary ? settings.maxDepth : 0;
    effects.bouncesReason =
        secondary ? std::to_string(settings.maxDepth) + " bounces for reflection and refraction rays"
        : settings.maxDepth == 0 ? "0"
                                 : std::to_string(settings.maxDepth) + ", costs nothing (no reflection or refraction rays)";
    return effects;
}

}  // namespace tessera
