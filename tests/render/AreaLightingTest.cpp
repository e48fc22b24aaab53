// Area lights in the renderer: the radiance a diffuse floor takes from a sphere light and a quad
// light against closed forms, soft shadows (a penumbra between umbra and full light), emitters seen
// from their emitting side only, images independent of threads and tiles, the light_samples
// setting's checks, the scene file's quad_light and sphere_light, and the McGuire Cornell boxes lit
// by their own emitters.
#include "tessera/core/Error.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Effects.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/RenderSettings.hpp"

#include <glm/geometric.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace tessera;
namespace fs = std::filesystem;

constexpr double pi = 3.14159265358979323846;

SceneDescription loadText(const std::string& json) {
    return loadSceneText(json, "test.json", "");
}

// The radiance along the ray from `from` toward `to` (render space: the scenes put the eye at the
// origin, so that render space is world space).
glm::vec3 radianceToward(const Renderer& renderer, const glm::vec3& from, const glm::vec3& to, RayCounters& rays) {
    return renderer.radiance({from, glm::normalize(to - from)}, 0, rays);
}

// A white floor (albedo 1) at y = -1 lit by nothing but `light` (JSON of one object).
std::string floorUnder(const std::string& light, int lightSamples) {
    return R"({
      "camera": {"eye": [0, 0, 0], "look_at": [0, -1, 1]},
      "image": {"width": 8, "height": 8},
      "render": {"ambient": 0, "background": 0, "light_samples": )" +
           std::to_string(lightSamples) + R"(},
      "materials": {"white": {"diffuse": 1, "specular": 0}},
      "objects": [{"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "white"}, )" +
           light + "]}";
}

// A Lambertian floor of albedo 1 facing a sphere of radiance Le, radius R, center at distance d
// along its normal: E = pi Le (R/d)^2, so its radiance is E / pi = Le (R/d)^2.
TEST(AreaLightingTest, FloorUnderASphereLightHasRadianceLeTimesRadiusOverDistanceSquared) {
    const SceneDescription d =
        loadText(floorUnder(R"({"type": "sphere_light", "center": [0, 1, 0], "radius": 0.5, "emission": [2, 1, 4]})", 256));
    const Renderer renderer(d.scene, d.camera, d.render);
    ASSERT_TRUE(renderer.effects().on(Effect::areaLights));
    RayCounters rays;
    const glm::vec3 l = radianceToward(renderer, glm::vec3(0.0f, 0.0f, 2.0f), glm::vec3(0.0f, -1.0f, 0.0f), rays);
    const double falloff = (0.5 / 2.0) * (0.5 / 2.0);
    EXPECT_NEAR(l.x / (2.0 * falloff), 1.0, 0.01);
    EXPECT_NEAR(l.y / (1.0 * falloff), 1.0, 0.01);
    EXPECT_NEAR(l.z / (4.0 * falloff), 1.0, 0.01);
    EXPECT_EQ(rays.areaShadow, 256u);  // every sample of the cone reaches the floor's side
    EXPECT_EQ(rays.shadow, 0u);        // no point light
}

// Under one corner of a parallel a x b rectangle at height h the radiance is Le * F, F the
// differential form factor (Howell's catalog, B-3).
TEST(AreaLightingTest, FloorUnderAQuadLightCornerHasRadianceLeTimesTheFormFactor) {
    const SceneDescription d = loadText(floorUnder(
        R"({"type": "quad_light", "corner": [0, 1, 0], "edge1": [1, 0, 0], "edge2": [0, 0, 2], "emission": 3})", 256));
    const Renderer renderer(d.scene, d.camera, d.render);
    RayCounters rays;
    const glm::vec3 l = radianceToward(renderer, glm::vec3(-1.0f, 0.0f, -1.0f), glm::vec3(0.0f, -1.0f, 0.0f), rays);
    const double x = 1.0 / 2.0;
    const double y = 2.0 / 2.0;
    const double sx = std::sqrt(1.0 + x * x);
    const double sy = std::sqrt(1.0 + y * y);
    const double formFactor = (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2.0 * pi);
    EXPECT_NEAR(l.x / (3.0 * formFactor), 1.0, 0.01);
}

// A quad light over a floor and a square occluder halfway between them, bigger than the light seen
// from below its center: the floor's visibility (radiance with the occluder over radiance without)
// is 0 in the umbra, 1 beyond the penumbra, and in between across it, rising outward.
TEST(AreaLightingTest, AnOccluderUnderAQuadLightCastsASoftShadow) {
    const std::string floor = R"({"type": "plane", "point": [0, -3, 0], "normal": [0, 1, 0], "material": "white"})";
    const std::string light =
        R"({"type": "quad_light", "corner": [-0.5, -1, -0.5], "edge1": [1, 0, 0], "edge2": [0, 0, 1], "emission": 10})";
    const std::string occluder = R"({"type": "cube", "center": [0, -2, 0], "size": [0.6, 0.02, 0.6], "material": "white"})";
    const auto scene = [&](bool occluded) {
        return R"({"camera": {"eye": [0, 0, 0], "look_at": [0, -1, 1]}, "image": {"width": 8, "height": 8},
          "render": {"ambient": 0, "background": 0, "light_samples": 64},
          "materials": {"white": {"diffuse": 0.8, "specular": 0}},
          "objects": [)" + floor + ", " + light + (occluded ? ", " + occluder : std::string()) + "]}";
    };
    const SceneDescription open = loadText(scene(false));
    const SceneDescription shadowed = loadText(scene(true));
    const Renderer lit(open.scene, open.camera, open.render);
    const Renderer shaded(shadowed.scene, shadowed.camera, shadowed.render);
    // From the occluder's geometry: the umbra ends at x = 0.1 and the penumbra at x = 1.1.
    std::vector<double> visibility;
    for (int i = 0; i <= 20; ++i) {
        const glm::vec3 point(0.1f * static_cast<float>(i), -3.0f, 0.0f);
        const glm::vec3 from = point + glm::vec3(0.0f, 0.5f, 3.0f);  // below the occluder and the light
        RayCounters rays;
        const double full = radianceToward(lit, from, point, rays).x;
        ASSERT_GT(full, 0.0);
        visibility.push_back(radianceToward(shaded, from, point, rays).x / full);
    }
    EXPECT_LT(visibility.front(), 0.02);
    EXPECT_NEAR(visibility.back(), 1.0, 1e-6);
    int penumbra = 0;
    for (std::size_t i = 0; i < visibility.size(); ++i) {
        penumbra += visibility[i] > 0.1 && visibility[i] < 0.9 ? 1 : 0;
        if (i > 0) {
            EXPECT_GE(visibility[i], visibility[i - 1] - 0.05) << "at x = " << 0.1 * static_cast<double>(i);
        }
    }
    EXPECT_GE(penumbra, 5);
}

// Emitters glow on the side they light: a quad light emitting down shows its emission to a ray
// from below and nothing to one from above.
TEST(AreaLightingTest, AnEmitterIsSeenFromItsEmittingSideOnly) {
    const SceneDescription d = loadText(R"({
      "camera": {"eye": [0, 0, 0], "look_at": [0, 1, 0], "up": [0, 0, 1]}, "image": {"width": 8, "height": 8},
      "render": {"ambient": 0, "background": 0},
      "objects": [{"type": "quad_light", "corner": [-1, 1, -1], "edge1": [2, 0, 0], "edge2": [0, 0, 2],
                   "emission": [2, 3, 4]}]})");
    const Renderer renderer(d.scene, d.camera, d.render);
    RayCounters rays;
    EXPECT_EQ(renderer.radiance({glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f)}, 0, rays), glm::vec3(2.0f, 3.0f, 4.0f));
    EXPECT_EQ(renderer.radiance({glm::vec3(0.0f, 2.0f, 0.0f), glm::vec3(0.0f, -1.0f, 0.0f)}, 0, rays), glm::vec3(0.0f));
}

TEST(AreaLightingTest, ImagesAreBitIdenticalForAnyThreadCountAndTileSize) {
    SceneDescription d = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/cornell-area.json");
    d.render.width = 40;
    d.render.height = 36;
    d.render.spp = 4;
    d.render.lightSamples = 4;
    RenderSettings one = d.render;
    one.threads = 1;
    one.tileSize = 16;
    RenderSettings many = d.render;
    many.threads = 3;
    many.tileSize = 7;
    const RenderResult a = Renderer(d.scene, d.camera, one).render();
    const RenderResult b = Renderer(d.scene, d.camera, many).render();
    ASSERT_GT(a.rays.areaShadow, 0u);
    EXPECT_EQ(a.rays.areaShadow, b.rays.areaShadow);
    for (int y = 0; y < a.image.height(); ++y) {
        for (int x = 0; x < a.image.width(); ++x) {
            ASSERT_EQ(a.image.at(x, y), b.image.at(x, y)) << "pixel " << x << ", " << y;
        }
    }
}

TEST(AreaLightingTest, MoreLightSamplesTraceMoreAreaShadowRaysAndConvergeOnOneAnswer) {
    SceneDescription d = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/cornell-area.json");
    d.render.width = 24;
    d.render.height = 24;
    d.render.spp = 1;
    const auto renderWith = [&](int samples, std::uint64_t seed) {
        RenderSettings settings = d.render;
        settings.lightSamples = samples;
        settings.seed = seed;
        return Renderer(d.scene, d.camera, settings).render();
    };
    const auto rmse = [](const Image& a, const Image& b) {
        double sum = 0.0;
        for (int y = 0; y < a.height(); ++y) {
            for (int x = 0; x < a.width(); ++x) {
                const glm::vec3 e = a.at(x, y) - b.at(x, y);
                sum += glm::dot(e, e);
            }
        }
        return std::sqrt(sum / (3.0 * a.width() * a.height()));
    };
    const RenderResult reference = renderWith(1024, 1);
    const RenderResult one = renderWith(1, 2);
    const RenderResult many = renderWith(64, 2);
    // One shadow ray per sample that faces the surface: 64 times as many, but for the points that
    // see part of the light behind their own plane (the spheres), where the share varies.
    EXPECT_NEAR(static_cast<double>(many.rays.areaShadow) / static_cast<double>(one.rays.areaShadow), 64.0, 3.2);
    EXPECT_LT(rmse(many.image, reference.image), 0.5 * rmse(one.image, reference.image));
}

// The scene file and the flag share one check and one message.
TEST(AreaLightingTest, LightSamplesMustBeAPerfectSquareInRangeFromTheFileAndTheFlagAlike) {
    for (const int bad : {0, 5, 2048}) {
        SCOPED_TRACE(bad);
        std::string fileMessage;
        try {
            loadText(R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "render": {"light_samples": )" +
                     std::to_string(bad) + "}}");
            ADD_FAILURE() << "loaded";
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::badInput);
            fileMessage = error.what();
        }
        RenderSettings settings;
        settings.lightSamples = bad;
        std::string flagMessage;
        try {
            validateRenderSettings(settings, SettingsOrigin::commandLine, "test.json");
            ADD_FAILURE() << "accepted";
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::usage);
            flagMessage = error.what();
        }
        const std::string what = "must be a perfect square in [1, 1024]";
        EXPECT_NE(fileMessage.find("/render/light_samples"), std::string::npos) << fileMessage;
        EXPECT_NE(flagMessage.find("--light-samples"), std::string::npos) << flagMessage;
        const std::string fileWhat = fileMessage.substr(fileMessage.find(what));
        EXPECT_EQ(flagMessage.substr(flagMessage.find(what)), fileWhat);
        EXPECT_NE(fileWhat.find("got " + std::to_string(bad)), std::string::npos) << fileWhat;
    }
    RenderSettings fine;
    fine.lightSamples = 9;
    EXPECT_NO_THROW(validateRenderSettings(fine, SettingsOrigin::commandLine, "test.json"));
}

TEST(AreaLightingTest, AQuadLightNeedsTwoEdgesThatSpanAnAreaAndAnEmission) {
    const auto failure = [](const std::string& object) {
        try {
            loadText(R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "objects": [)" + object + "]}");
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::badInput);
            return std::string(error.what());
        }
        return std::string("loaded");
    };
    const std::string parallel =
        failure(R"({"type": "quad_light", "corner": [0, 0, 0], "edge1": [1, 0, 0], "edge2": [2, 0, 0], "emission": 1})");
    EXPECT_NE(parallel.find("/objects/0/edge2"), std::string::npos) << parallel;
    EXPECT_NE(parallel.find("parallel"), std::string::npos) << parallel;
    const std::string dark = failure(R"({"type": "quad_light", "corner": [0, 0, 0], "edge1": [1, 0, 0], "edge2": [0, 1, 0]})");
    EXPECT_NE(dark.find("emission"), std::string::npos) << dark;
    const std::string typo = failure(R"({"type": "sphere_light", "radius": 1, "emision": 1})");
    EXPECT_NE(typo.find("emision"), std::string::npos) << typo;
}

// ------------------------------------------------------------------------------------------------
// The McGuire Cornell boxes (../shared/scenes/cornell-box), lit by their own "light" material (Ke).
// In a Whitted tracer the ceiling, above the downward light, gets only the ambient term; the floor
// and the walls get the area light.

const fs::path cornellFolder = fs::path(TESSERA_SOURCE_DIR) / ".." / "shared" / "scenes" / "cornell-box";

// `surfaces`: the materials most of whose pixels must be lit.
void renderCornellBox(const std::string& file, const std::vector<std::string>& surfaces) {
    if (!fs::exists(cornellFolder)) {
        GTEST_SKIP() << cornellFolder << " is absent (a fresh clone has no third-party scenes)";
    }
    const fs::path path = cornellFolder / file;
    ASSERT_TRUE(fs::exists(path)) << path;
    const nlohmann::json scene = {
        {"camera", {{"eye", {0.0, 1.0, 3.4}}, {"look_at", {0.0, 1.0, 0.0}}, {"fov", 40}}},
        {"image", {{"width", 32}, {"height", 32}, {"spp", 1}}},
        {"render", {{"max_depth", 3}, {"light_samples", 4}}},
        {"objects", nlohmann::json::array({{{"type", "mesh"}, {"file", fs::absolute(path).string()}}})},
    };
    const SceneDescription d = loadSceneText(scene.dump(), "cornell.json", "");
    const EffectSet effects = analyzeEffects(d.scene, d.render);
    ASSERT_TRUE(effects.on(Effect::areaLights)) << effects.state(Effect::areaLights).reason;
    EXPECT_NE(effects.state(Effect::areaLights).reason.find(file + "/light'"), std::string::npos)
        << effects.state(Effect::areaLights).reason;
    const Renderer renderer(d.scene, d.camera, d.render, effects);
    const RenderResult image = renderer.render();
    EXPECT_EQ(image.nanPixels, 0u);
    for (int y = 0; y < image.image.height(); ++y) {
        for (int x = 0; x < image.image.width(); ++x) {
            const glm::vec3 c = image.image.at(x, y);
            ASSERT_TRUE(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z)) << x << ", " << y;
        }
    }
    EXPECT_GT(image.rays.areaShadow, 0u);

    // Each pixel center's first hit names a surface; the area light must add to most pixels of the
    // floor and of each wall, and the ceiling must not be black.
    EffectRequests off;
    off[static_cast<std::size_t>(Effect::areaLights)] = {EffectMode::off, "--effects"};
    const Renderer unlit(d.scene, d.camera, d.render, analyzeEffects(d.scene, d.render, off));
    std::map<std::string, int> seen;
    std::map<std::string, int> lit;
    for (int y = 0; y < image.image.height(); ++y) {
        for (int x = 0; x < image.image.width(); ++x) {
            const Ray ray = renderer.camera().generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            SurfaceHit hit;
            if (!d.scene.intersect(ray, std::numeric_limits<float>::infinity(), hit)) {
                continue;
            }
            // MTL materials are named "<obj file name>/<material name>".
            const std::string& full = d.scene.material(hit.materialIndex).name;
            const std::string name = full.substr(full.find('/') + 1);
            RayCounters rays;
            const glm::vec3 withLight = renderer.radiance(ray, 0, rays);
            const glm::vec3 without = unlit.radiance(ray, 0, rays);
            ++seen[name];
            const bool brighter = name == "ceiling" ? withLight.x > 0.0f
                                                    : withLight.x + withLight.y + withLight.z >
                                                          without.x + without.y + without.z + 0.05f;
            lit[name] += brighter ? 1 : 0;
        }
    }
    for (const std::string& surface : surfaces) {
        SCOPED_TRACE(surface);
        ASSERT_GT(seen[surface], 0);
        EXPECT_GT(2 * lit[surface], seen[surface]) << lit[surface] << " of " << seen[surface] << " pixels lit";
    }
}

TEST(AreaLightingTest, CornellBoxOriginalIsLitByItsOwnLight) {
    renderCornellBox("CornellBox-Original.obj", {"floor", "leftWall", "rightWall", "backWall", "ceiling"});
}

TEST(AreaLightingTest, CornellBoxSphereIsLitByItsOwnLight) {
    renderCornellBox("CornellBox-Sphere.obj", {"floor", "leftWall", "rightWall", "backWall", "ceiling"});
}

TEST(AreaLightingTest, CornellBoxWaterIsLitByItsOwnLight) {
    // The water hides the floor, and passes a tenth of the light (Tf 0.1) at each surface.
    renderCornellBox("CornellBox-Water.obj", {"leftWall", "rightWall", "backWall", "ceiling"});
}

}  // namespace
