// Mip-maps: the pyramid's sizes and box weights for odd sides, the mean it keeps at every level, and
// the trilinear lookup over a footprint (its level, and bilinear where the footprint is a texel or less).

#include "tessera/appearance/MipMap.hpp"
#include "tessera/appearance/TexelSpan.hpp"
#include "tessera/appearance/Texture.hpp"
#include "tessera/core/Random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

using namespace tessera;

namespace {

std::shared_ptr<const TextureImage> imageOf(int width, int height, int channels, std::vector<float> texels) {
    auto image = std::make_shared<TextureImage>();
    image->width = width;
    image->height = height;
    image->channels = channels;
    image->texels = std::move(texels);
    return image;
}

// A checkerboard of `squares` x `squares` texels per square, of 0 and 1, width x height texels.
std::shared_ptr<const TextureImage> checkerboard(int width, int height, int squares) {
    std::vector<float> texels;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            texels.push_back(static_cast<float>((x / squares + y / squares) % 2));
        }
    }
    return imageOf(width, height, 1, std::move(texels));
}

// The mean of channel c over a level's texels (each covers the same area of the image).
double meanOf(const TextureImage& level, int c) {
    double sum = 0.0;
    for (int y = 0; y < level.height; ++y) {
        for (int x = 0; x < level.width; ++x) {
            sum += level.texel(x, y)[c];
        }
    }
    return sum / (static_cast<double>(level.width) * level.height);
}

TEST(MipMap, APowerOfTwoCheckerboardAveragesToItsMeanAtTheTopLevel) {
    const MipMap pyramid(checkerboard(64, 64, 4));
    ASSERT_EQ(pyramid.levelCount(), 7);
    const TextureImage& top = pyramid.level(6);
    ASSERT_EQ(top.width, 1);
    ASSERT_EQ(top.height, 1);
    EXPECT_EQ(top.texel(0, 0)[0], 0.5f);  // halves of 0s and 1s: exact in float at every level
    // Level 2 is 16 x 16 with one texel per square: the checkerboard itself.
    EXPECT_EQ(pyramid.level(2).texel(0, 0)[0], 0.0f);
    EXPECT_EQ(pyramid.level(2).texel(1, 0)[0], 1.0f);
    // Level 3 averages four squares: flat gray.
    EXPECT_EQ(pyramid.level(3).texel(2, 5)[0], 0.5f);
}

TEST(MipMap, SidesHalveRoundingDownToOneAsOpenGLs) {
    const MipMap pyramid(checkerboard(57, 43, 1));
    const int expected[][2] = {{57, 43}, {28, 21}, {14, 10}, {7, 5}, {3, 2}, {1, 1}};
    ASSERT_EQ(pyramid.levelCount(), 6);
    for (int l = 0; l < 6; ++l) {
        EXPECT_EQ(pyramid.level(l).width, expected[l][0]) << "level " << l;
        EXPECT_EQ(pyramid.level(l).height, expected[l][1]) << "level " << l;
    }
    const MipMap strip(checkerboard(8, 1, 1));  // a side of 1 stays 1
    ASSERT_EQ(strip.levelCount(), 4);
    EXPECT_EQ(strip.level(1).width, 4);
    EXPECT_EQ(strip.level(1).height, 1);
}

TEST(MipMap, AnOddSideIsBoxFilteredByTheAreaEachCoarseTexelCovers) {
    // 3 -> 1: one texel covering all three.
    const MipMap three(imageOf(3, 1, 1, {1.0f, 2.0f, 6.0f}));
    EXPECT_FLOAT_EQ(three.level(1).texel(0, 0)[0], 3.0f);
    // 5 -> 2: texel 0 covers [0, 2.5), weights (2, 2, 1) / 5; texel 1 covers [2.5, 5), (1, 2, 2) / 5.
    const MipMap five(imageOf(5, 1, 1, {10.0f, 20.0f, 30.0f, 40.0f, 50.0f}));
    ASSERT_EQ(five.level(1).width, 2);
    EXPECT_FLOAT_EQ(five.level(1).texel(0, 0)[0], (2 * 10.0f + 2 * 20.0f + 30.0f) / 5.0f);
    EXPECT_FLOAT_EQ(five.level(1).texel(1, 0)[0], (30.0f + 2 * 40.0f + 2 * 50.0f) / 5.0f);
    // The same along y, per channel.
    const MipMap column(imageOf(1, 3, 2, {1.0f, 0.0f, 2.0f, 3.0f, 6.0f, 9.0f}));
    EXPECT_FLOAT_EQ(column.level(1).texel(0, 0)[0], 3.0f);
    EXPECT_FLOAT_EQ(column.level(1).texel(0, 0)[1], 4.0f);
}

TEST(MipMap, EveryLevelOfAnyImageKeepsTheImagesMean) {
    // Odd, even and mixed sides: no texel is skipped or counted twice, so each level's mean is the
    // image's (to float rounding), a checkerboard's included.
    Random random = Random::forPixel(17, 3, 5);
    const int sides[][2] = {{64, 64}, {7, 5}, {57, 43}, {3, 1}, {1, 9}, {33, 32}, {100, 3}};
    for (const auto& side : sides) {
        std::vector<float> texels;
        for (int i = 0; i < side[0] * side[1] * 3; ++i) {
            texels.push_back(random.nextFloat());
        }
        const MipMap pyramid(imageOf(side[0], side[1], 3, std::move(texels)));
        const double mean = meanOf(pyramid.level(0), 1);
        for (int l = 1; l < pyramid.levelCount(); ++l) {
            EXPECT_NEAR(meanOf(pyramid.level(l), 1), mean, 1e-5) << side[0] << " x " << side[1] << ", level " << l;
        }
    }
    const MipMap odd(checkerboard(7, 5, 1));  // 18 of 35 texels are 0
    EXPECT_NEAR(odd.level(odd.levelCount() - 1).texel(0, 0)[0], 17.0 / 35.0, 1e-6);
}

TEST(MipMap, ThePyramidTakesWhatItsTexelCountSays) {
    const MipMap pyramid(checkerboard(57, 43, 1));
    EXPECT_EQ(pyramid.pyramidBytes(), mipMapPyramidTexels(57, 43, 1) * sizeof(float));
    EXPECT_EQ(mipMapPyramidTexels(57, 43, 1), 28u * 21 + 14 * 10 + 7 * 5 + 3 * 2 + 1);
    EXPECT_EQ(mipMapPyramidTexels(1, 1, 4), 0u);
}

TEST(MipMap, ABilinearRendersMapHoldsTheImageAloneAndLooksUpAsBilinear) {
    // MipLevels::imageOnly (a load whose render reads no level above 0) builds no pyramid: one
    // level, no bytes beyond the image's, and every lookup, filtered or not, the image's bilinear one.
    const auto image = checkerboard(16, 8, 1);
    const MipMap full(image);
    const MipMap alone(image, MipLevels::imageOnly);
    EXPECT_EQ(full.levelCount(), 5);
    EXPECT_EQ(alone.levelCount(), 1);
    EXPECT_GT(full.pyramidBytes(), 0u);
    EXPECT_EQ(alone.pyramidBytes(), 0u);
    EXPECT_EQ(&alone.level(0), image.get());
    const ImageTexture texture(std::make_shared<const MipMap>(image, MipLevels::imageOnly), TextureMapping{});
    for (const float width : {0.0f, 0.5f, 4.0f}) {
        EXPECT_EQ(texture.filtered({0.3f, 0.7f}, width), texture.evaluate({0.3f, 0.7f}));
    }
}

// ---------------------------------------------------------------------------------------------
// Trilinear lookups

TEST(TrilinearLookup, TheLevelIsLog2OfTheFootprintInTexelsOfTheMappedImage) {
    const ImageTexture texture(checkerboard(64, 16, 1), TextureMapping{{2.0f, 2.0f}, {0.0f, 0.0f}, WrapMode::repeat});
    // Texel density: sqrt(64 * 2 * 16 * 2) = 64 texels per uv unit.
    EXPECT_FLOAT_EQ(texture.level(1.0f / 64.0f), 0.0f);
    EXPECT_FLOAT_EQ(texture.level(4.0f / 64.0f), 2.0f);
    EXPECT_FLOAT_EQ(texture.level(0.5f / 64.0f), -1.0f);
}

TEST(TrilinearLookup, TheLevelsTexelDensityKeptFromConstructionIsTheFormulaBitForBit) {
    // ImageTexture keeps sqrt(W |scale_u| H |scale_v|) from its construction; the level must be what
    // the formula gives per lookup, in the same double operations, for any size, mapping and width.
    for (const int width : {1, 3, 64, 255}) {
        for (const int height : {1, 16, 77}) {
            for (const glm::vec2 scale : {glm::vec2(1.0f), glm::vec2(2.0f, 0.3f), glm::vec2(-8.0f, 8.0f)}) {
                const ImageTexture texture(checkerboard(width, height, 1), TextureMapping{scale, {0.0f, 0.0f}, WrapMode::repeat});
                for (const float uvWidth : {1e-7f, 0.001f, 0.013f, 0.5f, 1.0f, 37.0f}) {
                    const double texels = static_cast<double>(uvWidth) *
                                          std::sqrt(static_cast<double>(width) * std::fabs(scale.x) *
                                                    static_cast<double>(height) * std::fabs(scale.y));
                    EXPECT_EQ(texture.level(uvWidth), static_cast<float>(std::log2(texels)));
                }
            }
        }
    }
}

TEST(TrilinearLookup, AFootprintOfATexelOrLessIsTheBilinearLookupBitForBit) {
    Random random = Random::forPixel(5, 7, 11);
    std::vector<float> texels;
    for (int i = 0; i < 32 * 32 * 4; ++i) {
        texels.push_back(random.nextFloat());
    }
    const ImageTexture texture(imageOf(32, 32, 4, std::move(texels)), TextureMapping{});
    for (int i = 0; i < 200; ++i) {
        const glm::vec2 uv(random.nextFloat() * 3.0f - 1.0f, random.nextFloat() * 3.0f - 1.0f);
        const float width = random.nextFloat() / 32.0f;  // at most one texel
        const glm::vec3 bilinear = texture.evaluate(uv);
        EXPECT_EQ(texture.filtered(uv, width), bilinear);
        EXPECT_EQ(texture.filtered(uv, 0.0f), bilinear);
        EXPECT_EQ(texture.filteredOpacity(uv, width), texture.opacity(uv));
        EXPECT_EQ(texture.filteredFeatureSize(width), texture.featureSize());
    }
    // No footprint to speak of (a cone that is not a number) is a point lookup as well.
    EXPECT_EQ(texture.filtered({0.3f, 0.6f}, std::numeric_limits<float>::quiet_NaN()), texture.evaluate({0.3f, 0.6f}));
}

TEST(TrilinearLookup, BlendsTheTwoLevelsAroundTheFootprintAndStopsAtTheMean) {
    // 8 x 8 with one-texel squares: level 0 the checkerboard, level 1 (4 x 4) and above flat 0.5.
    const ImageTexture texture(checkerboard(8, 8, 1), TextureMapping{});
    const glm::vec2 center(0.5f / 8.0f, 1.0f - 0.5f / 8.0f);  // texel (0, 0), value 0
    EXPECT_EQ(texture.evaluate(center).x, 0.0f);
    // Level 0.5: half of level 0's 0 and half of level 1's 0.5.
    EXPECT_FLOAT_EQ(texture.filtered(center, std::sqrt(2.0f) / 8.0f).x, 0.25f);
    EXPECT_FLOAT_EQ(texture.filtered(center, 2.0f / 8.0f).x, 0.5f);
    // Past the coarsest level, and at a grazing angle's infinite footprint: the image's mean.
    EXPECT_EQ(texture.filtered(center, 1e6f).x, 0.5f);
    EXPECT_EQ(texture.filtered(center, std::numeric_limits<float>::infinity()).x, 0.5f);
    // A bump map's differences span a texel of the level read: 2^1.5 texels at level 1.5.
    EXPECT_FLOAT_EQ(texture.filteredFeatureSize(std::pow(2.0f, 1.5f) / 8.0f).x, std::pow(2.0f, 1.5f) / 8.0f);
}

TEST(TrilinearLookup, IsTheBlendOfItsTwoLevelsBilinearSamplesBitForBit) {
    // The two levels are looked up together (Texture.cpp); each channel must still be
    // fine + w (coarse - fine) of the levels' own bilinear samples, w the level's fraction, for
    // every channel count, both wrap modes, a power-of-two and an odd size, and uv off the unit square.
    Random random = Random::forPixel(3, 1, 4);
    for (const int channels : {1, 2, 3, 4}) {
        for (const WrapMode wrap : {WrapMode::repeat, WrapMode::clamp}) {
            for (const int side : {32, 27}) {
                std::vector<float> texels;
                for (int i = 0; i < side * side * channels; ++i) {
                    texels.push_back(random.nextFloat());
                }
                const TextureMapping mapping{{1.5f, 1.5f}, {0.25f, -0.5f}, wrap};
                const ImageTexture texture(imageOf(side, side, channels, std::move(texels)), mapping);
                const int last = texture.pyramid().levelCount() - 1;
                for (int i = 0; i < 100; ++i) {
                    const glm::vec2 uv(random.nextFloat() * 3.0f - 1.0f, random.nextFloat() * 3.0f - 1.0f);
                    const float width = std::exp2(random.nextFloat() * static_cast<float>(last)) / (1.5f * static_cast<float>(side));
                    const float lambda = texture.level(width);
                    if (!(lambda > 0.0f && lambda < static_cast<float>(last))) {
                        continue;
                    }
                    const int fine = static_cast<int>(lambda);
                    const float weight = lambda - static_cast<float>(fine);
                    float fineValue[4];
                    float coarseValue[4];
                    float filtered[4];
                    ImageTexture(std::make_shared<TextureImage>(texture.pyramid().level(fine)), mapping).sample(uv, fineValue);
                    ImageTexture(std::make_shared<TextureImage>(texture.pyramid().level(fine + 1)), mapping)
                        .sample(uv, coarseValue);
                    texture.sampleFiltered(uv, width, filtered);
                    for (int c = 0; c < channels; ++c) {
                        const float expected = weight > 0.0f ? fineValue[c] + weight * (coarseValue[c] - fineValue[c])
                                                             : fineValue[c];
                        EXPECT_EQ(filtered[c], expected) << channels << " channels, side " << side << ", lambda " << lambda;
                    }
                }
            }
        }
    }
}

// The lookups in scalar form, one channel at a time, as main had them before texture20 packed them
// by hand (Texture.cpp): the reference the packed lookups must match bit for bit.
void scalarLevelSample(const TextureImage& image, double u, double v, WrapMode wrap, float* out) {
    const TexelSpan x = texelSpan(u * image.width, image.width, wrap);
    const TexelSpan y = texelSpan((1.0 - v) * image.height, image.height, wrap);
    const float* t00 = image.texel(x.first, y.first);
    const float* t10 = image.texel(x.second, y.first);
    const float* t01 = image.texel(x.first, y.second);
    const float* t11 = image.texel(x.second, y.second);
    for (int c = 0; c < image.channels; ++c) {
        const float top = t00[c] + x.weight * (t10[c] - t00[c]);
        const float bottom = t01[c] + x.weight * (t11[c] - t01[c]);
        out[c] = top + y.weight * (bottom - top);
    }
}

void scalarFilteredSample(const ImageTexture& texture, const glm::vec2& uv, float uvWidth, float* out) {
    const TextureMapping& mapping = texture.mapping();
    const double u = static_cast<double>(uv.x) * mapping.scale.x + mapping.offset.x;
    const double v = static_cast<double>(uv.y) * mapping.scale.y + mapping.offset.y;
    const MipMap& pyramid = texture.pyramid();
    const float lambda = uvWidth > 0.0f ? texture.level(uvWidth) : 0.0f;
    const int last = pyramid.levelCount() - 1;
    if (!(lambda > 0.0f)) {
        scalarLevelSample(pyramid.level(0), u, v, mapping.wrap, out);
        return;
    }
    if (!(lambda < static_cast<float>(last))) {
        scalarLevelSample(pyramid.level(last), u, v, mapping.wrap, out);
        return;
    }
    const int fine = static_cast<int>(lambda);
    const float weight = lambda - static_cast<float>(fine);
    scalarLevelSample(pyramid.level(fine), u, v, mapping.wrap, out);
    if (weight > 0.0f) {
        float coarse[4];
        scalarLevelSample(pyramid.level(fine + 1), u, v, mapping.wrap, coarse);
        for (int c = 0; c < pyramid.level(0).channels; ++c) {
            out[c] += weight * (coarse[c] - out[c]);
        }
    }
}

TEST(TrilinearLookup, ThePackedLookupsAreTheScalarOnesBitForBit) {
    // Texture.cpp packs each texel's channels into one SSE2 register and two spans' double
    // arithmetic into another; the bits must be the scalar form's for every channel count, both wrap
    // modes, sizes of 1, odd, even and powers of two (and levels of each), uv at the image's edges and
    // corners and far off the unit square (past texelSpan's whole-number range in one coordinate, so
    // one lane of a pair takes the general form), magnified, between two levels and past the last.
    // The texels are exactly as many as the image has, so that a load past the last one is a heap
    // overflow under ASan (make test-sanitize).
    Random random = Random::forPixel(20, 2, 5);
    const std::vector<glm::vec2> edges = {{0.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}, {1.0f, 0.0f},
                                          {0.5f, 0.0f}, {0.0f, 0.5f}, {0.999999f, 0.999999f}, {-0.0f, 1e-7f},
                                          {3e9f, 0.25f}, {0.25f, -3e9f}};
    for (const int channels : {1, 2, 3, 4}) {
        for (const WrapMode wrap : {WrapMode::repeat, WrapMode::clamp}) {
            for (const glm::ivec2 size : {glm::ivec2(1, 1), glm::ivec2(1, 5), glm::ivec2(7, 1), glm::ivec2(32, 32),
                                          glm::ivec2(27, 13), glm::ivec2(64, 8)}) {
                std::vector<float> texels(static_cast<std::size_t>(size.x * size.y * channels));
                for (float& texel : texels) {
                    texel = random.nextFloat();
                }
                for (const TextureMapping& mapping :
                     {TextureMapping{{1.0f, 1.0f}, {0.0f, 0.0f}, wrap}, TextureMapping{{-2.5f, 1.5f}, {0.25f, -0.5f}, wrap}}) {
                    const ImageTexture texture(imageOf(size.x, size.y, channels, texels), mapping);
                    const float last = static_cast<float>(texture.pyramid().levelCount() - 1);
                    const float texelWidth = 1.0f / static_cast<float>(std::max(size.x, size.y));
                    for (int i = 0; i < 300; ++i) {
                        const glm::vec2 uv = i < static_cast<int>(edges.size())
                                                 ? edges[static_cast<std::size_t>(i)]
                                                 : glm::vec2(random.nextFloat() * 4.0f - 1.5f, random.nextFloat() * 4.0f - 1.5f);
                        // Footprints from a quarter texel (magnified) to twice past the coarsest level.
                        const float width = texelWidth * std::exp2(random.nextFloat() * (last + 3.0f) - 2.0f);
                        float packed[4];
                        float scalar[4];
                        texture.sample(uv, packed);
                        scalarLevelSample(texture.image(), static_cast<double>(uv.x) * mapping.scale.x + mapping.offset.x,
                                          static_cast<double>(uv.y) * mapping.scale.y + mapping.offset.y, wrap, scalar);
                        for (int c = 0; c < channels; ++c) {
                            EXPECT_EQ(packed[c], scalar[c]) << "bilinear, " << channels << " channels, " << size.x << " x "
                                                            << size.y << ", uv " << uv.x << ", " << uv.y;
                        }
                        texture.sampleFiltered(uv, width, packed);
                        scalarFilteredSample(texture, uv, width, scalar);
                        for (int c = 0; c < channels; ++c) {
                            EXPECT_EQ(packed[c], scalar[c]) << "trilinear, " << channels << " channels, " << size.x << " x "
                                                            << size.y << ", uv " << uv.x << ", " << uv.y << ", level "
                                                            << texture.level(width);
                        }
                    }
                }
            }
        }
    }
}

TEST(TrilinearLookup, TexturesThatAreNotImagesAreNotFiltered) {
    const CheckerboardTexture checker(4.0f, glm::vec3(0.0f), glm::vec3(1.0f));
    for (const float width : {0.0f, 0.01f, 1.0f, 100.0f}) {
        EXPECT_EQ(checker.filtered({0.1f, 0.1f}, width), checker.evaluate({0.1f, 0.1f}));
        EXPECT_EQ(checker.filteredFeatureSize(width), checker.featureSize());
    }
}

}  // namespace
