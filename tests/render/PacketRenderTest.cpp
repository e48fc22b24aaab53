// The packet renderer against the single-ray one: Renderer::render() traces the camera rays of
// each 8 x 8 block of pixels as one packet per sample index (adaptive sampling: each batch of
// samples PixelSampler::estimateTile hands over), their shadow rays toward each point light as one
// packet, and the reflection and refraction rays of their hits, bounce by bounce, as packets with
// theirs; every pixel must be bit for bit what tracing each of its samples alone gives (the
// pixel's own sample positions, Renderer::radiance or adaptiveSampleRadiance on each camera ray),
// and the render must count exactly the same rays and texture lookups.
#include "tessera/core/Image.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Effects.hpp"
#include "tessera/render/PixelSampler.hpp"
#include "tessera/render/RayCounters.hpp"
#include "tessera/render/SampleSequence.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/render/Tiles.hpp"
#include "tessera/scene/Camera.hpp"

#include "support/FloatBits.hpp"

#include <glm/common.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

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

// Samples that are NaN, infinite or -0 in some channel, by position: each pixel's mean leaves out
// the non-finite ones.
glm::vec3 nonFiniteRadianceAt(float sx, float sy) {
    const float cell = sx * 7.0f + sy * 3.0f - std::floor(sx * 7.0f + sy * 3.0f);
    if (cell < 0.15f) {
        return {radianceAt(sx, sy).x, std::numeric_limits<float>::quiet_NaN(), 1.0f};
    }
    if (cell < 0.3f) {
        return {0.5f, 0.25f, -std::numeric_limits<float>::infinity()};
    }
    if (cell < 0.45f) {
        return glm::vec3(-0.0f);
    }
    return radianceAt(sx, sy);
}

TEST(PacketRender, EstimateBlockLeavesOutTheNonFiniteSamplesAsEstimateDoes) {
    RenderSettings settings;
    settings.spp = 4;
    settings.seed = 5;
    const PixelSampler sampler(settings, true);
    const Tile block{8, 8, 16, 16};
    PixelEstimate estimates[PixelSampler::maxBlockPixels];
    sampler.estimateBlock(block, [&](const glm::vec2* positions, int count, glm::vec3* samples) {
        for (int k = 0; k < count; ++k) {
            samples[k] = nonFiniteRadianceAt(positions[k].x, positions[k].y);
        }
    }, estimates);
    int caught = 0;
    for (int k = 0; k < 64; ++k) {
        const PixelEstimate alone = sampler.estimate(block.x0 + k % 8, block.y0 + k / 8, nonFiniteRadianceAt);
        EXPECT_EQ(estimates[k].samples, alone.samples);
        EXPECT_EQ(estimates[k].caughtNonFinite, alone.caughtNonFinite) << k;
        EXPECT_EQ(bits(estimates[k].mean.x), bits(alone.mean.x)) << k;
        EXPECT_EQ(bits(estimates[k].mean.y), bits(alone.mean.y)) << k;
        EXPECT_EQ(bits(estimates[k].mean.z), bits(alone.mean.z)) << k;
        caught += estimates[k].caughtNonFinite ? 1 : 0;
    }
    // Both kinds of pixel occur, so that the comparison says something of each.
    EXPECT_GT(caught, 0);
    EXPECT_LT(caught, 64);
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

// Adaptive sampling's rule (PixelSampler), one pixel at a time and one sample at a time: the
// pixel's first round, the first min_spp samples of its sequence, then rounds that double its
// samples while the standard deviation of
// its shown samples (times 2^exposure, clamped to [0, 1]) over their count to the power 1.5
// (errorPerSample, its variance moderated by the mean of its neighbours' first-round
// variances, counted as min_spp - 1 degrees of freedom) is above the threshold or,
// for the first one, while its first round's mean differs from a neighbour's (inside the image)
// by more than the contrast in a channel. `radiance(position, round)` gives each sample.
class AdaptiveReference {
public:
    explicit AdaptiveReference(const RenderSettings& settings) : settings_(settings) {}

    template <class Radiance>
    PixelEstimate estimate(int x, int y, Radiance&& radiance) const {
        Pixel pixel = firstRound(x, y, radiance);
        bool contrasts = false;
        double neighbourVariances = 0.0;
        int neighbours = 0;
        for (int ny = std::max(0, y - 1); ny <= std::min(settings_.height - 1, y + 1); ++ny) {
            for (int nx = std::max(0, x - 1); nx <= std::min(settings_.width - 1, x + 1); ++nx) {
                if (nx != x || ny != y) {
                    const Pixel neighbour = firstRound(nx, ny, radiance);
                    const glm::dvec3 difference = glm::abs(pixel.shownMean() - neighbour.shownMean());
                    const double contrast = settings_.adaptive.contrast;
                    contrasts = contrasts || difference.x > contrast || difference.y > contrast || difference.z > contrast;
                    neighbourVariances += largestVariance(neighbour.shown, neighbour.shownSquares, neighbour.finite);
                    ++neighbours;
                }
            }
        }
        const double prior = neighbours > 0 ? neighbourVariances / neighbours : 0.0;
        for (int round = 1;; ++round) {
            const bool disagree = errorPerSample(pixel.shown, pixel.shownSquares, pixel.finite, prior,
                                                 settings_.adaptive.minSpp - 1) > settings_.adaptive.threshold ||
                                  (round == 1 && contrasts);
            if (!disagree || 2 * pixel.traced > settings_.adaptive.maxSpp) {
                break;
            }
            pixel.add(x, y, pixel.traced, round, settings_.exposure, radiance);
        }
        return {pixel.finite > 0 ? pixel.total / static_cast<float>(pixel.finite) : glm::vec3(0.0f), pixel.traced,
                pixel.finite < pixel.traced};
    }

private:
    struct Pixel {
        SampleSequence sequence;
        glm::vec3 total{0.0f};
        int finite = 0;
        int traced = 0;
        glm::dvec3 first{0.0};
        glm::dvec3 shown{0.0};
        glm::dvec3 shownSquares{0.0};

        template <class Radiance>
        void add(int x, int y, int count, int round, float exposure, Radiance& radiance) {
            const int start = traced;
            for (int index = start; index < start + count; ++index) {
                const glm::vec2 position = sequence.sample(static_cast<std::uint32_t>(index));
                const glm::vec3 sample = radiance(glm::vec2(static_cast<float>(x) + position.x,
                                                            static_cast<float>(y) + position.y), round);
                ++traced;
                if (!std::isfinite(sample.x) || !std::isfinite(sample.y) || !std::isfinite(sample.z)) {
                    continue;
                }
                total += sample;
                const glm::dvec3 value = glm::clamp(glm::dvec3(sample * std::exp2(exposure)), 0.0, 1.0);
                first = ++finite == 1 ? value : first;
                shown += value - first;
                shownSquares += (value - first) * (value - first);
            }
        }
        glm::dvec3 shownMean() const { return finite > 0 ? first + shown / static_cast<double>(finite) : glm::dvec3(0.0); }
    };

    template <class Radiance>
    Pixel firstRound(int x, int y, Radiance& radiance) const {
        Pixel pixel{SampleSequence(settings_.seed, x, y)};
        pixel.add(x, y, settings_.adaptive.minSpp, 0, settings_.exposure, radiance);
        return pixel;
    }

    RenderSettings settings_;
};

// A sample's image position, bit for bit.
std::pair<std::uint32_t, std::uint32_t> positionBits(const glm::vec2& position) {
    return {bits(position.x), bits(position.y)};
}

TEST(PacketRender, EstimateTileGivesEachPixelTheSamplesAndEstimateOfTracingEachSampleAlone) {
    RenderSettings settings;
    settings.width = 37;
    settings.height = 29;
    settings.seed = 5;
    settings.exposure = 0.5f;
    settings.adaptive = {true, 4, 32, 0.005f, 0.1f};
    const PixelSampler sampler(settings, true);
    const AdaptiveReference reference(settings);
    // Every sample's round, as the one-at-a-time rule traces it and as estimateTile hands it over.
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::multiset<int>> aloneRounds;
    const auto alone = [&](const glm::vec2& position, int round) {
        aloneRounds[positionBits(position)].insert(round);
        return radianceAt(position.x, position.y);
    };
    // A whole image as one tile, tiles of bands cut short, tiles on the image's edges and inside.
    for (const Tile tile : {Tile{0, 0, 37, 29}, Tile{5, 3, 18, 14}, Tile{30, 20, 37, 29}, Tile{0, 9, 1, 27}}) {
        SCOPED_TRACE(std::to_string(tile.x0) + ", " + std::to_string(tile.y0));
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::multiset<int>> batchedRounds;
        std::vector<PixelEstimate> estimates;
        int calls = 0;
        const auto batched = [&](const glm::vec2* positions, int count, int round, glm::vec3* samples, std::uint32_t* rays) {
            ++calls;
            ASSERT_GE(count, 1);
            ASSERT_LE(count, PixelSampler::maxBlockPixels);
            for (int k = 0; k < count; ++k) {
                batchedRounds[positionBits(positions[k])].insert(round);
                samples[k] = radianceAt(positions[k].x, positions[k].y);
                rays[k] = 1;  // the camera ray alone, as the reference's rule takes each sample
            }
        };
        // The first rounds of the tile and its ring, then the tile's refinement from them.
        const Tile ring{std::max(0, tile.x0 - 1), std::max(0, tile.y0 - 1), std::min(settings.width, tile.x1 + 1),
                        std::min(settings.height, tile.y1 + 1)};
        PixelSampler::FirstRounds firstRounds;
        firstRounds.reset(settings.width, ring.y0, ring.y1);
        sampler.traceFirstRounds(ring, [](int, int) { return true; }, batched, firstRounds);
        sampler.estimateTile(tile, settings.width, settings.height, firstRounds, batched, estimates);
        // What the tile traces alone: its pixels' samples and its ring's first rounds.
        aloneRounds.clear();
        SampleTally tally;
        for (int y = tile.y0; y < tile.y1; ++y) {
            for (int x = tile.x0; x < tile.x1; ++x) {
                const PixelEstimate expected = reference.estimate(x, y, alone);
                const PixelEstimate& got = estimates[static_cast<std::size_t>((y - tile.y0) * (tile.x1 - tile.x0) + x - tile.x0)];
                tally.addPixel(got.samples);
                ASSERT_EQ(got.samples, expected.samples) << x << ", " << y;
                EXPECT_EQ(bits(got.mean.x), bits(expected.mean.x)) << x << ", " << y;
                EXPECT_EQ(bits(got.mean.y), bits(expected.mean.y)) << x << ", " << y;
                EXPECT_EQ(bits(got.mean.z), bits(expected.mean.z)) << x << ", " << y;
            }
        }
        EXPECT_LT(tally.fewest, tally.most);  // some pixels were refined, some not
        EXPECT_EQ(tally.most, 32);  // every round, up to max_spp, is taken somewhere
        // The reference traces each neighbour's first round again for every pixel beside it.
        std::size_t batchedSamples = 0;
        for (auto& [position, rounds] : aloneRounds) {
            const auto traced = batchedRounds.find(position);
            ASSERT_NE(traced, batchedRounds.end());
            const std::set<int> distinct(rounds.begin(), rounds.end());
            ASSERT_EQ(distinct.size(), 1u);
            EXPECT_EQ(traced->second, std::multiset<int>{*distinct.begin()});
        }
        for (const auto& entry : batchedRounds) {
            batchedSamples += entry.second.size();
        }
        EXPECT_EQ(batchedSamples, aloneRounds.size());
        // Batches are full but for the last of each band's first rounds and of each of its
        // refinement rounds (three, from 4 to 32 samples).
        const int bands = (tile.y1 - tile.y0 + PixelSampler::bandRows - 1) / PixelSampler::bandRows;
        EXPECT_LE(static_cast<std::size_t>(calls), batchedSamples / PixelSampler::maxBlockPixels + static_cast<std::size_t>(4 * bands));
    }
}

// render()'s image and counters with adaptive sampling, made one camera ray at a time: every pixel's
// first round, then each tile's batches of samples from its PixelSampler, each sample traced alone
// by adaptiveSampleRadiance().
RenderResult renderAdaptiveRayByRay(const Renderer& renderer) {
    const RenderSettings& settings = renderer.settings();
    const float exposureScale = std::exp2(settings.exposure);
    RenderResult result;
    result.image = Image(settings.width, settings.height);
    const TileGrid grid(settings.width, settings.height, settings.tileSize);
    // Each sample's rays, for the stopping rule's cost: its camera ray and what its trace adds to
    // the counters, less the continuations past cut-outs (as render() counts a packet's lanes).
    const auto alone = [&](const glm::vec2* positions, int count, int, glm::vec3* samples, std::uint32_t* rays) {
        for (int k = 0; k < count; ++k) {
            ++result.rays.primary;
            const std::uint64_t before = result.rays.total() - result.rays.cutout;
            samples[k] = renderer.adaptiveSampleRadiance(positions[k], result.rays);
            rays[k] = static_cast<std::uint32_t>(result.rays.total() - result.rays.cutout - before + 1);
        }
    };
    // Every pixel's first round once (render() traces an image this small in one FirstRounds).
    PixelSampler::FirstRounds firstRounds;
    firstRounds.reset(settings.width, 0, settings.height);
    renderer.sampler().traceFirstRounds(Tile{0, 0, settings.width, settings.height}, [](int, int) { return true; }, alone, firstRounds);
    for (int index = 0; index < grid.count(); ++index) {
        const Tile tile = grid.tile(index);
        std::vector<PixelEstimate> estimates;
        renderer.sampler().estimateTile(tile, settings.width, settings.height, firstRounds, alone, estimates);
        std::size_t k = 0;
        for (int y = tile.y0; y < tile.y1; ++y) {
            for (int x = tile.x0; x < tile.x1; ++x, ++k) {
                result.image.at(x, y) = estimates[k].mean * exposureScale;
                result.samples.addPixel(estimates[k].samples);
                result.nanPixels += estimates[k].caughtNonFinite ? 1 : 0;
            }
        }
    }
    return result;
}

// Adaptive sampling traces its batches of camera rays as packets (those of too few rays one by
// one), each with the ray cone of max_spp's samples: the textured scene's mip-map lookups see it.
TEST(PacketRender, AdaptiveShippedScenesAreBitIdenticalToTracingEachRayAloneAndCountTheSameRays) {
    for (const ShippedScene& scene : {ShippedScene{"cornell.json", Effect::refraction},
                                      ShippedScene{"textured.json", Effect::textureFiltering},
                                      ShippedScene{"default.json", Effect::shadows}}) {
        SCOPED_TRACE(scene.file);
        SceneDescription description = smallShippedScene(scene.file, 4);
        description.render.adaptive = {true, 4, 64, 0.02f, 0.1f};
        const Renderer renderer(description.scene, description.camera, description.render);
        ASSERT_TRUE(renderer.effects().on(scene.needed));
        ASSERT_TRUE(renderer.sampler().adaptive());
        const RenderResult packets = renderer.render();
        const RenderResult single = renderAdaptiveRayByRay(renderer);
        EXPECT_LT(packets.samples.fewest, packets.samples.most);
        expectSameRaysAndPixels(packets, single);
    }
}

// Mirrors and glass over image-textured planes, whose mip-map lookups see each secondary ray's own
// cone: a textured mirror wall, a pane both mirror and glass (it sends the same reflected ray twice,
// for two terms, and a refracted one) and a tinted glass cube (a mesh: the packet walk of its tree;
// inside it, rays meet the side faces past the critical angle and are reflected wholly).
const char* const mirrorsAndGlassScene = R"({
  "camera": {"eye": [0.3, 1.6, 4.2], "look_at": [0.4, 0.5, 0], "fov": 55},
  "image": {"width": 41, "height": 30, "spp": 4, "tile": 11},
  "render": {"ambient": 0.1, "background": [0.3, 0.4, 0.6]},
  "materials": {
    "floor": {"specular": 0.2, "texture": {"type": "image", "file": "textures/brick_albedo.png", "scale": 0.5}},
    "mirror": {"diffuse": 0.4, "specular": 1, "shininess": 500, "reflectivity": 0.85,
               "texture": {"type": "image", "file": "textures/brick_albedo.png", "scale": [2, 1]}},
    "mirror glass": {"diffuse": 0.5, "reflectivity": 0.3, "transparency": 0.6, "ior": 1.3},
    "tinted glass": {"diffuse": 1, "specular": 1, "shininess": 900, "transparency": 0.95, "ior": 1.9,
                     "transmission_filter": [0.6, 0.9, 0.8]}
  },
  "lights": [{"position": [1.5, 3, 2], "intensity": 14}, {"position": [-2, 2, 3], "intensity": 5}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"},
    {"type": "plane", "point": [0, 0, -1.5], "normal": [0, 0, 1], "material": "mirror"},
    {"type": "plane", "point": [2.2, 0, 0], "normal": [-1, 0, 0], "material": "mirror glass"},
    {"type": "cube", "center": [0.6, 0.5, 0], "size": 1, "material": "tinted glass"}
  ]
})";

// Under water, looking up at its surface (a glass plane seen from behind): inside Snell's window
// the rays leave, outside it they are reflected wholly, down onto a textured floor and a mirror.
const char* const snellsWindowScene = R"({
  "camera": {"eye": [0, -1, 2], "look_at": [0, 0, -1], "fov": 80},
  "image": {"width": 38, "height": 27, "spp": 4, "tile": 16},
  "render": {"ambient": 0.2, "background": [0.8, 0.9, 1.0]},
  "materials": {
    "water": {"diffuse": 1, "transparency": 0.97, "ior": 1.33, "transmission_filter": [0.8, 0.95, 1]},
    "floor": {"texture": {"type": "image", "file": "textures/brick_albedo.png", "scale": 0.7}},
    "mirror": {"diffuse": 0.5, "reflectivity": 0.7}
  },
  "lights": [{"position": [0, -0.5, 0], "intensity": 3}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "water"},
    {"type": "plane", "point": [0, -2.5, 0], "normal": [0, 1, 0], "material": "floor"},
    {"type": "sphere", "center": [0.6, -1.6, -1.5], "radius": 0.5, "material": "mirror"}
  ]
})";

// The reflection and refraction rays of a packet are traced bounce by bounce as packets, each lane
// with its own ray cone, weight and depth, and the shadow rays of their hits as packets: every pixel
// must be what tracing each camera ray alone gives, with the same rays counted, with uniform and
// adaptive sampling. Depth limits cut some paths short (1), some after a few bounces (3), and let
// the glass send its rays on (12); at any limit some lanes stop early (misses, the floor).
TEST(PacketRender, MirrorAndGlassRaysInPacketsAreBitIdenticalToTracingEachRayAlone) {
    for (const char* text : {mirrorsAndGlassScene, snellsWindowScene}) {
        std::uint64_t shallowRays = 0;
        for (const int maxDepth : {1, 3, 12}) {
            for (const bool adaptive : {false, true}) {
                SCOPED_TRACE(std::string(text == mirrorsAndGlassScene ? "mirrors and glass" : "Snell's window") +
                             ", max_depth " + std::to_string(maxDepth) + (adaptive ? ", adaptive" : ""));
                SceneDescription description = loadSceneText(text, "scene.json", TESSERA_SOURCE_DIR);
                description.render.maxDepth = maxDepth;
                if (adaptive) {
                    description.render.adaptive = {true, 4, 64, 0.02f, 0.1f};
                }
                const Renderer renderer(description.scene, description.camera, description.render);
                ASSERT_TRUE(renderer.effects().on(Effect::textureFiltering));
                ASSERT_TRUE(renderer.effects().on(Effect::refraction));
                ASSERT_EQ(renderer.sampler().adaptive(), adaptive);
                const RenderResult packets = renderer.render();
                const RenderResult single = adaptive ? renderAdaptiveRayByRay(renderer) : renderRayByRay(renderer);
                EXPECT_GT(packets.rays.reflection, 0u);
                EXPECT_GT(packets.rays.refraction, 0u);
                if (!adaptive) {
                    const std::uint64_t secondary = packets.rays.reflection + packets.rays.refraction;
                    EXPECT_GT(secondary, shallowRays);  // a deeper limit lets more rays on
                    shallowRays = secondary;
                } else {
                    EXPECT_LT(packets.samples.fewest, packets.samples.most);
                }
                if (text == snellsWindowScene) {
                    // Outside the window a hit sends no refracted ray, only its wholly reflected one.
                    EXPECT_LT(packets.rays.refraction * 5 / 4, packets.rays.reflection);
                }
                expectSameRaysAndPixels(packets, single);
            }
        }
    }
}

// A pane both mirror and glass fills the view: every camera ray sends three rays (the mirror ray,
// the Fresnel reflection, the refraction), so each full packet of 64 camera rays sends 192, traced as
// three packets of the next level, one per slot, and each lane's three terms come back in three
// packets. They must be added to its color in slot order, as the single-ray recursion adds them.
TEST(PacketRender, ALanesSecondaryTermsInSeveralPacketsAreAddedInSlotOrder) {
    const char* const paneScene = R"({
      "camera": {"eye": [0.1, 0.2, 3], "look_at": [0, 0, 0], "fov": 30},
      "image": {"width": 32, "height": 16, "spp": 4, "tile": 16},
      "render": {"ambient": 0.1, "background": [0.3, 0.4, 0.6], "max_depth": 1},
      "materials": {
        "mirror glass": {"diffuse": 0.5, "specular": 0.7, "reflectivity": 0.3, "transparency": 0.6, "ior": 1.3},
        "matte": {"diffuse": [0.7, 0.3, 0.2]}
      },
      "lights": [{"position": [1, 2, 3], "intensity": 9}, {"position": [-1, 1, -3], "intensity": 6}],
      "objects": [
        {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "mirror glass"},
        {"type": "sphere", "center": [0.2, 0, -2], "radius": 1, "material": "matte"}
      ]
    })";
    const SceneDescription description = loadSceneText(paneScene, "pane.json", "");
    const Renderer renderer(description.scene, description.camera, description.render);
    const RenderResult packets = renderer.render();
    ASSERT_EQ(packets.rays.primary, 32u * 16u * 4u);
    ASSERT_EQ(packets.rays.reflection, 2 * packets.rays.primary);  // the mirror and the Fresnel term
    ASSERT_EQ(packets.rays.refraction, packets.rays.primary);
    expectSameRaysAndPixels(packets, renderRayByRay(renderer));
}

// Coincident objects seen directly and in mirrors: two identical glass cubes of different tints
// and two identical spheres, one mirror and one matte, so that camera rays and the reflection and
// refraction rays behind them tie between two objects at the same t, and which object wins (the
// first in the file, Scene::intersect) shows in the color; a grid mesh lies in the floor plane.
const char* const coincidentObjectsScene = R"({
  "camera": {"eye": [0.2, 1.4, 4.0], "look_at": [0, 0.5, 0], "fov": 60},
  "image": {"width": 40, "height": 30, "spp": 4, "tile": 12},
  "render": {"ambient": 0.1, "background": [0.3, 0.4, 0.6], "max_depth": 6},
  "materials": {
    "floor": {"diffuse": [0.7, 0.6, 0.5], "reflectivity": 0.3},
    "mirror": {"diffuse": 0.3, "reflectivity": 0.8},
    "matte": {"diffuse": [0.2, 0.8, 0.3]},
    "green glass": {"diffuse": 1, "transparency": 0.9, "ior": 1.5, "transmission_filter": [0.5, 1, 0.6]},
    "red glass": {"diffuse": 1, "transparency": 0.9, "ior": 1.5, "transmission_filter": [1, 0.4, 0.4]},
    "grid": {"diffuse": [0.2, 0.2, 0.8]}
  },
  "lights": [{"position": [2, 4, 3], "intensity": 20}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"},
    {"type": "plane", "point": [0, 0, -2], "normal": [0, 0, 1], "material": "mirror"},
    {"type": "cube", "center": [-0.7, 0.5, 0], "size": 0.9, "material": "green glass"},
    {"type": "sphere", "center": [0.8, 0.6, -0.3], "radius": 0.6, "material": "mirror"},
    {"type": "cube", "center": [-0.7, 0.5, 0], "size": 0.9, "material": "red glass"},
    {"type": "sphere", "center": [0.8, 0.6, -0.3], "radius": 0.6, "material": "matte"},
    {"type": "grid", "center": [0, 0, 0], "size": [3, 3], "cells": [6, 6], "material": "grid"}
  ]
})";

// Secondary rays go in packets in every scene: with several bounded objects, ties between them
// included, every pixel is what tracing each camera ray alone gives, with the same rays counted.
// The kitchen (scenes/bench/kitchen.json: mirrors, glass and a hundred objects) is the scene whose
// secondary rays met such ties at depth 5 and 6: at 320 x 240 and 4 spp, with a tie rule that kept
// the first object each walk met, its packets differed from its single rays in 10 pixels.
TEST(PacketRender, SecondaryRaysAmongSeveralObjectsInPacketsAreBitIdenticalToTracingEachRayAlone) {
    for (const bool adaptive : {false, true}) {
        for (const bool kitchen : {false, true}) {
            SCOPED_TRACE(std::string(kitchen ? "kitchen" : "coincident objects") + (adaptive ? ", adaptive" : ""));
            SceneDescription description = kitchen ? smallShippedScene("bench/kitchen.json", 4)
                                                   : loadSceneText(coincidentObjectsScene, "coincident.json", "");
            if (kitchen && !adaptive) {
                description.render.width = 320;
                description.render.height = 240;
                description.render.tileSize = 16;
            }
            if (adaptive) {
                description.render.adaptive = {true, 4, 64, 0.02f, 0.1f};
            }
            const Renderer renderer(description.scene, description.camera, description.render);
            ASSERT_TRUE(renderer.effects().on(Effect::reflection));
            ASSERT_TRUE(renderer.effects().on(Effect::refraction));
            const RenderResult packets = renderer.render();
            const RenderResult single = adaptive ? renderAdaptiveRayByRay(renderer) : renderRayByRay(renderer);
            EXPECT_GT(packets.rays.reflection, 0u);
            EXPECT_GT(packets.rays.refraction, 0u);
            expectSameRaysAndPixels(packets, single);
        }
    }
}

}  // namespace
