// Adaptive supersampling (issue 17): each power-of-two prefix of a pixel's sample sequence is
// stratified, the stopping rule's standard error and error per sample, and renders where the
// samples go: exactly min_spp on a flat image, the most on the pixels a hard edge crosses and fewer
// on their neighbours (the edge's first rounds, their error estimate's prior), an edge pixel stopped short of
// max_spp once its error per sample is below the threshold, a feature a pixel's own first samples
// all miss refined because a neighbour sees it, the same image and counts for any thread count and
// tile size, and an adaptive render that never refines takes min_spp samples whichever limit stops it.
#include "tessera/core/Image.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/CancelFlag.hpp"
#include "tessera/render/PixelSampler.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/render/SampleSequence.hpp"
#include "tessera/render/Tiles.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace tessera;

SceneDescription loadText(const std::string& json) {
    return loadSceneText(json, "test.json", "");
}

// PixelSampler::estimateTile on its own: the first rounds of the tile and its ring inside the
// image traced first, into a FirstRounds of their rows, by the same `radiance`.
template <class Radiance>
void estimateTileAlone(const PixelSampler& sampler, const Tile& tile, int imageWidth, int imageHeight, Radiance&& radiance,
                       std::vector<PixelEstimate>& estimates, const CancelFlag* cancel = nullptr) {
    const Tile ring{std::max(0, tile.x0 - 1), std::max(0, tile.y0 - 1), std::min(imageWidth, tile.x1 + 1),
                    std::min(imageHeight, tile.y1 + 1)};
    PixelSampler::FirstRounds rounds;
    rounds.reset(imageWidth, ring.y0, ring.y1);
    sampler.traceFirstRounds(ring, [](int, int) { return true; }, radiance, rounds, cancel);
    sampler.estimateTile(tile, imageWidth, imageHeight, rounds, radiance, estimates, cancel);
}

// Each block of 2^k samples of a sequence that starts at a multiple of 2^k is a (0, 2)-net: every
// elementary interval of the pixel, 2^a x 2^b cells with a + b = k, holds exactly one of them
// (Owen scrambling keeps the Sobol sequence's net property). So any 4, 16 or 64 samples the
// adaptive rounds take are stratified as a jittered 2 x 2, 4 x 4 or 8 x 8 grid is, and 8 or 32
// as finely along each axis.
TEST(SampleSequenceTest, EachAlignedBlockOfAPowerOfTwoSamplesHasOneInEachElementaryInterval) {
    for (const std::uint64_t seed : {0u, 1u, 7u, 99u}) {
        for (const int x : {0, 5}) {
            const SampleSequence sequence(seed, x, 3);
            for (int k = 0; k <= 8; ++k) {
                const std::uint32_t count = 1u << k;
                for (const std::uint32_t start : {0u, count, 3u * count}) {
                    std::vector<glm::vec2> block;
                    for (std::uint32_t index = start; index < start + count; ++index) {
                        const glm::vec2 p = sequence.sample(index);
                        ASSERT_TRUE(p.x >= 0.0f && p.x < 1.0f && p.y >= 0.0f && p.y < 1.0f);
                        block.push_back(p);
                    }
                    for (int a = 0; a <= k; ++a) {
                        const auto columns = static_cast<float>(1 << a);
                        const auto rows = static_cast<float>(1 << (k - a));
                        std::set<std::pair<int, int>> occupied;
                        for (const glm::vec2& p : block) {
                            occupied.emplace(static_cast<int>(std::floor(p.x * columns)), static_cast<int>(std::floor(p.y * rows)));
                        }
                        EXPECT_EQ(occupied.size(), block.size())
                            << "seed " << seed << ", k " << k << ", start " << start << ", " << (1 << a) << " columns";
                    }
                }
            }
        }
    }
}

// Each pixel's scrambles are its own: two pixels, or two seeds, share no sample; the same pixel and
// seed always give the same sequence.
TEST(SampleSequenceTest, EachPixelAndSeedHasItsOwnSequenceAndTheSamePixelAlwaysTheSame) {
    const SampleSequence a(3, 10, 4);
    const SampleSequence b(3, 11, 4);
    const SampleSequence c(4, 10, 4);
    for (std::uint32_t index = 0; index < 16; ++index) {
        EXPECT_EQ(a.sample(index), SampleSequence(3, 10, 4).sample(index));
        EXPECT_NE(a.sample(index), b.sample(index)) << index;
        EXPECT_NE(a.sample(index), c.sample(index)) << index;
    }
}

// The sequence is Burley 2020's listing, bit for bit: his nested scramble (reverse the bits, add the
// seed, the four multiply-xor steps, reverse back) of van der Corput's radical inverse and of the
// second Sobol dimension from its direction numbers v_0 = 2^31, v_k = v_(k-1) ^ (v_(k-1) >> 1),
// each with its scramble from the pixel's generator, the top 24 bits of each coordinate. The
// sampler takes a shorter route to the same bits (src/render/SampleSequence.cpp); the adaptive
// images depend on every one of them.
TEST(SampleSequenceTest, EachSampleIsBurleysNestedScrambleOfTheSobolPointAsHeListsIt) {
    const auto reverse = [](std::uint32_t x) {
        std::uint32_t reversed = 0;
        for (int bit = 0; bit < 32; ++bit, x >>= 1u) {
            reversed = (reversed << 1u) | (x & 1u);
        }
        return reversed;
    };
    const auto scramble = [&](std::uint32_t x, std::uint32_t seed) {
        x = reverse(x);
        x += seed;
        x ^= x * 0x6c50b47cu;
        x ^= x * 0xb82f1e52u;
        x ^= x * 0xc7afe638u;
        x ^= x * 0x8d22f6e6u;
        return reverse(x);
    };
    const auto sobolSecond = [](std::uint32_t index) {
        std::uint32_t value = 0;
        for (std::uint32_t direction = 0x80000000u; index != 0; index >>= 1u, direction ^= direction >> 1u) {
            value ^= (index & 1u) != 0 ? direction : 0u;
        }
        return value;
    };
    const auto unit = [](std::uint32_t bits) { return static_cast<float>(bits >> 8u) * 0x1p-24f; };
    const std::pair<int, int> pixels[] = {{0, 0}, {17, 3}, {1919, 1079}};
    for (const std::uint64_t seed : {0u, 5u, 123456789u}) {
        for (const auto& [x, y] : pixels) {
            Random random = Random::forPixel(seed, x, y);
            const std::uint32_t scrambleX = random.nextUint32();
            const std::uint32_t scrambleY = random.nextUint32();
            const SampleSequence sequence(seed, x, y);
            for (std::uint32_t index = 0; index < 65536u; index += index < 512u ? 1u : 97u) {
                const glm::vec2 got = sequence.sample(index);
                ASSERT_EQ(got.x, unit(scramble(reverse(index), scrambleX))) << seed << ", " << x << ", " << y << ": " << index;
                ASSERT_EQ(got.y, unit(scramble(sobolSecond(index), scrambleY))) << seed << ", " << x << ", " << y << ": " << index;
            }
        }
    }
}

// sqrt(s^2 / n) of the channel where it is largest, from the sums the sampler keeps.
TEST(PixelSamplerTest, StandardErrorOfMeanIsTheLargestChannelsSampleDeviationOverRootN) {
    const auto of = [](const std::vector<glm::dvec3>& values) {
        glm::dvec3 sum(0.0);
        glm::dvec3 squares(0.0);
        for (const glm::dvec3& v : values) {
            sum += v;
            squares += v * v;
        }
        return standardErrorOfMean(sum, squares, static_cast<int>(values.size()));
    };
    EXPECT_EQ(of({glm::dvec3(0.3), glm::dvec3(0.3), glm::dvec3(0.3), glm::dvec3(0.3)}), 0.0f);
    EXPECT_EQ(of({glm::dvec3(0.9)}), 0.0f);  // one sample estimates no variance
    // Green holds 0, 0, 1, 1: s^2 = 1/3, so the standard error is sqrt(1/12); red and blue agree.
    EXPECT_FLOAT_EQ(of({glm::dvec3(0.5, 0.0, 0.2), glm::dvec3(0.5, 0.0, 0.2), glm::dvec3(0.5, 1.0, 0.2),
                        glm::dvec3(0.5, 1.0, 0.2)}),
                    static_cast<float>(std::sqrt(1.0 / 12.0)));
    // 1, 2, 3: s^2 = 1, standard error 1 / sqrt(3).
    EXPECT_FLOAT_EQ(of({glm::dvec3(0.0, 0.0, 1.0), glm::dvec3(0.0, 0.0, 2.0), glm::dvec3(0.0, 0.0, 3.0)}),
                    static_cast<float>(1.0 / std::sqrt(3.0)));
}

// The stopping rule's measure: the standard deviation over n^1.5, s / n^1.5, of the largest channel
// (Mitchell 1996's rate for stratified samples): at the same variance, twice the samples divide it
// by 2^1.5, not by 2 as s / n would.
TEST(PixelSamplerTest, ErrorPerSampleIsTheStandardDeviationOverNToThePower1Point5) {
    const auto of = [](int zeros, int ones) {
        glm::dvec3 sum(0.0);
        glm::dvec3 squares(0.0);
        for (int k = 0; k < ones; ++k) {
            sum += glm::dvec3(0.1, 1.0, 0.2);
            squares += glm::dvec3(0.01, 1.0, 0.04);
        }
        sum += static_cast<double>(zeros) * glm::dvec3(0.1, 0.0, 0.2);
        squares += static_cast<double>(zeros) * glm::dvec3(0.01, 0.0, 0.04);
        return errorPerSample(sum, squares, zeros + ones);
    };
    EXPECT_EQ(of(1, 0), 0.0f);  // one sample estimates no variance
    EXPECT_EQ(of(3, 0), 0.0f);
    // Green holds 0, 0, 1, 1: s^2 = 1/3, over 4^1.5 = 8: sqrt(1/3) / 8.
    EXPECT_FLOAT_EQ(of(2, 2), static_cast<float>(std::sqrt(1.0 / 3.0) / 8.0));
    // Eight of each: s^2 = 4/15, so s / n^1.5 = sqrt(4/15) / 64, an eighth of what it was at n = 4 but
    // for s^2's n / (n - 1); the standard error only halves.
    EXPECT_FLOAT_EQ(of(8, 8), static_cast<float>(std::sqrt(4.0 / 15.0) / 64.0));
    EXPECT_FLOAT_EQ(of(8, 8) / of(2, 2), static_cast<float>(std::sqrt(4.0 / 15.0 * 3.0) / 8.0));
    // At one variance (a prior of 2^30 degrees of freedom, against which the own samples' 0 weighs
    // nothing), doubling n divides the measure by 2^1.5.
    const glm::dvec3 zero(0.0);
    for (const int n : {4, 16, 64}) {
        EXPECT_NEAR(errorPerSample(zero, zero, n, 0.04, 1 << 30) / errorPerSample(zero, zero, 2 * n, 0.04, 1 << 30),
                    std::pow(2.0, 1.5), 1e-5) << n;
    }
}

TEST(PixelSamplerTest, SampleTallySumsPixelsAndKeepsTheFewestAndTheMost) {
    SampleTally a;
    a.addPixel(16);
    a.addPixel(4);
    SampleTally b;
    b.addPixel(64);
    SampleTally none;
    a += none;
    EXPECT_EQ(a.fewest, 4);
    a += b;
    EXPECT_EQ(a.pixels, 3u);
    EXPECT_EQ(a.samples, 84u);
    EXPECT_EQ(a.fewest, 4);
    EXPECT_EQ(a.most, 64);
    EXPECT_DOUBLE_EQ(a.mean(), 28.0);
    none += a;
    EXPECT_EQ(none.fewest, 4);
    EXPECT_EQ(none.most, 64);
}

TEST(PixelSamplerTest, SampleTallyAddPixelsIsAddPixelOncePerPixel) {
    SampleTally once;
    once.addPixel(9);
    SampleTally each = once;
    for (int k = 0; k < 12; ++k) {
        each.addPixel(4);
    }
    once.addPixels(12, 4);
    once.addPixels(0, 1);  // no pixel: the fewest stays 4
    EXPECT_EQ(once.pixels, each.pixels);
    EXPECT_EQ(once.samples, each.samples);
    EXPECT_EQ(once.fewest, 4);
    EXPECT_EQ(once.most, 9);
    SampleTally fresh;
    fresh.addPixels(3, 16);
    EXPECT_EQ(fresh.pixels, 3u);
    EXPECT_EQ(fresh.samples, 48u);
    EXPECT_EQ(fresh.fewest, 16);
    EXPECT_EQ(fresh.most, 16);
}

// A plane y = 0 seen straight from above under ambient light only: one color in every pixel.
const char* const flatScene = R"({
  "camera": {"eye": [0, 3, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
  "image": {"width": 24, "height": 20, "adaptive": {"min_spp": 4, "max_spp": 64, "threshold": 0}},
  "render": {"ambient": 0.5, "background": [0.2, 0.3, 0.4]},
  "materials": {"matte": {"diffuse": [0.7, 0.5, 0.3]}},
  "objects": [{"type": "plane", "material": "matte"}]
})";

TEST(PixelSamplerTest, AFlatImageGetsExactlyMinSppEverywhere) {
    // The plane at min_spp 4; the background alone at min_spp 9 (a square, not a power of 2) and at
    // 2 (a power of 2, not a square).
    for (const int variant : {0, 1, 2}) {
        SceneDescription d = loadText(flatScene);
        ASSERT_TRUE(d.render.adaptive.on);
        if (variant == 1) {
            d = loadText(R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]},
                             "image": {"width": 24, "height": 20, "adaptive": {"min_spp": 9, "max_spp": 144}},
                             "render": {"background": [0.2, 0.3, 0.4]}})");
        } else if (variant == 2) {
            d = loadText(R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]},
                             "image": {"width": 24, "height": 20, "adaptive": {"min_spp": 2, "max_spp": 64}},
                             "render": {"background": [0.2, 0.3, 0.4]}})");
        }
        const int minSpp = d.render.adaptive.minSpp;
        const Renderer renderer(d.scene, d.camera, d.render);
        const RenderResult result = renderer.render();
        EXPECT_EQ(result.samples.pixels, 24u * 20u);
        EXPECT_EQ(result.samples.fewest, minSpp);
        EXPECT_EQ(result.samples.most, minSpp);
        EXPECT_EQ(result.rays.primary, 24u * 20u * static_cast<std::uint64_t>(minSpp));  // each first round once
        const RenderResult counts = renderer.renderAov(Aov::spp);
        for (int y = 0; y < 20; ++y) {
            for (int x = 0; x < 24; ++x) {
                ASSERT_EQ(counts.image.at(x, y), glm::vec3(static_cast<float>(minSpp))) << x << ", " << y;
            }
        }
    }
}

// The plane x = -1 faces a camera at the origin looking down -z: every ray with a leftward
// direction meets it, every other ray leaves the scene. The edge between them is the image's
// vertical center line, x = 10.5 on a 21-pixel-wide image: through the middle of column 10, so that
// any 2^k (k >= 1) first samples of a pixel's sequence there lie half on each side (the two
// elementary intervals of half the pixel each hold half of them), while every sample of another
// column lies on one side.
const char* const edgeScene = R"({
  "camera": {"eye": [0, 0, 0], "look_at": [0, 0, -1], "fov": 40},
  "image": {"width": 21, "height": 9, "adaptive": {"min_spp": 4, "max_spp": 64, "threshold": 0.001, "contrast": 0.1}},
  "render": {"ambient": 1, "background": 0.1},
  "materials": {"wall": {"diffuse": 0.5}},
  "objects": [{"type": "plane", "point": [-1, 0, 0], "normal": [1, 0, 0], "material": "wall"}]
})";

TEST(PixelSamplerTest, AHardEdgeGetsTheMostSamplesOnItsPixelsAndFewerOnTheirNeighboursByTheirFirstRounds) {
    SceneDescription d = loadText(edgeScene);
    ASSERT_EQ(d.render.adaptive.contrast, 0.1f);
    for (const bool neighbourTest : {true, false}) {
        SCOPED_TRACE(neighbourTest ? "contrast 0.1" : "contrast 1");
        d.render.adaptive.contrast = neighbourTest ? 0.1f : 1.0f;
        const Renderer renderer(d.scene, d.camera, d.render);
        const RenderResult counts = renderer.renderAov(Aov::spp);
        for (int y = 0; y < 9; ++y) {
            for (int x = 0; x < 21; ++x) {
                // On the edge, half of n samples 0.5 and half 0.1: s^2 = 0.04 n / (n - 1), which
                // its neighbours' first rounds (2 of 8 on the edge, variance 0.053) moderate to
                // about 0.04 (n + 1) / (n + 2); s / n^1.5 is 0.023 at n = 4 and 0.0011 at n = 32,
                // above 0.001, so every edge pixel reaches max_spp. Columns 9 and 11 agree with
                // themselves, but 3 of their 8 neighbours (2 of 5 on the image's top and bottom rows)
                // are the edge's: the prior variance 0.020 (0.021), counted as 3 degrees of
                // freedom, gives s / n^1.5 = 0.0125 at n = 4, 0.0034 at 8 and 0.0009 at 16, so they stop
                // at 16 with or without the neighbour test (which alone would refine them once, to
                // 8); columns 8 and 12 see only neighbours whose first rounds agree.
                float expected = 4.0f;
                if (x == 10) {
                    expected = 64.0f;
                } else if (x == 9 || x == 11) {
                    expected = 16.0f;
                }
                EXPECT_EQ(counts.image.at(x, y).x, expected) << x << ", " << y;
            }
        }
        const RenderResult result = renderer.render();
        EXPECT_EQ(result.samples.fewest, 4);
        EXPECT_EQ(result.samples.most, 64);
        EXPECT_EQ(result.samples.samples, 9u * (18u * 4u + 2u * 16u + 64u));
        // Off the edge the two sides are their own flat colors; on it, a mix of the two.
        EXPECT_FLOAT_EQ(result.image.at(3, 4).x, 0.5f);
        EXPECT_FLOAT_EQ(result.image.at(9, 4).x, 0.5f);
        EXPECT_FLOAT_EQ(result.image.at(17, 4).x, 0.1f);
        EXPECT_GT(result.image.at(10, 4).x, 0.1f);
        EXPECT_LT(result.image.at(10, 4).x, 0.5f);
    }
}

// The stopping rule weighs a pixel's error against the samples it costs: the same edge with room
// for 256 samples stops at 64, where s / n^1.5 = 0.2 sqrt(64 / 63) / 512 = 0.0004 falls below the
// threshold 0.001, though the standard error there, 0.025, is 25 times the threshold (a
// tolerance on the standard error would refine it to 256); at 32, s / n^1.5 = 0.0011 still refines.
TEST(PixelSamplerTest, AnEdgePixelStopsWhereItsErrorPerSampleFallsBelowTheThresholdShortOfMaxSpp) {
    SceneDescription d = loadText(edgeScene);
    d.render.adaptive.maxSpp = 256;
    ASSERT_EQ(d.render.adaptive.threshold, 0.001f);
    const Renderer renderer(d.scene, d.camera, d.render);
    const RenderResult counts = renderer.renderAov(Aov::spp);
    for (int y = 0; y < 9; ++y) {
        for (int x = 0; x < 21; ++x) {
            const float expected = x == 10 ? 64.0f : (x == 9 || x == 11 ? 16.0f : 4.0f);
            EXPECT_EQ(counts.image.at(x, y).x, expected) << x << ", " << y;
        }
    }
    const glm::dvec3 half(0.5);
    glm::dvec3 sum(0.0);
    glm::dvec3 squares(0.0);
    for (int k = 0; k < 32; ++k) {
        sum += half - glm::dvec3(0.1);  // the 0.1 samples, less the first 0.5 (the sampler's sums)
        squares += (half - glm::dvec3(0.1)) * (half - glm::dvec3(0.1));
    }
    EXPECT_LT(errorPerSample(sum, squares, 64), d.render.adaptive.threshold);
    EXPECT_GT(standardErrorOfMean(sum, squares, 64), 20.0f * d.render.adaptive.threshold);
}

// The moderated variance: a pixel whose own n samples agree (s_own = 0) still disagrees by its
// prior, sqrt(ν0 s0^2 / (n - 1 + ν0)) / n^1.5, less with every round; samples that disagree as much
// as the prior keep their own s / n^1.5; and without a prior it is the sample variance's alone.
TEST(PixelSamplerTest, ErrorPerSampleModeratesTheSampleVarianceByThePriorsDegreesOfFreedom) {
    const glm::dvec3 zero(0.0);
    const double prior = 0.04;
    for (const int n : {4, 8, 16, 64}) {
        const double expected = std::sqrt(3.0 * prior / (n - 1 + 3)) / std::pow(n, 1.5);
        EXPECT_NEAR(errorPerSample(zero, zero, n, prior, 3), expected, 1e-7) << n;
        EXPECT_LT(errorPerSample(zero, zero, 2 * n, prior, 3), errorPerSample(zero, zero, n, prior, 3)) << n;
        EXPECT_EQ(errorPerSample(zero, zero, n, prior, 0), 0.0f) << n;
        // n values, half 0.2 apart: s^2 = 0.01 n / (n - 1); a prior of that variance changes nothing.
        const glm::dvec3 sum(0.2 * n / 2);
        const glm::dvec3 squares(0.04 * n / 2);
        const double own = 0.01 * n / (n - 1);
        EXPECT_NEAR(errorPerSample(sum, squares, n, own, 3), errorPerSample(sum, squares, n), 1e-7) << n;
        EXPECT_NEAR(errorPerSample(sum, squares, n), std::sqrt(own) / std::pow(n, 1.5), 1e-7) << n;
    }
    EXPECT_EQ(errorPerSample(zero, zero, 1), 0.0f);
    EXPECT_GT(errorPerSample(zero, zero, 1, prior, 3), 0.0f);  // one sample: the prior alone
}

// A 3 x 3 image, black but for a bright region that covers pixel (2, 1) and reaches into pixel
// (1, 1) by a sliver narrower than the gap between that pixel's right edge and its rightmost first
// sample: all four first samples of (1, 1) miss it, so they agree, and only the neighbour test can
// see that (2, 1), beside it, is bright.
TEST(PixelSamplerTest, AFeatureThatAPixelsFirstSamplesAllMissButANeighbourSeesIsRefined) {
    for (const std::uint64_t seed : {0u, 1u, 2u, 3u, 4u}) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        RenderSettings settings;
        settings.width = 3;
        settings.height = 3;
        settings.seed = seed;
        settings.adaptive = {true, 4, 64, 0.01f, 0.1f};
        const SampleSequence sequence(seed, 1, 1);
        float rightmost = 0.0f;
        for (std::uint32_t index = 0; index < 4; ++index) {
            rightmost = std::max(rightmost, sequence.sample(index).x);
        }
        const float sliver = 0.5f * (1.0f - rightmost);
        ASSERT_GT(sliver, 0.0f);
        std::map<int, int> samplesOfRound;  // by the refinement round each sample was taken in
        const auto radiance = [&](const glm::vec2* positions, int count, int round, glm::vec3* samples, std::uint32_t* rays) {
            for (int k = 0; k < count; ++k) {
                rays[k] = 1;
                ++samplesOfRound[round];
                const glm::vec2 p = positions[k];
                samples[k] = p.x >= 2.0f - sliver && p.y >= 1.0f && p.y < 2.0f ? glm::vec3(1.0f) : glm::vec3(0.0f);
            }
        };
        std::vector<PixelEstimate> estimates;
        estimateTileAlone(PixelSampler(settings, true), Tile{0, 0, 3, 3}, 3, 3, radiance, estimates);
        ASSERT_EQ(estimates.size(), 9u);
        // The first rounds of 4 samples, each first refinement's 4 more.
        EXPECT_EQ(samplesOfRound[0], 9 * 4);
        EXPECT_GE(samplesOfRound[1], 4);
        EXPECT_EQ(samplesOfRound[1] % 4, 0);
        EXPECT_GE(estimates[4].samples, 8);  // pixel (1, 1)
        EXPECT_EQ(estimates[5].mean, glm::vec3(1.0f));  // pixel (2, 1) sees only the bright region
        EXPECT_EQ(estimates[3].samples, 4);   // pixel (0, 1): its neighbours' first rounds are black too
        settings.adaptive.contrast = 1.0f;
        estimateTileAlone(PixelSampler(settings, true), Tile{0, 0, 3, 3}, 3, 3, radiance, estimates);
        EXPECT_EQ(estimates[4].samples, 4) << "without the neighbour test its own samples agree";
    }
}

// The stopping rule weighs a pixel's error by what its samples cost (Neyman's allocation with
// costs: s / (n^1.5 sqrt(c))). The same samples, the same values, so the same variance at every n:
// where each sample of the right half costs 9 rays in place of 1, those pixels take at most as
// many samples as before and some fewer, and the left half, whose decisions read only its own
// sums and its neighbours' first rounds, takes exactly as many. And the cost is a square root:
// every sample costing 4 rays refines as a cost of 1 does at twice the threshold.
TEST(PixelSamplerTest, APixelWhoseSamplesCostMoreRaysGetsFewerSamplesAtTheSameVariance) {
    RenderSettings settings;
    settings.width = 16;
    settings.height = 8;
    settings.adaptive = {true, 4, 64, 0.005f, 1.0f};  // contrast 1: no neighbour test, the rule alone
    const auto counts = [&](float threshold, auto&& raysAt) {
        settings.adaptive.threshold = threshold;
        const auto radiance = [&](const glm::vec2* positions, int count, int, glm::vec3* samples, std::uint32_t* rays) {
            for (int k = 0; k < count; ++k) {
                const glm::vec2 p = positions[k];
                samples[k] = glm::vec3(0.5f + 0.5f * std::sin(5.0f * p.x) * std::sin(7.0f * p.y));
                rays[k] = raysAt(p);
            }
        };
        std::vector<PixelEstimate> estimates;
        estimateTileAlone(PixelSampler(settings, true), Tile{0, 0, settings.width, settings.height}, settings.width,
                          settings.height, radiance, estimates);
        std::vector<int> samples;
        for (const PixelEstimate& estimate : estimates) {
            samples.push_back(estimate.samples);
        }
        return samples;
    };
    const auto right = [&](std::size_t k) { return static_cast<int>(k) % settings.width >= settings.width / 2; };
    const std::vector<int> cheap = counts(0.005f, [](const glm::vec2&) { return 1u; });
    const std::vector<int> costly = counts(0.005f, [&](const glm::vec2& p) { return p.x >= 8.0f ? 9u : 1u; });
    ASSERT_EQ(cheap.size(), costly.size());
    int fewer = 0;
    int refinedRight = 0;
    for (std::size_t k = 0; k < cheap.size(); ++k) {
        if (right(k)) {
            EXPECT_LE(costly[k], cheap[k]) << k;
            fewer += costly[k] < cheap[k] ? 1 : 0;
            refinedRight += cheap[k] > 4 ? 1 : 0;
        } else {
            EXPECT_EQ(costly[k], cheap[k]) << k;
        }
    }
    EXPECT_GT(refinedRight, 8);  // the values disagree enough that the cheap right half refines
    EXPECT_GT(fewer, refinedRight / 2);
    EXPECT_EQ(counts(0.005f, [](const glm::vec2&) { return 4u; }), counts(0.01f, [](const glm::vec2&) { return 1u; }));
}

// Cancellation inside a refinement round: at max_spp 65536 the last round of one band of a 16 x 16
// tile is 128 x 32768 samples, minutes of a real scene, so the request must stop the next batch,
// not wait for the round's end (issue 18: Ctrl-C takes effect within a second).
TEST(PixelSamplerTest, ACancelRequestedDuringARefinementRoundTracesNoFurtherBatch) {
    RenderSettings settings;
    settings.width = 16;
    settings.height = 16;
    settings.adaptive = {true, 4, 65536, 0.0f, 1.0f};  // threshold 0: every pixel refines to the end
    CancelFlag cancel;
    int batches = 0;
    int batchesAfterRequest = 0;
    Random noise(7, 0);
    const auto radiance = [&](const glm::vec2*, int count, int round, glm::vec3* samples, std::uint32_t* rays) {
        ++batches;
        if (cancel.requested()) {
            ++batchesAfterRequest;
        }
        if (round == 2 && !cancel.requested()) {
            cancel.request();  // in the middle of the second refinement round of the first band
        }
        for (int k = 0; k < count; ++k) {
            samples[k] = glm::vec3(noise.nextFloat());
            rays[k] = 1;
        }
    };
    std::vector<PixelEstimate> estimates;
    estimateTileAlone(PixelSampler(settings, true), Tile{0, 0, 16, 16}, 16, 16, radiance, estimates, &cancel);
    EXPECT_TRUE(cancel.requested());
    EXPECT_EQ(batchesAfterRequest, 0);
    // Without the request the band's rounds alone would take 128 x (4 + 4 + 8 + 16 + ...) samples.
    EXPECT_LT(batches, 200);
}

// No room to refine (max_spp = min_spp) and a threshold and contrast that nothing exceeds stop
// every pixel at its first round alike: the same min_spp samples, so the same image bit for bit.
TEST(PixelSamplerTest, AnAdaptiveRenderThatNeverRefinesTakesItsFirstRoundWhicheverLimitStopsIt) {
    SceneDescription d = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/default.json");
    d.render.width = 40;
    d.render.height = 30;
    RenderSettings noRoom = d.render;
    noRoom.adaptive = {true, 9, 9, 0.0f, 0.0f};
    RenderSettings neverDisagree = d.render;
    neverDisagree.adaptive = {true, 9, 144, 1.0f, 1.0f};  // no standard error or difference of values in [0, 1] exceeds 1
    const RenderResult a = Renderer(d.scene, d.camera, noRoom).render();
    const RenderResult b = Renderer(d.scene, d.camera, neverDisagree).render();
    EXPECT_EQ(countDifferentPixels(a.image, b.image), 0u);
    EXPECT_EQ(a.rays.primary, 40u * 30u * 9u);  // each first round once
    EXPECT_EQ(b.rays.primary, a.rays.primary);
    EXPECT_EQ(b.samples.most, 9);
    // With room and a threshold of 0 the edges of the scene are refined: the limits do stop it.
    neverDisagree.adaptive.threshold = 0.0f;
    EXPECT_GT(Renderer(d.scene, d.camera, neverDisagree).render().samples.most, 9);
}

TEST(PixelSamplerTest, AdaptiveImageAndSampleCountsAreTheSameForAnyThreadCountAndTileSize) {
    SceneDescription d = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/default.json");
    d.render.width = 48;
    d.render.height = 36;
    // The default first round of 4 and the smallest, 2.
    for (const int minSpp : {4, 2}) {
        SCOPED_TRACE("min_spp " + std::to_string(minSpp));
        d.render.adaptive = {true, minSpp, 64, 0.005f, 0.1f};
        RenderSettings reference = d.render;
        reference.threads = 1;
        reference.tileSize = 16;
        const Renderer referenceRenderer(d.scene, d.camera, reference);
        const RenderResult expected = referenceRenderer.render();
        const RenderResult expectedCounts = referenceRenderer.renderAov(Aov::spp);
        ASSERT_GT(expected.samples.most, expected.samples.fewest);  // some pixels were refined
        for (const int threads : {1, 2, 3}) {
            for (const int tile : {1, 7, 64}) {
                SCOPED_TRACE("threads " + std::to_string(threads) + ", tile " + std::to_string(tile));
                RenderSettings settings = d.render;
                settings.threads = threads;
                settings.tileSize = tile;
                const Renderer renderer(d.scene, d.camera, settings);
                const RenderResult result = renderer.render();
                EXPECT_EQ(countDifferentPixels(result.image, expected.image), 0u);
                EXPECT_EQ(result.samples.samples, expected.samples.samples);
                EXPECT_EQ(result.samples.fewest, expected.samples.fewest);
                EXPECT_EQ(result.samples.most, expected.samples.most);
                // Each pixel's own samples, its first round traced once for every tile that reads it.
                EXPECT_EQ(result.rays.primary, result.samples.samples);
                EXPECT_EQ(countDifferentPixels(renderer.renderAov(Aov::spp).image, expectedCounts.image), 0u);
            }
        }
    }
}

TEST(PixelSamplerTest, WithoutAntiAliasingAnAdaptiveSceneTakesOneSampleAtEachPixelCenter) {
    SceneDescription d = loadText(edgeScene);
    const EffectSet effects = analyzeEffects(d.scene, d.render, EffectRequests{});
    ASSERT_TRUE(effects.on(Effect::antiAliasing));
    EffectRequests off;
    off[static_cast<std::size_t>(Effect::antiAliasing)] = {EffectMode::off, "--effects"};
    const Renderer renderer(d.scene, d.camera, d.render, analyzeEffects(d.scene, d.render, off));
    const RenderResult result = renderer.render();
    EXPECT_EQ(result.samples.fewest, 1);
    EXPECT_EQ(result.samples.most, 1);
}

}  // namespace
