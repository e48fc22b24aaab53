// The effect set: what analyzeEffects derives from a scene, the ray counters of effects that are off,
// bit-identical images whether unneeded work is skipped or done (--effects=all), exactly the
// contribution an effect removes when it is turned off, and the scene-file and command-line syntax.
#include "tessera/appearance/Material.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Effects.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/Camera.hpp"

#include <glm/geometric.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

namespace {

using namespace tessera;
namespace fs = std::filesystem;

SceneDescription loadText(const std::string& json) {
    return loadSceneText(json, "test.json", "");
}

SceneDescription loadScene(const std::string& relativePath, int width, int height, int spp) {
    SceneDescription description = loadSceneFile(std::string(TESSERA_SOURCE_DIR) + "/" + relativePath);
    description.render.width = width;
    description.render.height = height;
    description.render.spp = spp;
    return description;
}

EffectRequests requestsFrom(const std::string& list) {
    EffectRequests requests;
    applyEffectList(list, "--effects", requests);
    return requests;
}

// Renders with the scene file's requests and then those of `list` ("" for auto).
RenderResult renderWith(const SceneDescription& description, const std::string& list) {
    const EffectRequests requests = combineRequests(description.effects, list.empty() ? EffectRequests{} : requestsFrom(list));
    const EffectSet effects = analyzeEffects(description.scene, description.render, requests);
    return Renderer(description.scene, description.camera, description.render, effects).render();
}

// |actual - expected| <= relative * |expected| + 1e-7 on each channel.
::testing::AssertionResult near(const glm::vec3& actual, const glm::dvec3& expected, double relative) {
    for (int c = 0; c < 3; ++c) {
        const double a = static_cast<double>(actual[c]);
        if (!(std::fabs(a - expected[c]) <= relative * std::fabs(expected[c]) + 1e-7)) {
            return ::testing::AssertionFailure() << "channel " << c << ": got " << a << ", expected " << expected[c];
        }
    }
    return ::testing::AssertionSuccess();
}

void expectState(const EffectSet& effects, Effect effect, bool on, const std::string& reasonPart = "") {
    const EffectState& state = effects.state(effect);
    EXPECT_EQ(state.on, on) << effectName(effect) << ": " << state.reason;
    EXPECT_NE(state.reason.find(reasonPart), std::string::npos) << effectName(effect) << ": " << state.reason;
}

// A matte floor seen from above under one point light: nothing reflects, refracts or is textured.
std::string matteFloorScene(const std::string& extraObjects, const std::string& lights) {
    return R"({
      "camera": {"eye": [0, 3, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
      "image": {"width": 48, "height": 36, "spp": 1},
      "render": {"ambient": 0.05, "background": 0.2, "max_depth": 5},
      "materials": {"matte": {"diffuse": [0.7, 0.5, 0.3], "specular": 0.3, "shininess": 20}},
      "lights": )" + lights + R"(,
      "objects": [{"type": "plane", "material": "matte"})" + extraObjects + R"(]
    })";
}

const char* const oneLight = R"([{"position": [0.6, 2, -0.4], "color": [1, 0.8, 0.6], "intensity": 5}])";
const char* const occluder = R"(, {"type": "sphere", "center": [0.2, 1, -0.1], "radius": 0.35, "material": "matte"})";

// A plane facing a camera 2 units away, under no light: rays it reflects or transmits leave the
// scene and bring back the background, so each secondary term is known exactly.
SceneDescription facingPlane(const std::string& material) {
    return loadText(R"({
      "camera": {"eye": [0, 0, 2], "look_at": [0, 0, 0], "fov": 60},
      "image": {"width": 40, "height": 30, "spp": 1},
      "render": {"ambient": 0.1, "background": [0.2, 0.4, 0.6], "max_depth": 5},
      "materials": {"m": )" + material + R"(},
      "objects": [{"type": "plane", "normal": [0, 0, 1], "material": "m"}]
    })");
}

// ---------------------------------------------------------------------------------------------
// What the analysis derives

TEST(EffectsTest, DefaultSceneNeedsEveryRenderedEffect) {
    const SceneDescription d = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/default.json");
    const EffectSet effects = analyzeEffects(d.scene, d.render);
    expectState(effects, Effect::shadows, true, "2 lights can light a surface");
    expectState(effects, Effect::reflection, true, "'mirror'");
    expectState(effects, Effect::refraction, true, "'glass'");
    expectState(effects, Effect::texture, true, "'floor'");
    expectState(effects, Effect::antiAliasing, true, "9 samples");
    expectState(effects, Effect::lightFalloff, true);
    expectState(effects, Effect::smoothShading, false, "no mesh");
    expectState(effects, Effect::normalMap, false, "no material used by an object has a normal map");
    EXPECT_EQ(effects.lights.size(), 2u);
    EXPECT_EQ(effects.bouncesUsed, 8);
}

TEST(EffectsTest, CornellSceneNeedsNoTexture) {
    const SceneDescription d = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/cornell.json");
    const EffectSet effects = analyzeEffects(d.scene, d.render);
    expectState(effects, Effect::shadows, true);
    expectState(effects, Effect::reflection, true, "Fresnel reflection of 'glass'");
    expectState(effects, Effect::refraction, true, "'glass'");
    expectState(effects, Effect::texture, false, "no material used by an object has a texture");
    expectState(effects, Effect::antiAliasing, true);
}

TEST(EffectsTest, TextureFilteringIsOnExactlyWhereImageMapsAreLookedUpTrilinearly) {
    SceneDescription textured = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/textured.json");
    expectState(analyzeEffects(textured.scene, textured.render), Effect::textureFiltering, true,
                "trilinear mip-map lookups of ");
    // The procedural textures of the default scene are not filtered.
    const SceneDescription plain = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/default.json");
    expectState(analyzeEffects(plain.scene, plain.render), Effect::textureFiltering, false, "no image map is looked up");
    // Every map turned off: nothing is looked up, so nothing is filtered.
    const EffectRequests noMaps =
        requestsFrom("-texture,-ambient_occlusion_map,-specular_map,-roughness_map,-normal_map,-bump_map,-opacity_map");
    expectState(analyzeEffects(textured.scene, textured.render, noMaps), Effect::textureFiltering, false,
                "no image map is looked up");
    textured.render.textureFilter = TextureFilter::bilinear;
    expectState(analyzeEffects(textured.scene, textured.render), Effect::textureFiltering, false, "is bilinear");
    expectState(analyzeEffects(textured.scene, textured.render, requestsFrom("-texture_filtering")),
                Effect::textureFiltering, false, "turned off by --effects");
}

TEST(EffectsTest, AreaLightsAreOnExactlyWhereAUsedMaterialEmitsFromTrianglesOrSpheres) {
    expectState(analyzeEffects(loadSceneFile(TESSERA_SOURCE_DIR "/scenes/cornell.json").scene, {}), Effect::areaLights,
                false, "no material used by an object has emission (emission, Ke)");
    const SceneDescription area = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/cornell-area.json");
    expectState(analyzeEffects(area.scene, area.render), Effect::areaLights, true, "2 triangles of 'quad_light /objects/6', 16 samples per shading point");
    expectState(analyzeEffects(area.scene, area.render), Effect::shadows, false, "no point light");

    const auto emitting = [](const std::string& objects) {
        return loadText(R"({"camera": {"eye": [0, 1, 4], "look_at": [0, 0, 0]},
          "materials": {"glow": {"emission": [1, 0.5, 0]}, "dark": {"emission": 0}},
          "objects": [)" + objects + "]}");
    };
    const SceneDescription sphere = emitting(R"({"type": "sphere", "radius": 0.5, "material": "glow"},
        {"type": "sphere", "center": [2, 0, 0], "material": "dark"})");
    expectState(analyzeEffects(sphere.scene, sphere.render), Effect::areaLights, true, "1 sphere of 'glow'");
    // A plane cannot be sampled, nor a sphere its transform stretches: they glow and light nothing.
    const SceneDescription plane = emitting(R"({"type": "plane", "material": "glow"},
        {"type": "sphere", "material": "glow", "transform": {"scale": [1, 2, 1]}})");
    expectState(analyzeEffects(plane.scene, plane.render), Effect::areaLights, false,
                "2 emitting planes, cones or stretched spheres glow and light nothing");
    const SceneDescription both = emitting(R"({"type": "plane", "material": "glow"},
        {"type": "cube", "material": "glow"}, {"type": "sphere", "material": "glow", "transform": {"scale": 2}})");
    expectState(analyzeEffects(both.scene, both.render), Effect::areaLights, true,
                "12 triangles and 1 sphere of 'glow', 16 samples per shading point; 1 emitting plane, cone or "
                "stretched sphere glows and lights nothing");
}

TEST(EffectsTest, IcosphereBenchSceneNeedsShadowsFalloffAndSmoothShadingOnly) {
    const SceneDescription d = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/bench/icosphere7.json");
    const EffectSet effects = analyzeEffects(d.scene, d.render);
    expectState(effects, Effect::shadows, true, "1 light");
    expectState(effects, Effect::reflection, false, "no material used by an object is reflective or transparent");
    expectState(effects, Effect::refraction, false, "no material used by an object is transparent");
    expectState(effects, Effect::texture, false);
    expectState(effects, Effect::antiAliasing, false, "1 sample per pixel");
    expectState(effects, Effect::smoothShading, true, "1 mesh interpolates vertex normals");
    expectState(effects, Effect::lightFalloff, true);
    EXPECT_EQ(effects.bouncesUsed, 0);  // max_depth 2 costs nothing
    EXPECT_NE(effects.bouncesReason.find("costs nothing"), std::string::npos) << effects.bouncesReason;
}

TEST(EffectsTest, LightsThatCannotLightASurfaceAreDroppedAndAloneTurnShadowsOff) {
    const SceneDescription dark = loadText(matteFloorScene(occluder, R"([{"position": [0, 2, 0], "intensity": 0},
                                                                         {"position": [1, 2, 0], "color": 0}])"));
    const EffectSet effects = analyzeEffects(dark.scene, dark.render);
    expectState(effects, Effect::shadows, false, "no light has intensity > 0 and color > 0");
    expectState(effects, Effect::lightFalloff, false);
    EXPECT_TRUE(effects.lights.empty());

    const SceneDescription mixed = loadText(matteFloorScene(occluder, R"([{"position": [0, 2, 0], "intensity": 0},
                                                                          {"position": [1, 2, 0], "intensity": 3}])"));
    const EffectSet some = analyzeEffects(mixed.scene, mixed.render);
    expectState(some, Effect::shadows, true, "1 light can light a surface; 1 light with intensity or color 0 costs nothing");
    EXPECT_EQ(some.lights.size(), 1u);
    // Forced shadows visit every light, as a tracer without the analysis would.
    EXPECT_EQ(analyzeEffects(mixed.scene, mixed.render, requestsFrom("+shadows")).lights.size(), 2u);
}

TEST(EffectsTest, OnlyMaterialsThatAnObjectUsesCount) {
    // A mirror and a glass material that no object uses, and max_depth 0 in a second scene.
    const std::string unused = R"({
      "camera": {"eye": [0, 1, 3], "look_at": [0, 0, 0]},
      "render": {"max_depth": MAXDEPTH},
      "materials": {"mirror": {"reflectivity": 1}, "glass": {"transparency": 1},
                    "checker": {"texture": {"type": "checkerboard"}}, "plain": {}},
      "objects": [{"type": "sphere", "material": "plain"}]
    })";
    std::string text = unused;
    text.replace(text.find("MAXDEPTH"), 8, "4");
    const SceneDescription d = loadText(text);
    const EffectSet effects = analyzeEffects(d.scene, d.render);
    expectState(effects, Effect::reflection, false, "no material used by an object");
    expectState(effects, Effect::refraction, false, "no material used by an object");
    expectState(effects, Effect::texture, false, "no material used by an object");
    expectState(effects, Effect::shadows, false, "no point light");

    const SceneDescription glass = loadText(R"({
      "camera": {"eye": [0, 1, 3], "look_at": [0, 0, 0]}, "render": {"max_depth": 0},
      "materials": {"glass": {"transparency": 1}},
      "objects": [{"type": "sphere", "material": "glass"}]
    })");
    const EffectSet shallow = analyzeEffects(glass.scene, glass.render);
    expectState(shallow, Effect::reflection, false, "max_depth 0");
    expectState(shallow, Effect::refraction, false, "max_depth 0");
}

TEST(EffectsTest, TextureMapsAreOnExactlyWhereAUsedMaterialHasOne) {
    Scene scene;
    Material bumpy;
    bumpy.name = "bumpy";
    bumpy.normalMap = std::make_shared<ConstantTexture>(glm::vec3(0.5f, 0.5f, 1.0f));
    bumpy.shininessMap = std::make_shared<ConstantTexture>(glm::vec3(0.5f));
    Material unused;
    unused.name = "unused";
    unused.bumpMap = std::make_shared<ConstantTexture>(glm::vec3(0.5f));
    // A file name alone (a map that failed to load) is not a map.
    unused.mapFiles[static_cast<std::size_t>(MapSlot::opacity)] = "missing.png";
    scene.addObject(std::make_unique<Sphere>(glm::vec3(0.0f), 1.0f));
    scene.addMaterial(bumpy);
    scene.addMaterial(unused);
    scene.build();
    const EffectSet effects = analyzeEffects(scene, RenderSettings{});
    expectState(effects, Effect::normalMap, true, "'bumpy'");
    expectState(effects, Effect::roughnessMap, true, "'bumpy'");
    expectState(effects, Effect::bumpMap, false, "no material used by an object has a bump map");
    expectState(effects, Effect::opacityMap, false, "no material used by an object has an opacity map");
    expectState(effects, Effect::texture, false, "no material used by an object has a texture");
}

// ---------------------------------------------------------------------------------------------
// Ray counters

TEST(EffectsTest, RayCountersAreZeroForEveryKindWhoseEffectIsOff) {
    const SceneDescription d = loadScene("scenes/default.json", 48, 36, 4);
    const RenderResult all = renderWith(d, "");
    ASSERT_GT(all.rays.shadow, 0u);
    ASSERT_GT(all.rays.reflection, 0u);
    ASSERT_GT(all.rays.refraction, 0u);

    const RenderResult noShadows = renderWith(d, "-shadows");
    EXPECT_EQ(noShadows.rays.shadow, 0u);
    EXPECT_EQ(noShadows.rays.reflection, all.rays.reflection);  // the paths do not depend on shadows
    EXPECT_EQ(noShadows.rays.refraction, all.rays.refraction);

    const RenderResult noReflection = renderWith(d, "-reflection");
    EXPECT_EQ(noReflection.rays.reflection, 0u);
    EXPECT_GT(noReflection.rays.refraction, 0u);

    const RenderResult noRefraction = renderWith(d, "-refraction");
    EXPECT_EQ(noRefraction.rays.refraction, 0u);
    EXPECT_GT(noRefraction.rays.reflection, 0u);  // glass still reflects by Fresnel

    const RenderResult none = renderWith(d, "-shadows,-reflection,-refraction");
    EXPECT_EQ(none.rays.shadow + none.rays.reflection + none.rays.refraction, 0u);
    EXPECT_EQ(none.rays.primary, 48u * 36u * 4u);

    // Area lights: their own shadow rays, none when turned off, and none in a scene without emitters.
    const SceneDescription area = loadScene("scenes/cornell-area.json", 24, 24, 1);
    const RenderResult lit = renderWith(area, "");
    EXPECT_GT(lit.rays.areaShadow, 0u);
    EXPECT_EQ(lit.rays.shadow, 0u);
    const RenderResult unlit = renderWith(area, "-area_lights");
    EXPECT_EQ(unlit.rays.areaShadow, 0u);
    EXPECT_EQ(unlit.rays.primary, lit.rays.primary);
    EXPECT_GT(countDifferentPixels(lit.image, unlit.image), 0u);
    EXPECT_EQ(all.rays.areaShadow, 0u);

    // Off by the analysis: no transparent material in the matte scene, no light in the second.
    const RenderResult matte = renderWith(loadText(matteFloorScene(occluder, oneLight)), "");
    EXPECT_EQ(matte.rays.reflection + matte.rays.refraction, 0u);
    EXPECT_EQ(renderWith(loadText(matteFloorScene(occluder, "[]")), "").rays.shadow, 0u);
}

// ---------------------------------------------------------------------------------------------
// Skipping unneeded work changes nothing

TEST(EffectsTest, AutoAndAllAreBitIdenticalWhereTheSkippedWorkContributesNothing) {
    // No mirror, glass or texture, and two lights that cannot light anything beside one that can.
    const SceneDescription d = loadText(matteFloorScene(occluder, R"([
        {"position": [0.6, 2, -0.4], "color": [1, 0.8, 0.6], "intensity": 5},
        {"position": [-1, 2, 0.5], "intensity": 0},
        {"position": [1, 3, 1], "color": 0, "intensity": 9}])"));
    const RenderResult automatic = renderWith(d, "");
    const RenderResult all = renderWith(d, "all");
    EXPECT_EQ(countDifferentPixels(automatic.image, all.image), 0u);
    EXPECT_GT(all.rays.shadow, automatic.rays.shadow);  // all traces toward the dark lights too
    EXPECT_EQ(renderWith(loadText(matteFloorScene(occluder, oneLight)), "").rays.shadow, automatic.rays.shadow);

    // The scenes in scenes/ (cornell has no texture; default needs every effect).
    for (const char* path : {"scenes/cornell.json", "scenes/default.json"}) {
        SCOPED_TRACE(path);
        const SceneDescription scene = loadScene(path, 48, 36, 1);
        const RenderResult a = renderWith(scene, "");
        const RenderResult b = renderWith(scene, "all");
        EXPECT_EQ(countDifferentPixels(a.image, b.image), 0u);
        EXPECT_EQ(a.rays.total(), b.rays.total());
    }
}

// ---------------------------------------------------------------------------------------------
// Turning an effect off removes exactly its contribution

TEST(EffectsTest, ShadowsOffEqualsTheSceneWithoutTheOccluderWhereverTheOccluderIsNotSeen) {
    const SceneDescription withOccluder = loadText(matteFloorScene(occluder, oneLight));
    const SceneDescription without = loadText(matteFloorScene("", oneLight));
    const RenderResult unshadowed = renderWith(withOccluder, "-shadows");
    const RenderResult shadowed = renderWith(withOccluder, "");
    const RenderResult open = renderWith(without, "");
    EXPECT_EQ(unshadowed.rays.shadow, 0u);

    // Pixels whose camera ray meets the floor in both scenes (same depth) must agree exactly.
    const Image depthWith = Renderer(withOccluder.scene, withOccluder.camera, withOccluder.render).renderAov(Aov::depth).image;
    const Image depthWithout = Renderer(without.scene, without.camera, without.render).renderAov(Aov::depth).image;
    std::size_t floorPixels = 0;
    std::size_t different = 0;
    std::size_t inShadow = 0;
    for (int y = 0; y < depthWith.height(); ++y) {
        for (int x = 0; x < depthWith.width(); ++x) {
            if (depthWith.at(x, y).x != depthWithout.at(x, y).x) {
                continue;  // the occluder itself
            }
            ++floorPixels;
            different += unshadowed.image.at(x, y) == open.image.at(x, y) ? 0 : 1;
            inShadow += shadowed.image.at(x, y) == open.image.at(x, y) ? 0 : 1;
        }
    }
    EXPECT_GT(floorPixels, 48u * 36u / 2);
    EXPECT_EQ(different, 0u);
    EXPECT_GT(inShadow, 0u);  // with shadows on, the occluder darkens some of them
}

TEST(EffectsTest, RefractionOffRemovesExactlyTheTransmittedTerm) {
    // L = (1 - T) ambient albedo + T (F background + (1 - F) background): off leaves the first two.
    const SceneDescription d = facingPlane(R"({"diffuse": 0.5, "transparency": 0.8, "ior": 1.5})");
    const RenderResult on = renderWith(d, "");
    const RenderResult off = renderWith(d, "-refraction");
    EXPECT_EQ(off.rays.refraction, 0u);
    EXPECT_EQ(off.rays.reflection, 40u * 30u);
    EXPECT_EQ(on.rays.refraction, 40u * 30u);
    const Camera camera(d.worldCamera, 40, 30);
    const glm::dvec3 background(0.2, 0.4, 0.6);
    for (int y = 0; y < 30; ++y) {
        for (int x = 0; x < 40; ++x) {
            const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            const double f = static_cast<double>(fresnelDielectric(-ray.direction.z, 1.0f / 1.5f));
            const glm::dvec3 local(0.2 * 0.1 * 0.5);
            EXPECT_TRUE(near(off.image.at(x, y), local + 0.8 * f * background, 1e-5)) << x << "," << y;
            EXPECT_TRUE(near(on.image.at(x, y) - off.image.at(x, y), 0.8 * (1.0 - f) * background, 1e-5)) << x << "," << y;
        }
    }
}

TEST(EffectsTest, ReflectionOffRemovesExactlyTheMirrorTerm) {
    const SceneDescription d = facingPlane(R"({"diffuse": 0.5, "reflectivity": 0.7})");
    const RenderResult on = renderWith(d, "");
    const RenderResult off = renderWith(d, "-reflection");
    EXPECT_EQ(off.rays.reflection, 0u);
    EXPECT_EQ(on.rays.reflection, 40u * 30u);
    for (int y = 0; y < 30; ++y) {
        for (int x = 0; x < 40; ++x) {
            EXPECT_TRUE(near(off.image.at(x, y), glm::dvec3(0.3 * 0.1 * 0.5), 1e-6)) << x << "," << y;
            EXPECT_TRUE(near(on.image.at(x, y) - off.image.at(x, y), 0.7 * glm::dvec3(0.2, 0.4, 0.6), 1e-5)) << x << "," << y;
        }
    }
    // Reflection and refraction both off leave what max_depth 0 leaves.
    const SceneDescription glass = facingPlane(R"({"diffuse": 0.5, "reflectivity": 0.3, "transparency": 0.5})");
    SceneDescription shallow = facingPlane(R"({"diffuse": 0.5, "reflectivity": 0.3, "transparency": 0.5})");
    shallow.render.maxDepth = 0;
    EXPECT_EQ(countDifferentPixels(renderWith(glass, "-reflection,-refraction").image, renderWith(shallow, "").image), 0u);
}

TEST(EffectsTest, TextureOffShowsTheMaterialsDiffuseColor) {
    const std::string scene = R"({
      "camera": {"eye": [0, 2, 2], "look_at": [0, 0, 0], "fov": 50},
      "image": {"width": 40, "height": 30, "spp": 1},
      "materials": {"m": {"diffuse": [0.3, 0.6, 0.9] TEXTURE}},
      "lights": [{"position": [1, 3, 1], "intensity": 8}],
      "objects": [{"type": "plane", "material": "m"}, {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "m"}]
    })";
    std::string textured = scene;
    textured.replace(textured.find("TEXTURE"), 7, R"(, "texture": {"type": "checkerboard", "scale": 2})");
    std::string plain = scene;
    plain.replace(plain.find("TEXTURE"), 7, "");
    const RenderResult off = renderWith(loadText(textured), "-texture");
    const RenderResult untextured = renderWith(loadText(plain), "");
    EXPECT_EQ(countDifferentPixels(off.image, untextured.image), 0u);
    EXPECT_GT(countDifferentPixels(renderWith(loadText(textured), "").image, untextured.image), 0u);
}

TEST(EffectsTest, AntiAliasingOffEqualsOneSamplePerPixel) {
    const SceneDescription nine = loadScene("scenes/default.json", 32, 24, 9);
    const SceneDescription one = loadScene("scenes/default.json", 32, 24, 1);
    const RenderResult off = renderWith(nine, "-anti_aliasing");
    EXPECT_EQ(countDifferentPixels(off.image, renderWith(one, "").image), 0u);
    EXPECT_EQ(off.rays.primary, 32u * 24u);
}

TEST(EffectsTest, LightFalloffOffGivesEverySurfaceFacingTheLightColorTimesIntensity) {
    const SceneDescription d = loadText(R"({
      "camera": {"eye": [0, 3, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
      "image": {"width": 40, "height": 30, "spp": 1},
      "render": {"ambient": 0},
      "materials": {"matte": {"diffuse": [0.7, 0.5, 0.3]}},
      "lights": [{"position": [0.6, 2, -0.4], "color": [1, 0.8, 0.6], "intensity": 5}],
      "objects": [{"type": "plane", "material": "matte"}]
    })");
    const RenderResult off = renderWith(d, "-light_falloff");
    const Camera camera(d.worldCamera, 40, 30);
    for (int y = 0; y < 30; ++y) {
        for (int x = 0; x < 40; ++x) {
            const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            const glm::dvec3 o(ray.origin);
            const glm::dvec3 dir(ray.direction);
            const glm::dvec3 point = o - (o.y / dir.y) * dir;
            const glm::dvec3 toLight = glm::dvec3(0.6, 2.0, -0.4) - point;
            const double cosine = toLight.y / glm::length(toLight);
            const glm::dvec3 expected = glm::dvec3(0.7, 0.5, 0.3) * glm::dvec3(1.0, 0.8, 0.6) * (5.0 * cosine);
            EXPECT_TRUE(near(off.image.at(x, y), expected, 1e-4)) << x << "," << y;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Scene file and command-line syntax

TEST(EffectsTest, SceneFileFalseTurnsAnEffectOffAndTheCommandLineOverridesIt) {
    const SceneDescription d = loadText(R"({
      "camera": {"eye": [0, 1, 3], "look_at": [0, 0, 0]},
      "image": {"width": 16, "height": 12},
      "effects": {"shadows": false, "reflection": true},
      "materials": {"mirror": {"reflectivity": 0.5}},
      "lights": [{"position": [0, 3, 0], "intensity": 5}],
      "objects": [{"type": "plane"}, {"type": "sphere", "material": "mirror"}]
    })");
    const EffectSet fromFile = analyzeEffects(d.scene, d.render, d.effects);
    expectState(fromFile, Effect::shadows, false, "turned off by the scene file");
    expectState(fromFile, Effect::reflection, true, "'mirror'");  // true is auto
    EXPECT_EQ(renderWith(d, "").rays.shadow, 0u);
    EXPECT_GT(renderWith(d, "+shadows").rays.shadow, 0u);
}

TEST(EffectsTest, SceneFileRejectsUnknownAndUnchangeableEffects) {
    const auto loadError = [](const std::string& effects) -> std::string {
        try {
            loadText(R"({"camera": {"eye": [0, 1, 3], "look_at": [0, 0, 0]}, "effects": )" + effects + "}");
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::badInput);
            return error.what();
        }
        return "no error";
    };
    EXPECT_NE(loadError(R"({"shadow": false})").find("/effects/shadow: unknown key 'shadow' (did you mean 'shadows'?)"),
              std::string::npos);
    EXPECT_NE(loadError(R"({"shadows": 0})").find("/effects/shadows: expected true or false"), std::string::npos);
    EXPECT_NE(loadError(R"({"smooth_shading": false})").find("reported only"), std::string::npos);
}

TEST(EffectsTest, EffectListsAreReadLeftToRightAndBadNamesAreUsageErrors) {
    const EffectRequests requests = requestsFrom("all, -shadows,+texture");
    EXPECT_EQ(requests[static_cast<std::size_t>(Effect::shadows)].mode, EffectMode::off);
    EXPECT_EQ(requests[static_cast<std::size_t>(Effect::reflection)].mode, EffectMode::forced);
    EXPECT_EQ(requests[static_cast<std::size_t>(Effect::texture)].mode, EffectMode::forced);
    EXPECT_EQ(requests[static_cast<std::size_t>(Effect::normalMap)].mode, EffectMode::forced);
    EXPECT_EQ(requestsFrom("-normal_map")[static_cast<std::size_t>(Effect::normalMap)].mode, EffectMode::off);

    const auto usage = [](const std::string& list) -> std::string {
        try {
            requestsFrom(list);
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::usage);
            return error.what();
        }
        return "no error";
    };
    EXPECT_EQ(usage("-shdows"), "--effects: unknown effect '-shdows' (did you mean 'shadows'?)");
    EXPECT_NE(usage("-zzz").find("known: all, shadows, reflection"), std::string::npos);
    EXPECT_NE(usage("-shadows,,-texture").find("empty effect name"), std::string::npos);
    EXPECT_NE(usage("-smooth_shading").find("reported only"), std::string::npos);
}

// Runs the tessera binary with `arguments` in a fresh temporary folder (and a mesh cache there);
// returns the exit code and
// fills `out` with stdout and stderr together.
int runTessera(const std::string& arguments, std::string& out) {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path folder = fs::temp_directory_path() /
                            ("tessera-EffectsTest-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(folder);
    fs::create_directories(folder);
    const fs::path capture = folder / "output.txt";
    // The run's own mesh cache, removed with the folder.
    const std::string command = "cd '" + folder.string() + "' && XDG_CACHE_HOME='" + (folder / "cache").string() +
                                "' '" + TESSERA_BINARY + "' " + arguments + " > '" + capture.string() +
                                "' 2>&1 < /dev/null";
    const int status = std::system(command.c_str());
    std::ifstream in(capture);
    std::ostringstream text;
    text << in.rdbuf();
    out = text.str();
    fs::remove_all(folder);
    return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(EffectsTest, CommandLineRejectsBadEffectNamesWithExitCodeTwo) {
    const std::string scene = std::string("'") + TESSERA_SOURCE_DIR + "/scenes/cornell.json'";
    std::string out;
    EXPECT_EQ(runTessera("render " + scene + " --effects=-shdows -o x.png", out), 2) << out;
    EXPECT_NE(out.find("did you mean 'shadows'?"), std::string::npos) << out;
    EXPECT_EQ(runTessera("bench effects " + scene + " --effects=+refractoin", out), 2) << out;
    EXPECT_NE(out.find("did you mean 'refraction'?"), std::string::npos) << out;
    EXPECT_EQ(runTessera("info " + scene + " --effects=-smooth_shading", out), 2) << out;
}

TEST(EffectsTest, InfoSummaryAndStatsListTheEffectsWithTheirReasons) {
    const std::string scene = std::string("'") + TESSERA_SOURCE_DIR + "/scenes/cornell.json'";
    std::string out;
    ASSERT_EQ(runTessera("info " + scene, out), 0) << out;
    EXPECT_NE(out.find("texture: off (no material used by an object has a texture (texture, map_Kd))"), std::string::npos) << out;
    // Each statement named once, though the bump map's scene key and MTL statement are both "bump".
    EXPECT_NE(out.find("has a bump map (bump, map_bump))"), std::string::npos) << out;
    EXPECT_NE(out.find("refraction: on (transparent: 'glass')"), std::string::npos) << out;

    const fs::path stats = fs::temp_directory_path() / ("tessera-EffectsTest-stats-" + std::to_string(::getpid()) + ".json");
    ASSERT_EQ(runTessera("render " + scene + " --width 16 --height 12 --spp 1 --effects=-shadows -o x.png --stats '" +
                             stats.string() + "'",
                         out),
              0)
        << out;
    EXPECT_NE(out.find("shadows: off (turned off by --effects)"), std::string::npos) << out;
    std::ifstream in(stats);
    const nlohmann::json json = nlohmann::json::parse(in);
    fs::remove(stats);
    EXPECT_EQ(json["effects"]["shadows"], false);
    EXPECT_EQ(json["effects"]["refraction"], true);
    EXPECT_EQ(json["effects"]["texture"], false);
    EXPECT_EQ(json["effects"].size(), effectCount);
    EXPECT_EQ(json["rays"]["shadow"], 0);
}

}  // namespace
