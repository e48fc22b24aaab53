// Renderer tests: known-answer shading, shadows, mirrors, glass, determinism across threads and
// tiles, sampling positions, AOVs and ray counters. Scenes are written as JSON text and loaded with
// loadSceneText, so each test states its whole world in one place.
#include "tessera/appearance/Material.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/core/Ray.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/RayCounters.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/Camera.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace {

using namespace tessera;
namespace fs = std::filesystem;

SceneDescription loadText(const std::string& json) {
    return loadSceneText(json, "test.json", "");
}

glm::dvec3 toDouble(const glm::vec3& v) {
    return {static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z)};
}

bool allFinite(const glm::vec3& c) {
    return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}

// |actual - expected| <= relative * |expected| on each channel (plus a tiny absolute floor for zeros).
::testing::AssertionResult nearRelative(const glm::vec3& actual, const glm::dvec3& expected, double relative) {
    for (int c = 0; c < 3; ++c) {
        const double a = static_cast<double>(actual[c]);
        const double e = expected[c];
        if (!(std::fabs(a - e) <= relative * std::fabs(e) + 1e-12)) {
            return ::testing::AssertionFailure()
                   << "channel " << c << ": got " << a << ", expected " << e << " (relative error "
                   << (e != 0.0 ? std::fabs(a - e) / std::fabs(e) : std::fabs(a - e)) << ")";
        }
    }
    return ::testing::AssertionSuccess();
}

void expectIdentical(const RenderResult& a, const RenderResult& b) {
    ASSERT_EQ(a.image.width(), b.image.width());
    ASSERT_EQ(a.image.height(), b.image.height());
    EXPECT_EQ(countDifferentPixels(a.image, b.image), 0u);
    EXPECT_EQ(a.rays.primary, b.rays.primary);
    EXPECT_EQ(a.rays.shadow, b.rays.shadow);
    EXPECT_EQ(a.rays.reflection, b.rays.reflection);
    EXPECT_EQ(a.rays.refraction, b.rays.refraction);
    EXPECT_EQ(a.nanPixels, b.nanPixels);
}

// The point where a ray meets the plane y = 0, exactly on the plane; false when it does not.
bool hitGround(const Ray& ray, glm::dvec3& point, double& t) {
    const glm::dvec3 o = toDouble(ray.origin);
    const glm::dvec3 d = toDouble(ray.direction);
    if (!(d.y < 0.0)) {
        return false;
    }
    t = -o.y / d.y;
    point = o + t * d;
    point.y = 0.0;
    return true;
}

// Lambertian radiance from one point light on the plane y = 0 with normal +y, no ambient.
glm::dvec3 lambert(const glm::dvec3& point, const glm::dvec3& albedo, const glm::dvec3& lightPosition,
                   const glm::dvec3& lightColor, double intensity) {
    const glm::dvec3 toLight = lightPosition - point;
    const double distanceSquared = glm::dot(toLight, toLight);
    const double cosine = toLight.y / std::sqrt(distanceSquared);
    return albedo * lightColor * (intensity * cosine / distanceSquared);
}

// Shortest distance from `center` to the segment a-b.
double distanceToSegment(const glm::dvec3& center, const glm::dvec3& a, const glm::dvec3& b) {
    const glm::dvec3 ab = b - a;
    const double s = std::clamp(glm::dot(center - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
    return glm::length(a + s * ab - center);
}

// Shortest distance from `center` to the half line origin + t direction, t >= 0 (unit direction).
double distanceToHalfLine(const glm::dvec3& center, const glm::dvec3& origin, const glm::dvec3& direction) {
    const double s = std::max(0.0, glm::dot(center - origin, direction));
    return glm::length(origin + s * direction - center);
}

RenderResult renderWith(const SceneDescription& description, const RenderSettings& settings) {
    return Renderer(description.scene, description.camera, settings).render();
}

SceneDescription smallDefaultScene(int width, int height, int spp) {
    SceneDescription description = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/default.json");
    description.render.width = width;
    description.render.height = height;
    description.render.spp = spp;
    return description;
}

// A matte plane y = 0 seen straight from above, lit by one point light (no ambient, no background).
const char* const matteGroundScene = R"({
  "camera": {"eye": [0, 3, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
  "image": {"width": 48, "height": 40, "spp": 1},
  "render": {"ambient": 0, "background": 0, "max_depth": 5},
  "materials": {"matte": {"diffuse": [0.7, 0.5, 0.3], "specular": 0}},
  "lights": [{"position": [0.6, 2, -0.4], "color": [1, 0.8, 0.6], "intensity": 5}],
  "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "matte"}]
})";

// ---------------------------------------------------------------------------------------------
// Known answers

TEST(RenderTest, DiffusePlaneUnderPointLightMatchesAnalyticRadianceAtEveryPixel) {
    const SceneDescription description = loadText(matteGroundScene);
    const RenderResult result = renderWith(description, description.render);
    const Camera camera(description.worldCamera, description.render.width, description.render.height);
    const glm::dvec3 albedo(0.7, 0.5, 0.3);
    const glm::dvec3 lightPosition(0.6, 2.0, -0.4);
    const glm::dvec3 lightColor(1.0, 0.8, 0.6);

    ASSERT_EQ(result.image.width(), 48);
    ASSERT_EQ(result.image.height(), 40);
    int checked = 0;
    for (int y = 0; y < result.image.height(); ++y) {
        for (int x = 0; x < result.image.width(); ++x) {
            const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            glm::dvec3 point;
            double t = 0.0;
            ASSERT_TRUE(hitGround(ray, point, t)) << "pixel " << x << "," << y;
            const glm::dvec3 expected = lambert(point, albedo, lightPosition, lightColor, 5.0);
            EXPECT_TRUE(nearRelative(result.image.at(x, y), expected, 1e-4)) << "pixel " << x << "," << y;
            ++checked;
        }
    }
    EXPECT_EQ(checked, 48 * 40);
    EXPECT_EQ(result.nanPixels, 0u);
}

TEST(RenderTest, ExposureOfOneStopDoublesEveryPixel) {
    const SceneDescription description = loadText(matteGroundScene);
    RenderSettings brighter = description.render;
    brighter.exposure = 1.0f;
    const RenderResult base = renderWith(description, description.render);
    const RenderResult doubled = renderWith(description, brighter);
    std::size_t wrong = 0;
    for (int y = 0; y < base.image.height(); ++y) {
        for (int x = 0; x < base.image.width(); ++x) {
            const glm::vec3 expected = base.image.at(x, y) * 2.0f;
            const glm::vec3& actual = doubled.image.at(x, y);
            if (!(actual.x == expected.x && actual.y == expected.y && actual.z == expected.z)) {
                ++wrong;
            }
        }
    }
    EXPECT_EQ(wrong, 0u);
}

TEST(RenderTest, WithoutLightsHitPixelsShowOnlyAmbientTimesAlbedoAndMissesShowBackground) {
    // Tilted camera: the upper rows look above the horizon and miss the plane.
    const SceneDescription description = loadText(R"({
      "camera": {"eye": [0, 1, 2], "look_at": [0, 0.5, 0], "fov": 60},
      "image": {"width": 40, "height": 30, "spp": 1},
      "render": {"ambient": [0.2, 0.3, 0.4], "background": [0.1, 0.2, 0.3], "max_depth": 5},
      "materials": {"m": {"ambient": [0.5, 1, 0.25], "diffuse": [0.8, 0.6, 0.4], "specular": 0.7}},
      "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "m"}]
    })");
    const RenderResult result = renderWith(description, description.render);
    const Camera camera(description.worldCamera, 40, 30);
    const glm::vec3 ambientTerm = glm::vec3(0.2f, 0.3f, 0.4f) * glm::vec3(0.5f, 1.0f, 0.25f) * glm::vec3(0.8f, 0.6f, 0.4f);
    const glm::vec3 background(0.1f, 0.2f, 0.3f);
    int hits = 0;
    int misses = 0;
    for (int y = 0; y < 30; ++y) {
        for (int x = 0; x < 40; ++x) {
            const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            glm::dvec3 point;
            double t = 0.0;
            const bool hit = hitGround(ray, point, t);
            const glm::vec3 expected = hit ? ambientTerm : background;
            hit ? ++hits : ++misses;
            const glm::vec3& actual = result.image.at(x, y);
            EXPECT_FLOAT_EQ(actual.x, expected.x) << "pixel " << x << "," << y << (hit ? " (hit)" : " (miss)");
            EXPECT_FLOAT_EQ(actual.y, expected.y) << "pixel " << x << "," << y << (hit ? " (hit)" : " (miss)");
            EXPECT_FLOAT_EQ(actual.z, expected.z) << "pixel " << x << "," << y << (hit ? " (hit)" : " (miss)");
        }
    }
    EXPECT_GT(hits, 100);
    EXPECT_GT(misses, 100);
    EXPECT_EQ(result.rays.shadow, 0u);
    EXPECT_EQ(result.rays.reflection, 0u);
    EXPECT_EQ(result.rays.refraction, 0u);
}

TEST(RenderTest, SphereBetweenLightAndPlaneLeavesOnlyAmbientInItsShadowAndFullLightElsewhere) {
    const SceneDescription description = loadText(R"({
      "camera": {"eye": [0, 3, 5], "look_at": [0, 0, 0], "fov": 50},
      "image": {"width": 64, "height": 48, "spp": 1},
      "render": {"ambient": 0.1, "background": 0, "max_depth": 3},
      "materials": {"matte": {"diffuse": [0.6, 0.6, 0.6], "specular": 0},
                    "ball": {"diffuse": [0.2, 0.4, 0.8], "specular": 0}},
      "lights": [{"position": [0, 4, 0], "intensity": 12}],
      "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "matte"},
                  {"type": "sphere", "center": [0, 2, 0], "radius": 0.5, "material": "ball"}]
    })");
    const RenderResult result = renderWith(description, description.render);
    const Camera camera(description.worldCamera, 64, 48);
    const glm::dvec3 center(0.0, 2.0, 0.0);
    const double radius = 0.5;
    const glm::dvec3 light(0.0, 4.0, 0.0);
    const glm::dvec3 albedo(0.6);
    const glm::dvec3 ambientTerm = 0.1 * albedo;
    int shadowed = 0;
    int lit = 0;
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 64; ++x) {
            const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            // Skip pixels that see the sphere itself, or come close to its silhouette.
            if (distanceToHalfLine(center, toDouble(ray.origin), toDouble(ray.direction)) < radius * 1.02) {
                continue;
            }
            glm::dvec3 point;
            double t = 0.0;
            if (!hitGround(ray, point, t)) {
                continue;
            }
            const double clearance = distanceToSegment(center, point, light);
            if (std::fabs(clearance - radius) < 0.02) {
                continue;  // on the shadow's edge: float rounding may go either way
            }
            const glm::vec3& actual = result.image.at(x, y);
            if (clearance < radius) {
                ++shadowed;
                EXPECT_TRUE(nearRelative(actual, ambientTerm, 1e-5)) << "shadowed pixel " << x << "," << y;
            } else {
                ++lit;
                const glm::dvec3 expected = ambientTerm + lambert(point, albedo, light, glm::dvec3(1.0), 12.0);
                EXPECT_TRUE(nearRelative(actual, expected, 1e-4)) << "lit pixel " << x << "," << y;
            }
        }
    }
    EXPECT_GT(shadowed, 20);
    EXPECT_GT(lit, 200);
    EXPECT_GT(result.rays.shadow, 0u);
}

// A shadow ray ends at its light: a ceiling above the lamp (a plane over the whole scene, facing the
// light) is behind the light as seen from the floor and must not darken it. A shadow query of
// unbounded length would find that ceiling from every floor point and leave the floor black.
TEST(RenderTest, OccluderBehindThePointLightCastsNoShadowAndTheFloorGetsTheFullAnalyticRadiance) {
    const SceneDescription description = loadText(R"({
      "camera": {"eye": [0, 1.5, 3], "look_at": [0, 0, 0], "fov": 70},
      "image": {"width": 48, "height": 36, "spp": 1},
      "render": {"ambient": 0, "background": 0, "max_depth": 3},
      "materials": {"matte": {"diffuse": [0.7, 0.5, 0.3], "specular": 0},
                    "ceiling": {"diffuse": 0.5, "specular": 0}},
      "lights": [{"position": [0.3, 1, -0.2], "color": [1, 0.8, 0.6], "intensity": 3}],
      "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "matte"},
                  {"type": "plane", "point": [0, 2, 0], "normal": [0, -1, 0], "material": "ceiling"},
                  {"type": "sphere", "center": [0.3, 1.6, -0.2], "radius": 0.3, "material": "ceiling"}]
    })");
    const RenderResult result = renderWith(description, description.render);
    const Camera camera(description.worldCamera, 48, 36);
    const glm::dvec3 albedo(0.7, 0.5, 0.3);
    const glm::dvec3 light(0.3, 1.0, -0.2);
    int floorPixels = 0;
    for (int y = 0; y < 36; ++y) {
        for (int x = 0; x < 48; ++x) {
            const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            // Skip pixels that see the ball above the lamp (or come close to its silhouette).
            if (distanceToHalfLine(glm::dvec3(0.3, 1.6, -0.2), toDouble(ray.origin), toDouble(ray.direction)) < 0.31) {
                continue;
            }
            glm::dvec3 point;
            double t = 0.0;
            if (!hitGround(ray, point, t)) {
                continue;
            }
            ++floorPixels;
            const glm::dvec3 expected = lambert(point, albedo, light, glm::dvec3(1.0, 0.8, 0.6), 3.0);
            EXPECT_TRUE(nearRelative(result.image.at(x, y), expected, 1e-4)) << "floor pixel " << x << "," << y;
        }
    }
    EXPECT_GT(floorPixels, 48 * 36 / 3);
    EXPECT_GT(result.rays.shadow, 0u);
}

// A perfect mirror plane under a constant sky, with a light and ambient that its zero local weight hides.
const char* const mirrorScene = R"({
  "camera": {"eye": [0, 1, 2], "look_at": [0, 0, 0], "fov": 60},
  "image": {"width": 40, "height": 30, "spp": 1},
  "render": {"ambient": 0.3, "background": [0.2, 0.4, 0.6], "max_depth": 5},
  "materials": {"mirror": {"diffuse": 0.8, "specular": 0, "reflectivity": 1}},
  "lights": [{"position": [0, 2, 0], "intensity": 10}],
  "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "mirror"}]
})";

int countGroundHits(const SceneDescription& description) {
    const Camera camera(description.worldCamera, description.render.width, description.render.height);
    int hits = 0;
    for (int y = 0; y < description.render.height; ++y) {
        for (int x = 0; x < description.render.width; ++x) {
            glm::dvec3 point;
            double t = 0.0;
            if (hitGround(camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f), point, t)) {
                ++hits;
            }
        }
    }
    return hits;
}

TEST(RenderTest, PerfectMirrorUnderConstantSkyReflectsExactlyTheBackground) {
    const SceneDescription description = loadText(mirrorScene);
    const RenderResult result = renderWith(description, description.render);
    const glm::vec3 background(0.2f, 0.4f, 0.6f);
    std::size_t wrong = 0;
    for (int y = 0; y < 30; ++y) {
        for (int x = 0; x < 40; ++x) {
            if (result.image.at(x, y) != background) {
                ++wrong;
                ADD_FAILURE() << "pixel " << x << "," << y << " = (" << result.image.at(x, y).x << ", "
                              << result.image.at(x, y).y << ", " << result.image.at(x, y).z << ")";
                if (wrong > 5) {
                    return;
                }
            }
        }
    }
    const int hits = countGroundHits(description);
    ASSERT_GT(hits, 100);
    EXPECT_EQ(result.rays.reflection, static_cast<std::uint64_t>(hits));  // one per mirror hit, none after
    EXPECT_EQ(result.rays.refraction, 0u);
}

TEST(RenderTest, PerfectMirrorWithMaxDepthZeroIsBlackAndTracesNoReflection) {
    SceneDescription description = loadText(mirrorScene);
    description.render.maxDepth = 0;
    const RenderResult result = renderWith(description, description.render);
    const Camera camera(description.worldCamera, 40, 30);
    const glm::vec3 background(0.2f, 0.4f, 0.6f);
    int hits = 0;
    for (int y = 0; y < 30; ++y) {
        for (int x = 0; x < 40; ++x) {
            glm::dvec3 point;
            double t = 0.0;
            const bool hit = hitGround(camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f), point, t);
            hits += hit ? 1 : 0;
            const glm::vec3 expected = hit ? glm::vec3(0.0f) : background;
            EXPECT_EQ(result.image.at(x, y), expected) << "pixel " << x << "," << y << (hit ? " (hit)" : " (miss)");
        }
    }
    EXPECT_GT(hits, 100);
    EXPECT_EQ(result.rays.reflection, 0u);
    EXPECT_EQ(result.rays.refraction, 0u);
}

// A clear glass ball (transparency 1, ior 1.5) in front of a uniform gray background, no lights.
// 33 x 33 pixels so that the center pixel's ray runs exactly through the ball's center.
const char* const glassScene = R"({
  "camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "fov": 40},
  "image": {"width": 33, "height": 33, "spp": 1},
  "render": {"ambient": 0.2, "background": 0.5, "max_depth": 5},
  "materials": {"glass": {"diffuse": 1, "specular": 0, "transparency": 1, "ior": 1.5}},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "glass"}]
})";

// Radiance through the center of the ball at normal incidence: the entry reflection F, plus the
// paths that bounce 2k times inside before leaving, all cut off after maxDepth bounces.
double glassCenterRadiance(double background, double ior, int maxDepth) {
    if (maxDepth == 0) {
        return 0.0;
    }
    const double f = ((ior - 1.0) / (ior + 1.0)) * ((ior - 1.0) / (ior + 1.0));
    double inside = 0.0;  // sum over the internal bounces that still fit in the depth budget
    for (int k = 0; k <= maxDepth - 2; ++k) {
        inside += std::pow(f, k);
    }
    return background * (f + (1.0 - f) * (1.0 - f) * inside);
}

TEST(RenderTest, GlassBallCenterPixelEqualsFresnelSeriesOfTheBackground) {
    for (const int maxDepth : {1, 2, 5}) {
        SCOPED_TRACE("max_depth " + std::to_string(maxDepth));
        SceneDescription description = loadText(glassScene);
        description.render.maxDepth = maxDepth;
        const RenderResult result = renderWith(description, description.render);
        const double expected = glassCenterRadiance(0.5, 1.5, maxDepth);
        EXPECT_TRUE(nearRelative(result.image.at(16, 16), glm::dvec3(expected), 1e-4));
    }
}

TEST(RenderTest, GlassBallPixelsAreFinitePositiveAtMostBackgroundAndCountRefraction) {
    const SceneDescription description = loadText(glassScene);
    const RenderResult result = renderWith(description, description.render);
    const Camera camera(description.worldCamera, 33, 33);
    int ballPixels = 0;
    for (int y = 0; y < 33; ++y) {
        for (int x = 0; x < 33; ++x) {
            const glm::vec3& c = result.image.at(x, y);
            ASSERT_TRUE(allFinite(c)) << "pixel " << x << "," << y;
            const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            if (distanceToHalfLine(glm::dvec3(0.0), toDouble(ray.origin), toDouble(ray.direction)) < 0.99) {
                ++ballPixels;
                for (int channel = 0; channel < 3; ++channel) {
                    EXPECT_GT(c[channel], 0.0f) << "pixel " << x << "," << y;
                    EXPECT_LE(c[channel], 0.5f * (1.0f + 1e-6f)) << "pixel " << x << "," << y;
                }
            }
        }
    }
    EXPECT_GT(ballPixels, 50);
    EXPECT_GT(result.rays.refraction, static_cast<std::uint64_t>(ballPixels));  // in and out, at least
    EXPECT_GT(result.rays.reflection, static_cast<std::uint64_t>(ballPixels));  // Fresnel reflection on entry
    EXPECT_EQ(result.nanPixels, 0u);
}

TEST(RenderTest, GlassWithMaxDepthZeroTracesNoReflectionOrRefractionRays) {
    SceneDescription description = loadText(glassScene);
    description.render.maxDepth = 0;
    const RenderResult result = renderWith(description, description.render);
    EXPECT_EQ(result.rays.reflection, 0u);
    EXPECT_EQ(result.rays.refraction, 0u);
    EXPECT_EQ(result.image.at(16, 16), glm::vec3(0.0f));  // no local term, no specular, nothing traced
    EXPECT_EQ(result.image.at(0, 0), glm::vec3(0.5f));    // a corner misses the ball
}

// Refraction on the way out of glass, at oblique angles, where the two ratios of indices differ (at
// normal incidence they give the same ray). A clear slab with parallel faces (a thin box, ior 1.5)
// sends a ray out parallel to the way it came in, shifted sideways by thickness * tan(theta_t) along
// the slab; a small emissive ball on that outgoing line, with nothing else lit, shows
// emission * (1 - F_in) * (1 - F_out) with F from the exact Fresnel equations in double. Leaving with
// the entering ratio (1 / ior instead of ior) bends the ray by several degrees and misses the ball.
TEST(RenderTest, RayLeavingAGlassSlabObliquelyObeysSnellOnTheOutgoingSideAndHitsTheBallOnItsLine) {
    const double ior = 1.5;
    const double thickness = 0.5;
    const double front = -2.75;  // the slab's face toward the camera; the back face is at front - thickness
    const auto fresnel = [](double cosI, double n1, double n2) {
        const double sinT = n1 / n2 * std::sqrt(std::max(0.0, 1.0 - cosI * cosI));
        const double cosT = std::sqrt(1.0 - sinT * sinT);
        const double rs = (n1 * cosI - n2 * cosT) / (n1 * cosI + n2 * cosT);
        const double rp = (n2 * cosI - n1 * cosT) / (n2 * cosI + n1 * cosT);
        return 0.5 * (rs * rs + rp * rp);
    };
    for (const double degrees : {25.0, 40.0, 55.0}) {
        SCOPED_TRACE(std::to_string(degrees) + " degrees");
        const double thetaI = degrees * 3.14159265358979323846 / 180.0;
        const double thetaT = std::asin(std::sin(thetaI) / ior);
        const glm::dvec3 direction(std::sin(thetaI), 0.0, -std::cos(thetaI));
        // The camera is at the origin, so render space is world space.
        const glm::dvec3 entry = direction * (-front / std::cos(thetaI));
        const glm::dvec3 exit = entry + glm::dvec3(thickness * std::tan(thetaT), 0.0, -thickness);
        const glm::dvec3 ball = exit + 4.0 * direction;
        const std::string scene = R"({
          "camera": {"eye": [0, 0, 0], "look_at": [0, 0, -1]},
          "image": {"width": 8, "height": 8, "spp": 1},
          "render": {"ambient": 0, "background": 0, "max_depth": 2},
          "materials": {"glass": {"diffuse": 1, "specular": 0, "transparency": 1, "ior": 1.5},
                        "glow": {"diffuse": 0, "specular": 0, "emission": [2, 1, 0.5]}},
          "objects": [{"type": "cube", "center": [0, 0, )" + std::to_string(front - thickness / 2) +
                                  R"(], "size": [40, 40, 0.5], "material": "glass"},
                      {"type": "sphere", "center": [)" + std::to_string(ball.x) + ", 0, " + std::to_string(ball.z) +
                                  R"(], "radius": 0.15, "material": "glow"}]
        })";
        const SceneDescription description = loadText(scene);
        const Renderer renderer(description.scene, description.camera, description.render);
        RayCounters rays;
        const Ray ray{glm::vec3(0.0f), glm::vec3(direction)};
        const glm::vec3 radiance = renderer.radiance(ray, 0, rays);
        const double transmitted = (1.0 - fresnel(std::cos(thetaI), 1.0, ior)) * (1.0 - fresnel(std::cos(thetaT), ior, 1.0));
        EXPECT_TRUE(nearRelative(radiance, glm::dvec3(2.0, 1.0, 0.5) * transmitted, 1e-4));
        EXPECT_EQ(rays.refraction, 2u);  // in and out; the inside reflection meets the front face at max_depth
    }
}

// ---------------------------------------------------------------------------------------------
// Determinism

TEST(RenderTest, DefaultSceneIsBitIdenticalForAnyThreadCountAndTileSize) {
    const SceneDescription description = smallDefaultScene(64, 48, 4);
    RenderSettings reference = description.render;
    reference.threads = 1;
    reference.tileSize = 16;
    const RenderResult expected = renderWith(description, reference);
    ASSERT_EQ(expected.nanPixels, 0u);
    for (const int threads : {1, 2, 3}) {
        for (const int tile : {1, 7, 16, 64}) {
            SCOPED_TRACE("threads " + std::to_string(threads) + ", tile " + std::to_string(tile));
            RenderSettings settings = description.render;
            settings.threads = threads;
            settings.tileSize = tile;
            expectIdentical(renderWith(description, settings), expected);
        }
    }
}

TEST(RenderTest, SameSeedGivesTheSameImageAndAnotherSeedADifferentOne) {
    const SceneDescription description = smallDefaultScene(48, 36, 4);
    ASSERT_EQ(description.render.sampling, Sampling::jittered);
    RenderSettings first = description.render;
    first.seed = 7;
    RenderSettings other = first;
    other.seed = 8;
    const RenderResult a = renderWith(description, first);
    const RenderResult b = renderWith(description, first);
    const RenderResult c = renderWith(description, other);
    expectIdentical(a, b);
    EXPECT_GT(countDifferentPixels(a.image, c.image), 48u * 36u / 4u);  // jitter moves most samples
}

// ---------------------------------------------------------------------------------------------
// No NaN or Inf

void expectAllFinite(const RenderResult& result, const std::string& what) {
    std::size_t bad = 0;
    for (int y = 0; y < result.image.height(); ++y) {
        for (int x = 0; x < result.image.width(); ++x) {
            if (!allFinite(result.image.at(x, y))) {
                ++bad;
            }
        }
    }
    EXPECT_EQ(bad, 0u) << what;
    EXPECT_EQ(result.nanPixels, 0u) << what;
}

TEST(RenderTest, DefaultSceneHasOnlyFinitePixels) {
    const SceneDescription description = smallDefaultScene(64, 48, 4);
    expectAllFinite(renderWith(description, description.render), "scenes/default.json");
}

TEST(RenderTest, EveryShippedSceneLoadsAndRendersOnlyFinitePixels) {
    std::vector<fs::path> scenes;
    for (const auto& entry : fs::directory_iterator(fs::path(TESSERA_SOURCE_DIR) / "scenes")) {
        if (entry.is_regular_file() && entry.path().extension() == ".json") {
            scenes.push_back(entry.path());
        }
    }
    std::sort(scenes.begin(), scenes.end());
    ASSERT_FALSE(scenes.empty());
    for (const fs::path& path : scenes) {
        SCOPED_TRACE(path.string());
        SceneDescription description;
        try {
            description = loadSceneFile(path.string());
        } catch (const Error& error) {
            ADD_FAILURE() << "does not load: " << error.what();
            continue;
        }
        description.render.width = 40;
        description.render.height = 30;
        description.render.spp = std::min(description.render.spp, 4);
        if (description.render.spp == 2 || description.render.spp == 3) {
            description.render.spp = 1;
        }
        expectAllFinite(renderWith(description, description.render), path.filename().string());
    }
}

// ---------------------------------------------------------------------------------------------
// Where samples go

TEST(RenderTest, OneSamplePerPixelIsThePixelCenterWhetherOrNotJitterIsOn) {
    const SceneDescription description = smallDefaultScene(40, 30, 1);
    RenderSettings jittered = description.render;
    jittered.sampling = Sampling::jittered;
    RenderSettings centered = description.render;
    centered.sampling = Sampling::regular;
    const RenderResult a = renderWith(description, jittered);
    expectIdentical(a, renderWith(description, centered));

    // ... and that center is the camera ray through (x + 0.5, y + 0.5).
    const Renderer renderer(description.scene, description.camera, centered);
    for (const auto& [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {20, 15}, {39, 29}, {7, 22}}) {
        RayCounters rays;
        const glm::vec3 expected =
            renderer.radiance(renderer.camera().generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f), 0, rays);
        EXPECT_EQ(a.image.at(x, y), expected) << "pixel " << x << "," << y;
    }
}

TEST(RenderTest, NoJitterWithFourSamplesAveragesTheFourCellCenterRays) {
    SceneDescription description = smallDefaultScene(32, 24, 4);
    description.render.sampling = Sampling::regular;
    const Renderer renderer(description.scene, description.camera, description.render);
    const RenderResult result = renderer.render();
    std::size_t wrong = 0;
    for (int y = 0; y < 24; ++y) {
        for (int x = 0; x < 32; ++x) {
            glm::vec3 sum(0.0f);
            RayCounters rays;
            for (int j = 0; j < 2; ++j) {
                for (int i = 0; i < 2; ++i) {
                    const float sx = static_cast<float>(x) + (static_cast<float>(i) + 0.5f) / 2.0f;
                    const float sy = static_cast<float>(y) + (static_cast<float>(j) + 0.5f) / 2.0f;
                    sum += renderer.radiance(renderer.camera().generateRay(sx, sy), 0, rays);
                }
            }
            const glm::vec3 expected = sum / 4.0f;
            const glm::vec3& actual = result.image.at(x, y);
            for (int c = 0; c < 3; ++c) {
                if (!(std::fabs(actual[c] - expected[c]) <= 1e-6f * std::max(1.0f, std::fabs(expected[c])))) {
                    ++wrong;
                    ADD_FAILURE() << "pixel " << x << "," << y << " channel " << c << ": " << actual[c]
                                  << " vs " << expected[c];
                }
            }
            if (wrong > 5) {
                return;
            }
        }
    }

    // With jitter on, the samples leave the cell centers and the image changes.
    RenderSettings jittered = description.render;
    jittered.sampling = Sampling::jittered;
    EXPECT_GT(countDifferentPixels(result.image, renderWith(description, jittered).image), 0u);
}

// Pure random sampling puts each of the n * n samples anywhere in the pixel: its image differs from
// the jittered grid's (where sample k stays in cell k), is the same for any thread count, and at
// one sample per pixel is the pixel center like the other modes.
TEST(RenderTest, RandomSamplingDiffersFromTheJitteredGridIsThreadIndependentAndCentersOneSample) {
    const SceneDescription description = smallDefaultScene(32, 24, 4);
    RenderSettings random = description.render;
    random.sampling = Sampling::random;
    RenderSettings jittered = description.render;
    jittered.sampling = Sampling::jittered;
    const RenderResult a = renderWith(description, random);
    EXPECT_GT(countDifferentPixels(a.image, renderWith(description, jittered).image), 0u);
    RenderSettings oneThread = random;
    oneThread.threads = 1;
    oneThread.tileSize = 5;
    expectIdentical(a, renderWith(description, oneThread));

    const SceneDescription single = smallDefaultScene(20, 15, 1);
    RenderSettings randomSingle = single.render;
    randomSingle.sampling = Sampling::random;
    RenderSettings regularSingle = single.render;
    regularSingle.sampling = Sampling::regular;
    expectIdentical(renderWith(single, randomSingle), renderWith(single, regularSingle));
}

TEST(RenderTest, SceneFileSamplingKeyAndTheOlderJitterKeyAgreeAndConflictsAreNamed) {
    const auto load = [](const std::string& image) {
        return loadSceneText(R"({"camera": {"eye": [0, 0, 3], "look_at": [0, 0, 0]}, "image": )" + image + "}",
                             "sampling.json", "");
    };
    EXPECT_EQ(load(R"({"sampling": "random"})").render.sampling, Sampling::random);
    EXPECT_EQ(load(R"({"sampling": "regular"})").render.sampling, Sampling::regular);
    EXPECT_EQ(load(R"({"jitter": false})").render.sampling, Sampling::regular);
    EXPECT_EQ(load(R"({"jitter": true})").render.sampling, Sampling::jittered);
    EXPECT_EQ(load(R"({})").render.sampling, Sampling::jittered);
    for (const char* bad : {R"({"sampling": "randm"})", R"({"sampling": "random", "jitter": false})"}) {
        try {
            load(bad);
            ADD_FAILURE() << "no error for " << bad;
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::badInput);
            EXPECT_NE(std::string(error.what()).find("sampling.json: /image/"), std::string::npos) << error.what();
        }
    }
}

TEST(RenderTest, SceneFileTextureFilterKeyTakesTheFilterNamesAndRefusesOthers) {
    const auto load = [](const std::string& render) {
        return loadSceneText(R"({"camera": {"eye": [0, 0, 3], "look_at": [0, 0, 0]}, "render": )" + render + "}",
                             "filter.json", "");
    };
    EXPECT_EQ(load(R"({})").render.textureFilter, TextureFilter::trilinear);
    EXPECT_EQ(load(R"({"texture_filter": "bilinear"})").render.textureFilter, TextureFilter::bilinear);
    EXPECT_EQ(load(R"({"texture_filter": "trilinear"})").render.textureFilter, TextureFilter::trilinear);
    try {
        load(R"({"texture_filter": "anisotropic"})");
        ADD_FAILURE() << "no error for an unknown filter";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        const std::string message = error.what();
        EXPECT_NE(message.find("filter.json: /render/texture_filter"), std::string::npos) << message;
        EXPECT_NE(message.find("bilinear"), std::string::npos) << message;
    }
    for (const TextureFilter filter : allTextureFilters) {
        EXPECT_EQ(textureFilterFromName(textureFilterName(filter)), filter);
    }
    EXPECT_FALSE(textureFilterFromName("nearest").has_value());
}

// ---------------------------------------------------------------------------------------------
// AOVs

const char* const aovGroundScene = R"({
  "camera": {"eye": [0, 2.5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
  "image": {"width": 32, "height": 24, "spp": 4},
  "render": {"background": [0.1, 0.2, 0.3]},
  "materials": {"m": {"diffuse": [0.3, 0.6, 0.9]}},
  "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "m"}]
})";

// The same plane seen by a level camera at height 1: the upper half of the image is sky.
SceneDescription levelCameraOverGround(const std::string& planeNormal) {
    return loadText(R"({
      "camera": {"eye": [0, 1, 0], "look_at": [0, 1, -1], "fov": 60},
      "image": {"width": 32, "height": 24},
      "render": {"background": [0.1, 0.2, 0.3]},
      "materials": {"m": {"diffuse": [0.3, 0.6, 0.9]}},
      "objects": [{"type": "plane", "point": [0, 0, 0], "normal": )" + planeNormal + R"(, "material": "m"}]
    })");
}

TEST(RenderTest, DepthAovIsTheAnalyticDistanceAlongEachPixelCenterRay) {
    const SceneDescription description = loadText(aovGroundScene);
    const Renderer renderer(description.scene, description.camera, description.render);
    const RenderResult result = renderer.renderAov(Aov::depth);
    const Camera groundCamera(description.worldCamera, 32, 24);  // its rays in the file's world space
    for (int y = 0; y < 24; ++y) {
        for (int x = 0; x < 32; ++x) {
            glm::dvec3 point;
            double t = 0.0;
            ASSERT_TRUE(hitGround(groundCamera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f), point, t));
            EXPECT_TRUE(nearRelative(result.image.at(x, y), glm::dvec3(t), 1e-5)) << "pixel " << x << "," << y;
        }
    }
    EXPECT_EQ(result.rays.primary, 32u * 24u);  // one center ray per pixel, whatever spp says
}

TEST(RenderTest, DepthAovIsPositiveInfinityWhereRaysMissAboveTheHorizon) {
    const SceneDescription description = levelCameraOverGround("[0, 1, 0]");
    const Renderer renderer(description.scene, description.camera, description.render);
    const RenderResult result = renderer.renderAov(Aov::depth);
    const Camera groundCamera(description.worldCamera, 32, 24);  // its rays in the file's world space
    int misses = 0;
    int hits = 0;
    for (int y = 0; y < 24; ++y) {
        for (int x = 0; x < 32; ++x) {
            glm::dvec3 point;
            double t = 0.0;
            const float value = result.image.at(x, y).x;
            if (hitGround(groundCamera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f), point, t)) {
                ++hits;
                EXPECT_TRUE(nearRelative(result.image.at(x, y), glm::dvec3(t), 1e-5)) << "pixel " << x << "," << y;
            } else {
                ++misses;
                EXPECT_TRUE(std::isinf(value) && value > 0.0f) << "pixel " << x << "," << y << ": " << value;
            }
        }
    }
    EXPECT_EQ(misses, 32 * 12);
    EXPECT_EQ(hits, 32 * 12);
}

TEST(RenderTest, NormalAovIsThePlaneNormalTurnedTowardTheCameraAndZeroOnMisses) {
    // The plane's own normal points down, away from the camera: the AOV must still show +y.
    for (const char* const normal : {"[0, 1, 0]", "[0, -1, 0]"}) {
        SCOPED_TRACE(std::string("plane normal ") + normal);
        const SceneDescription description = levelCameraOverGround(normal);
        const Renderer renderer(description.scene, description.camera, description.render);
        const RenderResult result = renderer.renderAov(Aov::normal);
        for (int y = 0; y < 24; ++y) {
            for (int x = 0; x < 32; ++x) {
                const bool below = y >= 12;
                const glm::dvec3 expected = below ? glm::dvec3(0.0, 1.0, 0.0) : glm::dvec3(0.0);
                const glm::vec3& actual = result.image.at(x, y);
                EXPECT_LE(glm::length(toDouble(actual) - expected), 1e-6) << "pixel " << x << "," << y << ": ("
                                                                           << actual.x << ", " << actual.y << ", "
                                                                           << actual.z << ")";
            }
        }
    }
}

TEST(RenderTest, AlbedoAovIsTheMaterialAlbedoOnHitsAndTheBackgroundOnMisses) {
    const SceneDescription description = levelCameraOverGround("[0, 1, 0]");
    const Renderer renderer(description.scene, description.camera, description.render);
    const RenderResult result = renderer.renderAov(Aov::albedo);
    for (int y = 0; y < 24; ++y) {
        for (int x = 0; x < 32; ++x) {
            const glm::vec3 expected = y >= 12 ? glm::vec3(0.3f, 0.6f, 0.9f) : glm::vec3(0.1f, 0.2f, 0.3f);
            EXPECT_EQ(result.image.at(x, y), expected) << "pixel " << x << "," << y;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Ray counters

TEST(RenderTest, PrimaryRayCountIsWidthTimesHeightTimesSpp) {
    for (const int spp : {1, 4, 9}) {
        SCOPED_TRACE("spp " + std::to_string(spp));
        const SceneDescription description = smallDefaultScene(20, 15, spp);
        const RenderResult result = renderWith(description, description.render);
        EXPECT_EQ(result.rays.primary, static_cast<std::uint64_t>(20 * 15 * spp));
        EXPECT_GT(result.rays.shadow, 0u);
        EXPECT_GT(result.rays.reflection, 0u);
        EXPECT_GT(result.rays.refraction, 0u);
    }
}

TEST(RenderTest, SceneWithoutLightsTracesNoShadowRays) {
    // Reflective and refractive objects, but no lights.
    const SceneDescription description = loadText(R"({
      "camera": {"eye": [0, 1, 4], "look_at": [0, 0.5, 0]},
      "image": {"width": 20, "height": 15, "spp": 4},
      "materials": {"glass": {"transparency": 0.9}, "mirror": {"reflectivity": 0.5}},
      "objects": [{"type": "plane"},
                  {"type": "sphere", "center": [-0.6, 0.5, 0], "radius": 0.5, "material": "glass"},
                  {"type": "sphere", "center": [0.6, 0.5, 0], "radius": 0.5, "material": "mirror"}]
    })");
    const RenderResult result = renderWith(description, description.render);
    EXPECT_EQ(result.rays.shadow, 0u);
    EXPECT_EQ(result.rays.primary, 20u * 15u * 4u);
    EXPECT_GT(result.rays.reflection, 0u);
}

TEST(RenderTest, OneLightAboveAFullyVisiblePlaneCostsOneShadowRayPerSample) {
    SceneDescription description = loadText(matteGroundScene);
    description.render.spp = 4;
    const RenderResult result = renderWith(description, description.render);
    EXPECT_EQ(result.rays.primary, 48u * 40u * 4u);
    EXPECT_EQ(result.rays.shadow, 48u * 40u * 4u);
    EXPECT_EQ(result.rays.reflection, 0u);
    EXPECT_EQ(result.rays.refraction, 0u);
}

// renderTiles is what distributed rendering assembles images from: tiles rendered in any batches, in
// any order, into one image give render()'s image bit for bit, and its ray counts.
TEST(RenderTest, TilesRenderedInBatchesInAnyOrderAssembleRendersImage) {
    const SceneDescription d = loadText(R"({
      "camera": {"eye": [0, 1, 4], "look_at": [0, 0.5, 0], "fov": 45},
      "image": {"width": 37, "height": 23, "spp": 4, "tile": 6},
      "render": {"max_depth": 3},
      "materials": {"glass": {"transparency": 0.9, "ior": 1.5}, "mirror": {"reflectivity": 0.7}},
      "lights": [{"position": [2, 4, 3], "intensity": 20}],
      "objects": [{"type": "sphere", "center": [-0.5, 0.5, 0], "radius": 0.5, "material": "glass"},
                  {"type": "sphere", "center": [0.6, 0.4, -0.4], "radius": 0.4, "material": "mirror"},
                  {"type": "plane"}]
    })");
    const Renderer renderer(d.scene, d.camera, d.render);
    const RenderResult whole = renderer.render();
    const int tiles = renderer.tileCount();
    ASSERT_EQ(tiles, 7 * 4);
    RenderResult assembled;
    assembled.image = Image(37, 23);
    // Batches of 5 tiles from the last batch to the first (the last one cut short).
    for (int first = (tiles - 1) / 5 * 5; first >= 0; first -= 5) {
        renderer.renderTiles(first, std::min(5, tiles - first), assembled);
    }
    EXPECT_EQ(countDifferentPixels(whole.image, assembled.image), 0u);
    EXPECT_EQ(assembled.rays.total(), whole.rays.total());
    EXPECT_EQ(assembled.rays.refraction, whole.rays.refraction);
    EXPECT_GT(whole.rays.refraction, 0u);
    // One batch alone fills its tiles and leaves every other pixel as it was.
    RenderResult part;
    part.image = Image(37, 23);
    renderer.renderTiles(8, 2, part);  // tiles 8 and 9: row 1, columns 1 and 2
    for (int y = 0; y < 23; ++y) {
        for (int x = 0; x < 37; ++x) {
            const bool inBatch = y >= 6 && y < 12 && x >= 6 && x < 18;
            if (inBatch) {
                EXPECT_EQ(part.image.at(x, y), whole.image.at(x, y)) << x << ", " << y;
            } else {
                EXPECT_EQ(part.image.at(x, y), glm::vec3(0.0f)) << x << ", " << y;
            }
        }
    }
    EXPECT_EQ(part.rays.primary, 2u * 36u * 4u);
}

}  // namespace
