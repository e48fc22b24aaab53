// The packet renderer against the single-ray one: Renderer::render() traces the camera rays of
// each 8 x 8 block of pixels as one packet per sample index and their shadow rays toward each point
// light as one packet; every pixel must be bit for bit what tracing each of its samples alone gives
// (the pixel's own sample positions, Renderer::radiance on each camera ray), and the render must
// count exactly the same rays and texture lookups.
#include "tessera/core/Image.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Effects.hpp"
#include "tessera/render/PixelSampler.hpp"
#include "tessera/render/RayCounters.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/render/Tiles.hpp"
#include "tessera/scene/Camera.hpp"

#include "support/FloatBits.hpp"

#include <glm/vec3.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

namespace {

using namespace tessera;
using tessera::testing::bits;

// render()'s image and counters, made one camera ray at a time through the public single-ray
// entry point: the pixel's samples from its PixelSampler, each traced by radiance().
RenderResult renderRayByRay(const Renderer& renderer) {
    const RenderSettings& settings = renderer.settings();
    const float exposureScale = std::exp2(settings.exposure);
    RenderResult result;
    result.image = Image(settings.width, settings.height);
    for (int y = 0; y < settings.height; ++y) {
        for (int x = 0; x < settings.width; ++x) {
            const PixelEstimate pixel = renderer.sampler().estimate(x, y, [&](float sx, float sy) {
                ++result.rays.primary;
                return renderer.radiance(renderer.camera().generateRay(sx, sy), 0, result.rays);
            });
            result.image.at(x, y) = pixel.mean * exposureScale;
            result.samples.addPixel(pixel.samples);
            result.nanPixels += pixel.caughtNonFinite ? 1 : 0;
        }
    }
    return result;
}

// The pixels whose channels differ in any bit.
std::size_t differentBits(const Image& a, const Image& b) {
    std::size_t different = 0;
    for (int y = 0; y < a.height(); ++y) {
        for (int x = 0; x < a.width(); ++x) {
            const glm::vec3 p = a.at(x, y);
            const glm::vec3 q = b.at(x, y);
            different += bits(p.x) != bits(q.x) || bits(p.y) != bits(q.y) || bits(p.z) != bits(q.z) ? 1 : 0;
        }
    }
    return different;
}

void expectSameRaysAndPixels(const RenderResult& packets, const RenderResult& single) {
    ASSERT_EQ(packets.image.width(), single.image.width());
    ASSERT_EQ(packets.image.height(), single.image.height());
    EXPECT_EQ(differentBits(packets.image, single.image), 0u);
    EXPECT_EQ(packets.rays.primary, single.rays.primary);
    EXPECT_EQ(packets.rays.shadow, single.rays.shadow);
    EXPECT_EQ(packets.rays.areaShadow, single.rays.areaShadow);
    EXPECT_EQ(packets.rays.reflection, single.rays.reflection);
    EXPECT_EQ(packets.rays.refraction, single.rays.refraction);
    EXPECT_EQ(packets.rays.cutout, single.rays.cutout);
    EXPECT_EQ(packets.rays.textureLookups, single.rays.textureLookups);
    EXPECT_EQ(packets.samples.samples, single.samples.samples);
    EXPECT_EQ(packets.nanPixels, single.nanPixels);
}

// A radiance that depends on the sample's position bit for bit, so that a sample drawn elsewhere or
// in another order changes the estimate.
glm::vec3 radianceAt(float sx, float sy) {
    return {std::sin(3.1f * sx) + sy, sx * sy, std::cos(sx - 1.7f * sy)};
}

TEST(PacketRender, EstimateBlockGivesEachPixelTheSamplesAndEstimateThatEstimateGivesIt) {
    for (const Sampling sampling : {Sampling::jittered, Sampling::regular, Sampling::random}) {
        for (const int spp : {1, 4, 9}) {
            SCOPED_TRACE(std::to_string(static_cast<int>(sampling)) + ", spp " + std::to_string(spp));
            RenderSettings settings;
            settings.spp = spp;
            settings.sampling = sampling;
            settings.seed = 11;
            const PixelSampler sampler(settings, true);
            // A whole block of 8 x 8 and blocks cut short by a tile's edge, off the image origin.
            for (const Tile block : {Tile{16, 8, 24, 16}, Tile{3, 5, 8, 6}, Tile{40, 2, 41, 9}}) {
                const int width = block.x1 - block.x0;
                int calls = 0;
                PixelEstimate estimates[PixelSampler::maxBlockPixels];
                sampler.estimateBlock(block, [&](const glm::vec2* positions, int count, glm::vec3* samples) {
                    ++calls;
                    ASSERT_EQ(count, width * (block.y1 - block.y0));
                    for (int k = 0; k < count; ++k) {
                        samples[k] = radianceAt(positions[k].x, positions[k].y);
                    }
                }, estimates);
                EXPECT_EQ(calls, spp);
                for (int k = 0; k < width * (block.y1 - block.y0); ++k) {
                    const PixelEstimate alone = sampler.estimate(block.x0 + k % width, block.y0 + k / width, radianceAt);
                    EXPECT_EQ(estimates[k].samples, alone.samples);
                    EXPECT_EQ(bits(estimates[k].mean.x), bits(alone.mean.x)) << k;
                    EXPECT_EQ(bits(estimates[k].mean.y), bits(alone.mean.y)) << k;
                    EXPECT_EQ(bits(estimates[k].mean.z), bits(alone.mean.z)) << k;
                }
            }
        }
    }
}

// An image size that is no multiple of the 8 x 8 blocks and tiles that cut blocks short.
SceneDescription smallShippedScene(const std::string& name, int spp) {
    SceneDescription description = loadSceneFile(std::string(TESSERA_SOURCE_DIR "/scenes/") + name);
    description.render.width = 45;
    description.render.height = 34;
    description.render.spp = spp;
    description.render.tileSize = 13;
    description.render.threads = 2;
    return description;
}

struct ShippedScene {
    const char* file;
    Effect needed;  // the effect the scene is here for: it must be traced
};

// Each scene brings what a packet must get right: point-light shadows, mirrors and glass behind
// a primary hit (cornell), area lights (cornell-area), texture, normal and opacity maps with cut-out
// shadow and camera rays through a mesh's tree (textured), and several objects in the top-level
// tree (default).
TEST(PacketRender, ShippedScenesAreBitIdenticalToTracingEachRayAloneAndCountTheSameRays) {
    for (const ShippedScene& scene : {ShippedScene{"cornell.json", Effect::refraction},
                                      ShippedScene{"cornell.json", Effect::reflection},
                                      ShippedScene{"cornell-area.json", Effect::areaLights},
                                      ShippedScene{"textured.json", Effect::opacityMap},
                                      ShippedScene{"default.json", Effect::shadows}}) {
        SCOPED_TRACE(scene.file);
        const SceneDescription description = smallShippedScene(scene.file, 4);
        const Renderer renderer(description.scene, description.camera, description.render);
        ASSERT_TRUE(renderer.effects().on(scene.needed));
        ASSERT_FALSE(renderer.sampler().adaptive());
        const RenderResult packets = renderer.render();
        const RenderResult single = renderRayByRay(renderer);
        EXPECT_GT(packets.rays.shadow + packets.rays.areaShadow, 0u);
        expectSameRaysAndPixels(packets, single);
    }
}

// A mesh under a point light, rendered with each sampling mode and with shadows turned off (the
// path where the lanes' light is added without shadow packets).
const char* const icosphereScene = R"({
  "camera": {"eye": [0.4, 0.6, 2.6], "look_at": [0, 0, 0], "fov": 45},
  "image": {"width": 27, "height": 21, "spp": 9, "tile": 10},
  "render": {"ambient": 0.05, "background": [0.2, 0.3, 0.5], "max_depth": 2},
  "materials": {"grey": {"diffuse": 0.7, "specular": 0.3, "shininess": 48},
                "mirror": {"diffuse": 0.2, "reflectivity": 0.7}},
  "lights": [{"position": [2, 3, 4], "intensity": 25}, {"position": [-3, 1, 1], "intensity": 8}],
  "objects": [
    {"type": "icosphere", "subdivisions": 3, "center": [0, 0, 0], "radius": 0.8, "smooth": true, "material": "grey"},
    {"type": "plane", "point": [0, -0.8, 0], "normal": [0, 1, 0], "material": "mirror"}
  ]
})";

TEST(PacketRender, MeshWithAnySamplingAndWithoutShadowsIsBitIdenticalToTracingEachRayAlone) {
    for (const Sampling sampling : {Sampling::jittered, Sampling::regular, Sampling::random}) {
        for (const bool shadows : {true, false}) {
            SCOPED_TRACE(std::to_string(static_cast<int>(sampling)) + (shadows ? " with shadows" : " without shadows"));
            SceneDescription description = loadSceneText(icosphereScene, "icosphere.json", "");
            description.render.sampling = sampling;
            EffectRequests requests;
            if (!shadows) {
                requests[static_cast<std::size_t>(Effect::shadows)] = {EffectMode::off, "test"};
            }
            const EffectSet effects = analyzeEffects(description.scene, description.render, requests);
            ASSERT_EQ(effects.on(Effect::shadows), shadows);
            const Renderer renderer(description.scene, description.camera, description.render, effects);
            const RenderResult packets = renderer.render();
            const RenderResult single = renderRayByRay(renderer);
            EXPECT_EQ(packets.rays.shadow > 0, shadows);
            EXPECT_GT(packets.rays.reflection, 0u);
            expectSameRaysAndPixels(packets, single);
        }
    }
}

}  // namespace
