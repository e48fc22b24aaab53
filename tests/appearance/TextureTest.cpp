// Textures: bilinear sampling and wrapping, color spaces, decoding through stb_image, file lookup and
// failures, the maps on every kind of surface, tangent frames, cut-outs and the texture counters.

#include "tessera/appearance/Material.hpp"
#include "tessera/appearance/Texture.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/core/Memory.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/geometry/Cone.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/TangentFrame.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/io/TextureFile.hpp"
#include "tessera/io/TextureRequests.hpp"
#include "tessera/render/RenderMemory.hpp"
#include "tessera/render/Renderer.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace tessera;
namespace fs = std::filesystem;

namespace {

const std::string dataFolder = TESSERA_SOURCE_DIR "/tests/data/textures";

std::string dataFile(const std::string& name) {
    return dataFolder + "/" + name;
}

// A folder of its own under the system's temporary folder, removed at the end of the test.
class TemporaryFolder {
public:
    TemporaryFolder() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() /
                ("tessera-texture-" + std::to_string(::getpid()) + "-" + info->name());
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TemporaryFolder() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    std::string write(const std::string& name, const std::string& text) const {
        const fs::path file = path_ / name;
        fs::create_directories(file.parent_path());
        std::ofstream(file, std::ios::binary) << text;
        return file.string();
    }
    std::string copy(const std::string& from, const std::string& name) const {
        const fs::path file = path_ / name;
        fs::create_directories(file.parent_path());
        fs::copy_file(from, file, fs::copy_options::overwrite_existing);
        return file.string();
    }
    std::string path() const { return path_.string(); }

private:
    fs::path path_;
};

// A width x height image of one channel with the given values, top row first.
std::shared_ptr<const TextureImage> grayImage(int width, int height, std::vector<float> values) {
    auto image = std::make_shared<TextureImage>();
    image->width = width;
    image->height = height;
    image->channels = 1;
    image->texels = std::move(values);
    return image;
}

float sampleAt(const ImageTexture& texture, float u, float v) {
    return texture.evaluate({u, v}).x;
}

// ---------------------------------------------------------------------------------------------
// Bilinear sampling and wrapping

TEST(TextureSampling, BilinearMatchesHandComputedValuesAtTexelCentersAndBetween) {
    // Top row 0, 1; bottom row 2, 3. Texel (x, y) has its center at ((x + 0.5) / 2, 1 - (y + 0.5) / 2).
    const ImageTexture texture(grayImage(2, 2, {0.0f, 1.0f, 2.0f, 3.0f}), TextureMapping{});
    EXPECT_EQ(sampleAt(texture, 0.25f, 0.75f), 0.0f);
    EXPECT_EQ(sampleAt(texture, 0.75f, 0.75f), 1.0f);
    EXPECT_EQ(sampleAt(texture, 0.25f, 0.25f), 2.0f);
    EXPECT_EQ(sampleAt(texture, 0.75f, 0.25f), 3.0f);
    // Halfway between all four centers: their mean.
    EXPECT_EQ(sampleAt(texture, 0.5f, 0.5f), 1.5f);
    // A quarter of the way from texel (0, 0) toward (1, 1): 0.75 * (0.75 * 0 + 0.25 * 1) + 0.25 * (0.75 * 2 + 0.25 * 3).
    EXPECT_EQ(sampleAt(texture, 0.375f, 0.625f), 0.75f);
    // At the image's left edge (u = 0), repeat blends the last column with the first equally.
    EXPECT_EQ(sampleAt(texture, 0.0f, 0.75f), 0.5f);
    // At the top edge (v = 1), repeat blends the top row with the bottom row.
    EXPECT_EQ(sampleAt(texture, 0.25f, 1.0f), 1.0f);
}

TEST(TextureSampling, ClampTakesTheEdgeTexelsOutsideTheUnitSquare) {
    const ImageTexture texture(grayImage(2, 2, {0.0f, 1.0f, 2.0f, 3.0f}), TextureMapping{{1, 1}, {0, 0}, WrapMode::clamp});
    EXPECT_EQ(sampleAt(texture, 0.0f, 0.75f), 0.0f);   // the left column only, no wrap to the right one
    EXPECT_EQ(sampleAt(texture, 1.0f, 0.75f), 1.0f);
    EXPECT_EQ(sampleAt(texture, -7.0f, 9.0f), 0.0f);   // far outside: the top-left texel
    EXPECT_EQ(sampleAt(texture, 5.0f, -3.0f), 3.0f);   // the bottom-right texel
    EXPECT_EQ(sampleAt(texture, 0.5f, 0.75f), 0.5f);   // inside, bilinear as before
}

TEST(TextureSampling, RepeatWrapsUEqualOneNegativeAndVeryLargeUToTheSameTexels) {
    const ImageTexture texture(grayImage(4, 1, {0.0f, 1.0f, 2.0f, 3.0f}), TextureMapping{});
    for (const float v : {0.5f, 0.1f}) {
        EXPECT_EQ(sampleAt(texture, 1.0f, v), sampleAt(texture, 0.0f, v));
        EXPECT_EQ(sampleAt(texture, 1.0f, v), 1.5f);  // between texel 3 and texel 0
        EXPECT_EQ(sampleAt(texture, -0.125f, v), sampleAt(texture, 0.875f, v));
        EXPECT_EQ(sampleAt(texture, -0.125f, v), 3.0f);
        EXPECT_EQ(sampleAt(texture, -3.875f, v), 0.0f);
        EXPECT_EQ(sampleAt(texture, 2.625f, v), 2.0f);
        // 1e6 + 0.375 and -1e6 + 0.625 are exact floats; their fractions pick texels 1 and 2.
        EXPECT_EQ(sampleAt(texture, 1e6f + 0.375f, v), 1.0f);
        EXPECT_EQ(sampleAt(texture, -1e6f + 0.625f, v), 2.0f);
        EXPECT_EQ(sampleAt(texture, 1e6f, v), 1.5f);
    }
    // Every value stays within the texels' range, however far u goes.
    for (float u = -1e7f; u < 1e7f; u += 123457.3f) {
        const float value = sampleAt(texture, u, 0.5f);
        EXPECT_GE(value, 0.0f);
        EXPECT_LE(value, 3.0f);
    }
}

TEST(TextureSampling, ScaleAndOffsetMoveTheLookup) {
    // uv * (2, 1) + (0.25, 0): u = 0 looks up 0.25, the center of texel 0 of a 2-wide image.
    const ImageTexture texture(grayImage(2, 1, {5.0f, 7.0f}), TextureMapping{{2, 1}, {0.25f, 0}, WrapMode::repeat});
    EXPECT_EQ(sampleAt(texture, 0.0f, 0.5f), 5.0f);
    EXPECT_EQ(sampleAt(texture, 0.25f, 0.5f), 7.0f);   // 0.75: texel 1
    EXPECT_EQ(sampleAt(texture, 0.5f, 0.5f), 5.0f);    // 1.25: texel 0 again
    EXPECT_FLOAT_EQ(texture.featureSize().x, 0.25f);   // one texel is a quarter of u at scale 2
}

TEST(TextureSampling, OpacityReadsAlphaWhereThereIsOneAndTheFirstChannelOtherwise) {
    const auto rgba = decodeTextureFile(dataFile("rgba2x1.png"), ColorSpace::srgb);
    const ImageTexture withAlpha(rgba, TextureMapping{{1, 1}, {0, 0}, WrapMode::clamp});
    EXPECT_EQ(withAlpha.opacity({0.25f, 0.5f}), 1.0f);
    EXPECT_FLOAT_EQ(withAlpha.opacity({0.75f, 0.5f}), 128.0f / 255.0f);  // alpha is never sRGB-decoded
    EXPECT_EQ(withAlpha.evaluate({0.25f, 0.5f}), glm::vec3(1.0f, 0.0f, 0.0f));
    const ImageTexture gray(grayImage(1, 1, {0.25f}), TextureMapping{});
    EXPECT_EQ(gray.opacity({0.5f, 0.5f}), 0.25f);
}

TEST(TextureProcedural, StripesAlternateWithTheirFractionAndWorkForNegativeUv) {
    const glm::vec3 even(1.0f), odd(0.0f);
    const StripesTexture stripes(2.0f, 0.25f, StripesTexture::Axis::u, even, odd);
    EXPECT_EQ(stripes.evaluate({0.05f, 9.0f}), even);   // 2u = 0.1: in the first quarter of a pair
    EXPECT_EQ(stripes.evaluate({0.2f, 9.0f}), odd);     // 2u = 0.4
    EXPECT_EQ(stripes.evaluate({-0.45f, 0.0f}), even);  // 2u = -0.9: fraction 0.1
    EXPECT_EQ(stripes.evaluate({-0.05f, 0.0f}), odd);   // fraction 0.9
    const StripesTexture across(1.0f, 0.5f, StripesTexture::Axis::v, even, odd);
    EXPECT_EQ(across.evaluate({0.7f, 0.25f}), even);
    EXPECT_EQ(across.evaluate({0.2f, 0.75f}), odd);
}

TEST(TextureProcedural, CheckerboardSquaresAlternateForNegativeAndLargeUvAsFmodOfTheirIndexSays) {
    const glm::vec3 even(1.0f), odd(0.0f);
    const CheckerboardTexture board(1.0f, even, odd);
    EXPECT_EQ(board.evaluate({0.5f, 0.5f}), even);    // index 0
    EXPECT_EQ(board.evaluate({1.5f, 0.5f}), odd);     // 1
    EXPECT_EQ(board.evaluate({-0.5f, 0.5f}), odd);    // -1
    EXPECT_EQ(board.evaluate({-0.5f, -0.5f}), even);  // -2
    EXPECT_EQ(board.evaluate({-2.5f, 0.0f}), odd);    // -3
    // Past 2^23 every float is a whole number: the index is their sum, 2^24 + 1 (odd, above what a
    // float holds exactly) and 2^24 + 2.
    EXPECT_EQ(board.evaluate({8388608.0f, 8388609.0f}), odd);
    EXPECT_EQ(board.evaluate({8388608.0f, 8388610.0f}), even);
    const float infinity = std::numeric_limits<float>::infinity();
    EXPECT_EQ(board.evaluate({infinity, 0.5f}), odd);  // fmod(inf, 2) is NaN, not 0
    EXPECT_EQ(board.evaluate({std::nanf(""), 0.5f}), odd);
    // Against fmod over a grid of scales and uv on both sides of 0.
    const CheckerboardTexture scaled(3.7f, even, odd);
    for (int i = -40; i <= 40; ++i) {
        for (int j = -40; j <= 40; ++j) {
            const glm::vec2 uv(static_cast<float>(i) * 0.173f, static_cast<float>(j) * 0.291f);
            const double index = std::floor(3.7f * static_cast<double>(uv.x)) + std::floor(3.7f * static_cast<double>(uv.y));
            EXPECT_EQ(scaled.evaluate(uv), std::fmod(index, 2.0) == 0.0 ? even : odd) << uv.x << " " << uv.y;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Color spaces and decoding

TEST(TextureColor, SrgbAndLinearRoundTrip) {
    for (int code = 0; code < 256; ++code) {
        const float encoded = static_cast<float>(code) / 255.0f;
        EXPECT_EQ(static_cast<int>(std::lround(linearToSrgb(srgbToLinear(encoded)) * 255.0f)), code) << code;
    }
    for (float x = 0.0f; x <= 1.0f; x += 1.0f / 1024.0f) {
        EXPECT_NEAR(srgbToLinear(linearToSrgb(x)), x, 2e-6f + 1e-5f * x) << x;
    }
    // The standard's fixed points and its linear segment.
    EXPECT_EQ(srgbToLinear(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(srgbToLinear(1.0f), 1.0f);
    EXPECT_FLOAT_EQ(srgbToLinear(0.04045f), 0.04045f / 12.92f);
    EXPECT_NEAR(srgbToLinear(0.5f), 0.214041f, 1e-6f);
}

TEST(TextureDecode, ColorMapsAreDecodedFromSrgbAndDataMapsStayLinear) {
    const auto linear = decodeTextureFile(dataFile("gray2x2.png"), ColorSpace::linear);
    ASSERT_EQ(linear->width, 2);
    ASSERT_EQ(linear->height, 2);
    ASSERT_EQ(linear->channels, 1);
    EXPECT_EQ(linear->texel(0, 0)[0], 0.0f);
    EXPECT_EQ(linear->texel(1, 0)[0], 1.0f);
    EXPECT_EQ(linear->texel(0, 1)[0], 128.0f / 255.0f);
    EXPECT_EQ(linear->texel(1, 1)[0], 64.0f / 255.0f);
    const auto srgb = decodeTextureFile(dataFile("gray2x2.png"), ColorSpace::srgb);
    EXPECT_EQ(srgb->texel(0, 1)[0], srgbToLinear(128.0f / 255.0f));
    EXPECT_EQ(srgb->texel(1, 1)[0], srgbToLinear(64.0f / 255.0f));
    EXPECT_EQ(srgb->texel(1, 0)[0], srgbToLinear(1.0f));
    // 16-bit files keep their precision: 32768 / 65535.
    const auto deep = decodeTextureFile(dataFile("gray16.png"), ColorSpace::linear);
    EXPECT_FLOAT_EQ(deep->texel(0, 0)[0], 32768.0f / 65535.0f);
    EXPECT_EQ(linear->memoryBytes(), 4 * sizeof(float));
}

TEST(TextureDecode, SixteenBitBitfieldBmpDecodes) {
    // 5-6-5 bitfields (BI_BITFIELDS): red, green / blue, white; stb_image widens each field to 8 bits.
    const auto image = decodeTextureFile(dataFile("rgb565.bmp"), ColorSpace::linear);
    ASSERT_EQ(image->width, 2);
    ASSERT_EQ(image->height, 2);
    ASSERT_EQ(image->channels, 3);
    const auto rgb = [&](int x, int y) {
        const float* t = image->texel(x, y);
        return glm::vec3(t[0], t[1], t[2]);
    };
    EXPECT_EQ(rgb(0, 0), glm::vec3(1, 0, 0));
    EXPECT_EQ(rgb(1, 0), glm::vec3(0, 1, 0));
    EXPECT_EQ(rgb(0, 1), glm::vec3(0, 0, 1));
    EXPECT_EQ(rgb(1, 1), glm::vec3(1, 1, 1));
}

TEST(TextureDecode, HdrFilesStayLinearAndTgaFilesDecode) {
    for (const ColorSpace space : {ColorSpace::srgb, ColorSpace::linear}) {
        const auto hdr = decodeTextureFile(dataFile("flat_normal.hdr"), space);
        ASSERT_EQ(hdr->channels, 3);
        for (int x = 0; x < 2; ++x) {
            EXPECT_EQ(hdr->texel(x, 0)[0], 0.5f);
            EXPECT_EQ(hdr->texel(x, 0)[1], 0.5f);
            EXPECT_EQ(hdr->texel(x, 0)[2], 1.0f);
        }
    }
    const auto tga = decodeTextureFile(dataFile("rgb2x1.tga"), ColorSpace::linear);
    ASSERT_EQ(tga->width, 2);
    ASSERT_EQ(tga->channels, 3);
    EXPECT_EQ(tga->texel(0, 0)[0], 10.0f / 255.0f);
    EXPECT_EQ(tga->texel(0, 0)[2], 30.0f / 255.0f);
    EXPECT_EQ(tga->texel(1, 0)[0], 200.0f / 255.0f);
}

// Calls decodeTextureFile and returns its error (code 3 expected), or "" when it succeeded.
std::string decodeError(const std::string& path) {
    try {
        decodeTextureFile(path, ColorSpace::srgb);
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        return error.what();
    }
    return "";
}

TEST(TextureDecode, MissingTruncatedAndCorruptFilesAreInputErrorsNamingTheFile) {
    for (const char* name : {"truncated.png", "random_bytes.png", "empty.png", "bad_header16.bmp",
                             "bad_compression16.bmp", "no_such_file.png"}) {
        const std::string message = decodeError(dataFile(name));
        EXPECT_NE(message.find(dataFile(name)), std::string::npos) << name << ": " << message;
    }
    EXPECT_NE(decodeError(dataFile("no_such_file.png")).find("no such file"), std::string::npos);
    EXPECT_NE(decodeError(dataFile("truncated.png")).find("cannot be decoded"), std::string::npos);
    EXPECT_NE(decodeError(dataFile("empty.png")).find("empty"), std::string::npos);
    EXPECT_NE(decodeError(dataFolder).find("folder"), std::string::npos);
}

TEST(TextureFiles, LetterCaseIsIgnoredOnlyWhereNoExactNameExists) {
    TemporaryFolder folder;
    folder.copy(dataFile("gray2x2.png"), "Maps/Brick_Albedo.PNG");
    TextureMatch match = TextureMatch::byFileName;
    EXPECT_EQ(findTextureFile(folder.path(), "Maps/Brick_Albedo.PNG", match), folder.path() + "/Maps/Brick_Albedo.PNG");
    EXPECT_EQ(match, TextureMatch::exact);
    EXPECT_EQ(findTextureFile(folder.path(), "maps\\brick_albedo.png", match),
              folder.path() + "/Maps/Brick_Albedo.PNG");
    EXPECT_EQ(match, TextureMatch::ignoringCase);
    EXPECT_EQ(findTextureFile(folder.path(), "maps/brick_albedo.jpg", match), "");
}

TEST(TextureFiles, AbsolutePathsOfAnotherMachineAreFoundByTheirFileNameBesideTheFile) {
    TemporaryFolder folder;
    folder.copy(dataFile("gray2x2.png"), "brick.png");
    TextureMatch match = TextureMatch::exact;
    for (const char* written : {"C:\\Users\\artist\\Textures\\brick.png", "d:/assets/BRICK.PNG",
                                "/home/artist/scenes/brick.png"}) {
        EXPECT_EQ(findTextureFile(folder.path(), written, match), folder.path() + "/brick.png") << written;
        EXPECT_EQ(match, TextureMatch::byFileName) << written;
    }
    // A path that exists is used as it is, and a file name that is nowhere is not found.
    EXPECT_EQ(findTextureFile("", folder.path() + "/brick.png", match), folder.path() + "/brick.png");
    EXPECT_EQ(match, TextureMatch::exact);
    EXPECT_EQ(findTextureFile(folder.path(), "C:\\Users\\artist\\wood.png", match), "");
    // Relative names keep their folders: only absolute ones fall back to the file name.
    EXPECT_EQ(findTextureFile(folder.path(), "textures/brick.png", match), "");

    const auto warning = textureMatchWarning("scene.mtl: material 'm', map_Kd", "C:\\t\\brick.png",
                                             folder.path() + "/brick.png", TextureMatch::byFileName);
    ASSERT_TRUE(warning.has_value());
    EXPECT_EQ(warning->text, "scene.mtl: material 'm', map_Kd: texture 'C:\\t\\brick.png' is an absolute path not "
                             "on this machine; using '" + folder.path() + "/brick.png', found by its file name beside "
                             "the file that names it");
    EXPECT_FALSE(textureMatchWarning("x", "a.png", "a.png", TextureMatch::exact).has_value());
}

TEST(TextureFiles, TheCacheDecodesEachFileOnceAndKeepsItsError) {
    TextureCache cache;
    const auto a = cache.load(dataFile("gray2x2.png"), ColorSpace::srgb);
    const auto b = cache.load(dataFile("gray2x2.png"), ColorSpace::srgb);
    EXPECT_EQ(a.get(), b.get());
    const auto c = cache.load(dataFile("gray2x2.png"), ColorSpace::linear);  // a second decoding
    EXPECT_NE(a.get(), c.get());
    EXPECT_EQ(cache.loadedCount(), 2u);
    // Each 2 x 2 gray image and the 1 x 1 level of its mip-map.
    EXPECT_EQ(cache.memoryBytes(), 2 * (4 + 1) * sizeof(float));
    EXPECT_THROW(cache.load(dataFile("truncated.png"), ColorSpace::srgb), Error);
    EXPECT_THROW(cache.load(dataFile("truncated.png"), ColorSpace::srgb), Error);
    EXPECT_EQ(cache.loadedCount(), 2u);
}

// ---------------------------------------------------------------------------------------------
// Roughness

TEST(TextureRoughness, ExponentIsFiniteAtZeroAndOneAndFallsWithRoughness) {
    EXPECT_EQ(blinnPhongExponent(0.0f), maxShininess);
    EXPECT_EQ(blinnPhongExponent(1.0f), 0.0f);
    EXPECT_FLOAT_EQ(blinnPhongExponent(0.5f), 2.0f / 0.0625f - 2.0f);
    EXPECT_EQ(blinnPhongExponent(-1.0f), maxShininess);
    EXPECT_EQ(blinnPhongExponent(2.0f), 0.0f);
    EXPECT_EQ(blinnPhongExponent(std::numeric_limits<float>::quiet_NaN()), maxShininess);
    float previous = std::numeric_limits<float>::infinity();
    for (float r = 0.0f; r <= 1.0f; r += 1.0f / 4096.0f) {
        const float exponent = blinnPhongExponent(r);
        EXPECT_TRUE(std::isfinite(exponent)) << r;
        EXPECT_LE(exponent, previous) << r;
        EXPECT_GE(exponent, 0.0f);
        previous = exponent;
    }
}

// ---------------------------------------------------------------------------------------------
// Tangent frames

::testing::AssertionResult isOrthonormal(const TangentFrame& f) {
    const float tolerance = 1e-5f;
    const glm::vec3 axes[3] = {f.tangent, f.bitangent, f.normal};
    for (const glm::vec3& a : axes) {
        if (!(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z))) {
            return ::testing::AssertionFailure() << "non-finite axis";
        }
        if (!(std::fabs(glm::length(a) - 1.0f) < tolerance)) {
            return ::testing::AssertionFailure() << "axis of length " << glm::length(a);
        }
    }
    for (int i = 0; i < 3; ++i) {
        for (int j = i + 1; j < 3; ++j) {
            if (!(std::fabs(glm::dot(axes[i], axes[j])) < tolerance)) {
                return ::testing::AssertionFailure() << "axes " << i << ", " << j << " have dot " << glm::dot(axes[i], axes[j]);
            }
        }
    }
    if (!(f.unitsPerU > 0.0f && f.unitsPerV > 0.0f && std::isfinite(f.unitsPerU) && std::isfinite(f.unitsPerV))) {
        return ::testing::AssertionFailure() << "units per uv " << f.unitsPerU << ", " << f.unitsPerV;
    }
    return ::testing::AssertionSuccess();
}

glm::vec3 randomDirection(Random& random) {
    for (;;) {
        const glm::vec3 d(2.0f * random.nextFloat() - 1.0f, 2.0f * random.nextFloat() - 1.0f,
                          2.0f * random.nextFloat() - 1.0f);
        const float length2 = glm::dot(d, d);
        if (length2 > 1e-4f && length2 <= 1.0f) {
            return d / std::sqrt(length2);
        }
    }
}

// Shoots random rays at `object` from around it (and the given extra rays) and checks the frame at
// every hit. Returns the number of hits.
int checkFramesOf(const Object& object, float reach, std::uint64_t seed, const std::vector<Ray>& extra = {}) {
    Random random = Random::forPixel(seed, 0, 0);
    std::vector<Ray> rays = extra;
    for (int i = 0; i < 4000; ++i) {
        const glm::vec3 origin = reach * 3.0f * randomDirection(random);
        const glm::vec3 target = reach * 0.5f * randomDirection(random) * random.nextFloat();
        rays.push_back({origin, glm::normalize(target - origin)});
    }
    int hits = 0;
    for (const Ray& ray : rays) {
        SurfaceHit hit;
        if (!object.intersect(ray, std::numeric_limits<float>::infinity(), hit)) {
            continue;
        }
        ++hits;
        const glm::vec3 outward = hit.frontFace ? hit.shadingNormal : -hit.shadingNormal;
        const TangentFrame frame = tangentFrame(outward, hit.dpdu, hit.dpdv);
        EXPECT_TRUE(isOrthonormal(frame)) << object.typeName() << " at " << hit.point.x << ", " << hit.point.y << ", "
                                          << hit.point.z;
        EXPECT_EQ(frame.normal, outward);
        // Where dp/du is a direction off the normal, the tangent follows it.
        const glm::vec3 across = hit.dpdu - glm::dot(hit.dpdu, outward) * outward;
        if (glm::length(across) > 1e-3f * glm::length(hit.dpdu)) {
            EXPECT_GT(glm::dot(frame.tangent, hit.dpdu), 0.0f);
        }
        if (glm::dot(hit.dpdv, hit.dpdv) > 0.0f && glm::length(across) > 1e-3f * glm::length(hit.dpdu)) {
            EXPECT_GE(glm::dot(frame.bitangent, hit.dpdv), 0.0f);
        }
    }
    return hits;
}

TEST(TextureTangentFrame, OrthonormalEverywhereOnSpheresIncludingThePoles) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.5f);
    const std::vector<Ray> poles = {{{0, 5, 0}, {0, -1, 0}}, {{0, -5, 0}, {0, 1, 0}}, {{0, 0.2f, 0}, {0, 1, 0}}};
    EXPECT_GT(checkFramesOf(sphere, 1.5f, 1, poles), 1000);
    // At the north pole dp/du vanishes, and the frame is still whole.
    SurfaceHit hit;
    ASSERT_TRUE(sphere.intersect({{0, 5, 0}, {0, -1, 0}}, std::numeric_limits<float>::infinity(), hit));
    EXPECT_EQ(hit.dpdu, glm::vec3(0.0f));
    EXPECT_TRUE(isOrthonormal(tangentFrame(hit.shadingNormal, hit.dpdu, hit.dpdv)));
    // On the equator facing +z, dp/du = 2 pi r along +x and dp/dv = pi r along +y.
    ASSERT_TRUE(sphere.intersect({{0, 0, 5}, {0, 0, -1}}, std::numeric_limits<float>::infinity(), hit));
    EXPECT_NEAR(hit.dpdu.x, 2.0f * glm::pi<float>() * 1.5f, 1e-4f);
    EXPECT_NEAR(hit.dpdv.y, glm::pi<float>() * 1.5f, 1e-4f);
}

TEST(TextureTangentFrame, OrthonormalEverywhereOnConesIncludingTheApexAndTheCap) {
    const Cone cone({0.0f, -0.5f, 0.0f}, {0.3f, 1.0f, -0.2f}, 0.8f, 1.2f);
    const glm::vec3 axis = glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f));
    const glm::vec3 apex = glm::vec3(0.0f, -0.5f, 0.0f) + 1.2f * axis;
    const std::vector<Ray> special = {{apex + 3.0f * axis, -axis}, {glm::vec3(0.0f, -0.5f, 0.0f) - 3.0f * axis, axis}};
    EXPECT_GT(checkFramesOf(cone, 1.2f, 2, special), 1000);
}

TEST(TextureTangentFrame, OrthonormalEverywhereOnPlanesAndTransformedObjects) {
    const Plane plane({0.0f, 0.2f, 0.0f}, {0.2f, 1.0f, 0.4f});
    EXPECT_GT(checkFramesOf(plane, 1.0f, 3), 1000);
    Sphere squashed({0.0f, 0.0f, 0.0f}, 1.0f);
    squashed.setTransform(Transform::fromComponents({0.5f, 0, 0}, {20, 40, 10}, {2.0f, 0.3f, 1.0f}));
    EXPECT_GT(checkFramesOf(squashed, 2.0f, 4), 500);
}

TEST(TextureTangentFrame, OrthonormalOnRandomMeshesWithGoodDegenerateAndMissingUvs) {
    Random random = Random::forPixel(7, 0, 0);
    for (int variant = 0; variant < 4; ++variant) {
        std::vector<Triangle> triangles;
        for (int i = 0; i < 200; ++i) {
            Triangle t;
            for (int c = 0; c < 3; ++c) {
                t.p[c] = randomDirection(random) * (0.2f + random.nextFloat());
                t.n[c] = glm::vec3(0.0f);
                switch (variant) {
                    case 0: t.uv[c] = {random.nextFloat() * 4.0f - 2.0f, random.nextFloat()}; break;  // random
                    case 1: t.uv[c] = glm::vec2(0.3f); break;                                           // one point
                    case 2: t.uv[c] = {0.1f * static_cast<float>(c), 0.2f * static_cast<float>(c)}; break;  // a line
                    default: t.uv[c] = {-static_cast<float>(c == 1), static_cast<float>(c == 2)}; break;     // mirrored
                }
            }
            triangles.push_back(t);
        }
        const TriangleSoup soup(triangles, TreeSettings{});
        EXPECT_GT(checkFramesOf(soup, 1.0f, 10 + static_cast<std::uint64_t>(variant)), 500) << variant;
    }
    // A mesh without any uvs: dp/du and dp/dv are zero, and the frame falls back to one around the normal.
    Mesh bare = makeCube(glm::vec3(0.0f), glm::vec3(1.0f), 0);
    bare.uvs.clear();
    const TriangleSoup cube(std::move(bare), TreeSettings{});
    EXPECT_GT(checkFramesOf(cube, 0.8f, 20), 500);
    // A generated grid 2 units wide: u runs along +x at 2 units per unit of u.
    const TriangleSoup grid(makeGrid(glm::vec3(0.0f), 2.0f, 2.0f, 2, 2, 0), TreeSettings{});
    SurfaceHit hit;
    ASSERT_TRUE(grid.intersect({{0.3f, 3.0f, 0.2f}, {0, -1, 0}}, std::numeric_limits<float>::infinity(), hit));
    EXPECT_NEAR(glm::length(hit.dpdu), 2.0f, 1e-5f);
    EXPECT_NEAR(std::fabs(hit.dpdu.x), 2.0f, 1e-5f);
}

// ---------------------------------------------------------------------------------------------
// Maps in renders

// Every kind of surface under one material "m" (spheres, a plane, a cone and a grid mesh), lit.
std::string surfacesScene(const std::string& material, const std::string& extraObjects = "") {
    return R"({
      "camera": {"eye": [0, 2.5, 6], "look_at": [0, 0.5, 0], "fov": 45},
      "image": {"width": 64, "height": 48, "spp": 1},
      "render": {"ambient": 0.1, "max_depth": 2},
      "materials": {"m": )" + material + R"(, "mirror": {"reflectivity": 0.5, "specular": 1}},
      "lights": [{"position": [3, 5, 4], "intensity": 40}],
      "objects": [
        {"type": "sphere", "center": [-1.5, 0.7, 0], "radius": 0.7, "material": "m"},
        {"type": "sphere", "center": [0, 0.5, 1.2], "radius": 0.4, "material": "mirror"},
        {"type": "cone", "center": [0, 0, 0], "radius": 0.6, "height": 1.4, "material": "m"},
        {"type": "grid", "center": [1.6, 0.6, 0], "size": 1.2, "cells": 3, "material": "m",
         "transform": {"rotate": [70, -20, 0]}},
        {"type": "plane", "material": "m"})" + extraObjects + R"(
      ]
    })";
}

RenderResult renderText(const std::string& text, const std::string& base = "") {
    const SceneDescription d = loadSceneText(text, "test.json", base);
    return Renderer(d.scene, d.camera, d.render).render();
}

TEST(TextureMaps, AFlatNormalMapLeavesTheImageBitIdentical) {
    const std::string plain = R"({"specular": 0.5, "shininess": 40})";
    const std::string flat =
        R"({"specular": 0.5, "shininess": 40, "normal": {"type": "constant", "color": [0.5, 0.5, 1]}})";
    const std::string tilted =
        R"({"specular": 0.5, "shininess": 40, "normal": {"type": "constant", "color": [0.7, 0.5, 0.9]}})";
    const RenderResult reference = renderText(surfacesScene(plain));
    const RenderResult withFlat = renderText(surfacesScene(flat));
    EXPECT_EQ(countDifferentPixels(reference.image, withFlat.image), 0u);
    EXPECT_GT(withFlat.rays.textureLookups, 0u);  // the map was read, and changed nothing
    EXPECT_GT(countDifferentPixels(reference.image, renderText(surfacesScene(tilted)).image), 100u);
    // DirectX's convention flips green: a map tilted along y gives another image.
    const std::string greenUp =
        R"({"specular": 0.5, "shininess": 40, "normal": {"type": "constant", "color": [0.5, 0.8, 0.8]}})";
    const std::string greenUpDirectX =
        R"({"specular": 0.5, "shininess": 40, "normal_convention": "directx", "normal": {"type": "constant", "color": [0.5, 0.8, 0.8]}})";
    const std::string greenDownDirectX =
        R"({"specular": 0.5, "shininess": 40, "normal_convention": "directx", "normal": {"type": "constant", "color": [0.5, 0.2, 0.8]}})";
    EXPECT_GT(countDifferentPixels(renderText(surfacesScene(greenUp)).image,
                                   renderText(surfacesScene(greenUpDirectX)).image), 100u);
    // 0.2 is not exactly 1 - 0.8 in float, so the two can differ by rounding; they agree closely.
    const Image up = renderText(surfacesScene(greenUp)).image;
    const Image down = renderText(surfacesScene(greenDownDirectX)).image;
    for (int y = 0; y < up.height(); ++y) {
        for (int x = 0; x < up.width(); ++x) {
            EXPECT_NEAR(up.at(x, y).x, down.at(x, y).x, 1e-4f) << x << ", " << y;
        }
    }
}

TEST(TextureMaps, AFlatNormalMapImageLeavesTheImageBitIdentical) {
    // An HDR file holds (0.5, 0.5, 1) exactly (8-bit files cannot: 128 / 255 is not 1/2).
    const std::string plain = R"({"specular": 0.5, "shininess": 40})";
    const std::string flat = R"({"specular": 0.5, "shininess": 40, "normal": {"type": "image", "file": ")" +
                             dataFile("flat_normal.hdr") + R"(", "scale": [3, 7], "offset": [0.1, -2]}})";
    const RenderResult reference = renderText(surfacesScene(plain));
    const RenderResult withFlat = renderText(surfacesScene(flat));
    EXPECT_EQ(countDifferentPixels(reference.image, withFlat.image), 0u);
    EXPECT_GT(withFlat.rays.textureLookups, 0u);
}

TEST(TextureMaps, AFlatBumpMapLeavesTheImageAndASlopedOneChangesIt) {
    const std::string plain = R"({"specular": 0.5, "shininess": 40})";
    const std::string flat = R"({"specular": 0.5, "shininess": 40, "bump": {"type": "constant", "color": 0.3}})";
    const std::string ridged =
        R"({"specular": 0.5, "shininess": 40, "bump_scale": 0.05, "bump": {"type": "stripes", "scale": 8}})";
    const Image reference = renderText(surfacesScene(plain)).image;
    EXPECT_EQ(countDifferentPixels(reference, renderText(surfacesScene(flat)).image), 0u);
    EXPECT_GT(countDifferentPixels(reference, renderText(surfacesScene(ridged)).image), 50u);
}

TEST(TextureMaps, EveryMapKindChangesTheImageAndCanBeTurnedOff) {
    const std::string plain = R"({"specular": 0.5, "shininess": 40})";
    const Image reference = renderText(surfacesScene(plain)).image;
    const char* const maps[] = {
        R"("ao": {"type": "constant", "color": 0.2})",
        R"("specular_map": {"type": "constant", "color": [1, 0.2, 0.1]})",
        R"("roughness": {"type": "stripes", "scale": 3})",
        R"("shininess_map": {"type": "constant", "color": 0.1})",
        R"("texture": {"type": "checkerboard", "scale": 4})",
    };
    for (const char* map : maps) {
        const std::string material = R"({"specular": 0.5, "shininess": 40, )" + std::string(map) + "}";
        const SceneDescription d = loadSceneText(surfacesScene(material), "test.json", "");
        const RenderResult on = Renderer(d.scene, d.camera, d.render).render();
        EXPECT_GT(countDifferentPixels(reference, on.image), 50u) << map;
        // With every texture effect off, the constants alone are left.
        EffectRequests off;
        applyEffectList("-texture,-ambient_occlusion_map,-specular_map,-roughness_map", "--effects", off);
        const RenderResult without = Renderer(d.scene, d.camera, d.render, analyzeEffects(d.scene, d.render, off)).render();
        EXPECT_EQ(countDifferentPixels(reference, without.image), 0u) << map;
        EXPECT_EQ(without.rays.textureLookups, 0u) << map;
    }
}

TEST(TextureMaps, ACutOutLetsCameraAndShadowRaysThrough) {
    // A quad between the light and the floor, and in view; fully cut out it must vanish completely.
    const std::string scene = R"({
      "camera": {"eye": [0, 3, 4], "look_at": [0, 0, 0], "fov": 50},
      "image": {"width": 48, "height": 36},
      "materials": {"floor": {}, "card": {"diffuse": [0.9, 0.1, 0.1] OPACITY}},
      "lights": [{"position": [0.2, 4, 0.1], "intensity": 30}],
      "objects": [{"type": "plane", "material": "floor"} CARD]
    })";
    const auto with = [&](const std::string& opacity, bool card) {
        std::string text = scene;
        text.replace(text.find("OPACITY"), 7, opacity);
        text.replace(text.find("CARD"), 4,
                     card ? R"(, {"type": "grid", "center": [0, 1, 0], "size": 1.5, "material": "card"})" : "");
        return renderText(text);
    };
    const RenderResult empty = with("", false);
    const RenderResult cut = with(R"(, "opacity": {"type": "constant", "color": 0})", true);
    const RenderResult solid = with(R"(, "opacity": {"type": "constant", "color": 1})", true);
    // The same image, to rounding: rays that went through start again just beyond the card, so their
    // floor hits are computed from another origin.
    for (int y = 0; y < empty.image.height(); ++y) {
        for (int x = 0; x < empty.image.width(); ++x) {
            for (int c = 0; c < 3; ++c) {
                EXPECT_NEAR(empty.image.at(x, y)[c], cut.image.at(x, y)[c], 1e-4f) << x << ", " << y;
            }
        }
    }
    EXPECT_GT(cut.rays.cutout, 0u);
    EXPECT_GT(countDifferentPixels(empty.image, solid.image), 100u);
    EXPECT_EQ(solid.rays.cutout, 0u);
    // Half cut (stripes): the shadow on the floor is striped, neither empty nor solid.
    const RenderResult striped = with(R"(, "opacity": {"type": "stripes", "scale": 4})", true);
    EXPECT_GT(countDifferentPixels(empty.image, striped.image), 0u);
    EXPECT_GT(countDifferentPixels(solid.image, striped.image), 0u);
}

TEST(TextureMaps, ASceneWithoutTexturesDoesNoTextureLookups) {
    const SceneDescription cornell = loadSceneFile(TESSERA_SOURCE_DIR "/scenes/cornell.json");
    RenderSettings small = cornell.render;
    small.width = 32;
    small.height = 32;
    small.spp = 1;
    const RenderResult result = Renderer(cornell.scene, cornell.camera, small).render();
    EXPECT_EQ(result.rays.textureLookups, 0u);
    EXPECT_EQ(result.rays.cutout, 0u);
    EXPECT_EQ(cornell.textures.loaded, 0u);
    const RenderResult textured = renderText(surfacesScene(R"({"texture": {"type": "checkerboard"}})"));
    EXPECT_GT(textured.rays.textureLookups, 0u);
}

// ---------------------------------------------------------------------------------------------
// Image maps from the scene file and from MTL files

TEST(TextureSceneFile, ImageMapsAreFoundRelativeToTheSceneSharedAndLoadedOnlyWhenUsed) {
    TemporaryFolder folder;
    folder.copy(dataFile("gray2x2.png"), "maps/gray.png");
    folder.copy(dataFile("rgb565.bmp"), "maps/unused.bmp");
    const std::string text = R"({
      "camera": {"eye": [0, 2, 4], "look_at": [0, 0, 0]},
      "image": {"width": 16, "height": 12},
      "materials": {
        "a": {"texture": {"type": "image", "file": "maps/gray.png", "wrap": "clamp", "scale": [2, 3], "offset": 0.5}},
        "b": {"texture": {"type": "image", "file": "maps/gray.png"}, "roughness": {"type": "image", "file": "maps/gray.png"}},
        "unused": {"texture": {"type": "image", "file": "maps/unused.bmp"}}
      },
      "objects": [{"type": "sphere", "material": "a"}, {"type": "plane", "material": "b"}]
    })";
    const std::string scenePath = folder.write("scene.json", text);
    const SceneDescription d = loadSceneFile(scenePath);
    // One file as a color map and as a data map: two decodings; the unused material's file: none.
    EXPECT_EQ(d.textures.loaded, 2u);
    EXPECT_EQ(d.textures.memoryBytes, 2 * (4 + 1) * sizeof(float));  // each with its 1 x 1 mip-map level
    const auto image = [&](const char* material) {
        const auto* texture = dynamic_cast<const ImageTexture*>(d.scene.material(d.scene.findMaterial(material)).texture.get());
        EXPECT_NE(texture, nullptr) << material;
        return texture;
    };
    EXPECT_EQ(&image("a")->image(), &image("b")->image());
    EXPECT_EQ(image("a")->mapping().wrap, WrapMode::clamp);
    EXPECT_EQ(image("a")->mapping().scale, glm::vec2(2, 3));
    EXPECT_EQ(image("a")->mapping().offset, glm::vec2(0.5f));
    EXPECT_EQ(d.scene.material(d.scene.findMaterial("unused")).texture, nullptr);
    EXPECT_TRUE(d.warnings.empty());
}

// The message of the input error that loading `text` (in `folder`) throws, or "" if none.
std::string sceneError(const std::string& text, const std::string& folder) {
    try {
        loadSceneText(text, "scene.json", folder);
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        return error.what();
    }
    return "";
}

std::string sceneWithTexture(const std::string& file) {
    return R"({"camera": {"eye": [0, 2, 4], "look_at": [0, 0, 0]},
               "materials": {"m": {"ao": {"type": "image", "file": ")" + file + R"("}}},
               "objects": [{"type": "sphere", "material": "m"}]})";
}

TEST(TextureSceneFile, ABilinearRenderBuildsNoMipMapPyramid) {
    // Issue 17: a filter that reads no level above 0 builds no pyramid. The file's texture_filter
    // and the command line's (renderOverrides) both decide; trilinear, the default, builds it.
    TemporaryFolder folder;
    folder.copy(dataFile("gray2x2.png"), "gray.png");
    const auto levelsOf = [](const SceneDescription& d) {
        const auto* texture = dynamic_cast<const ImageTexture*>(d.scene.material(d.scene.findMaterial("m")).ambientOcclusionMap.get());
        EXPECT_NE(texture, nullptr);
        return texture != nullptr ? texture->pyramid().levelCount() : 0;
    };
    const SceneDescription trilinear = loadSceneText(sceneWithTexture("gray.png"), "scene.json", folder.path());
    EXPECT_EQ(levelsOf(trilinear), 2);  // 2 x 2 and 1 x 1
    EXPECT_EQ(trilinear.textures.memoryBytes, (4 + 1) * sizeof(float));
    LoadOptions bilinearFlag;
    bilinearFlag.renderOverrides = [](RenderSettings& settings) { settings.textureFilter = TextureFilter::bilinear; };
    const SceneDescription flag = loadSceneText(sceneWithTexture("gray.png"), "scene.json", folder.path(), bilinearFlag);
    EXPECT_EQ(levelsOf(flag), 1);
    EXPECT_EQ(flag.textures.memoryBytes, 4 * sizeof(float));
    std::string text = sceneWithTexture("gray.png");
    text.insert(text.rfind('}'), R"(, "render": {"texture_filter": "bilinear"})");
    EXPECT_EQ(levelsOf(loadSceneText(text, "scene.json", folder.path())), 1);
}

TEST(TextureSceneFile, MissingTruncatedAndCorruptFilesAreErrorsNamingTheFileAndTheKey) {
    TemporaryFolder folder;
    for (const char* name : {"truncated.png", "random_bytes.png", "bad_header16.bmp", "empty.png"}) {
        folder.copy(dataFile(name), name);
        const std::string message = sceneError(sceneWithTexture(name), folder.path());
        EXPECT_NE(message.find("scene.json: /materials/m/ao/file"), std::string::npos) << message;
        EXPECT_NE(message.find(folder.path() + "/" + name), std::string::npos) << message;
    }
    const std::string missing = sceneError(sceneWithTexture("nowhere.png"), folder.path());
    EXPECT_NE(missing.find("/materials/m/ao/file: texture file 'nowhere.png' not found"), std::string::npos) << missing;
    // Bad keys.
    EXPECT_NE(sceneError(R"({"camera": {"eye": [0, 2, 4], "look_at": [0, 0, 0]},
                             "materials": {"m": {"texture": {"type": "image", "file": "truncated.png", "wrap": "mirror"}}}})",
                         folder.path())
                  .find("/materials/m/texture/wrap: unknown wrap mode 'mirror'"),
              std::string::npos);
    EXPECT_NE(sceneError(R"({"camera": {"eye": [0, 2, 4], "look_at": [0, 0, 0]},
                             "materials": {"m": {"texture": {"type": "imag"}}}})",
                         folder.path())
                  .find("did you mean 'image'"),
              std::string::npos);
}

// One budget for a load: the image is set aside, the meshes take theirs, and the textures get what
// is left. A 2 x 2 gray PNG needs 24 bytes to decode (decodedTextureBytes: stb_image's 4 bytes, 16
// for the float texels, 4 for its mip-map's 1 x 1 level); beside a 1 x 1 image (18 bytes) with one
// thread's ray packets (max_depth 0: one level, RenderMemory) and an icosphere of level 0 (20
// triangles, 200 bytes each) a limit 10 bytes above those two leaves it 10 and refuses it, naming
// what took the rest; 24 bytes above them hold all three.
TEST(TextureSceneFile, TexturesGetWhatTheImageAndTheMeshesLeaveOfOneMemoryBudget) {
    TemporaryFolder folder;
    folder.copy(dataFile("gray2x2.png"), "gray.png");
    const std::string text = R"({"camera": {"eye": [0, 2, 4], "look_at": [0, 0, 0]}, "image": {"width": 1, "height": 1},
        "render": {"max_depth": 0},
        "materials": {"m": {"texture": {"type": "image", "file": "gray.png"}}},
        "objects": [{"type": "icosphere", "subdivisions": 0, "material": "m"}]})";
    ASSERT_EQ(decodedTextureBytes(2, 2, 1, 1), 24.0);
    ASSERT_EQ(imageBytesPerPixel, 18.0);
    RenderSettings oneThread;
    oneThread.width = oneThread.height = 1;
    oneThread.maxDepth = 0;
    oneThread.threads = 1;
    const double image = RenderMemory(oneThread).bytes();
    ASSERT_EQ(image, 18.0 + Renderer::packetWorkBytes(0));
    const auto withOneThread = [](RenderSettings& settings) { settings.threads = 1; };
    LoadOptions tight;
    tight.renderOverrides = withOneThread;
    tight.memoryLimitBytes = 20 * peakBytesPerTriangle + image + 10.0;
    try {
        loadSceneText(text, "scene.json", folder.path(), tight);
        ADD_FAILURE() << "the texture was decoded past the budget";
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_EQ(error.code(), ExitCode::badInput);
        EXPECT_NE(message.find("scene.json: /materials/m/texture/file"), std::string::npos) << message;
        EXPECT_NE(message.find("decoding it needs 24 B of memory, more than the 10 B left for textures (the limit is " +
                               humanBytes(*tight.memoryLimitBytes) +
                               ", and the 1x1 image with its ray packets takes about " + humanBytes(image) +
                               " of it and the scene's 20 triangles take about 3.9 KiB)"),
                  std::string::npos)
            << message;
    }
    LoadOptions enough;
    enough.renderOverrides = withOneThread;
    enough.memoryLimitBytes = 20 * peakBytesPerTriangle + image + 24.0;
    EXPECT_EQ(loadSceneText(text, "scene.json", folder.path(), enough).textures.loaded, 1u);
}

TEST(TextureSceneFile, TheCommandLineExitsWithCodeThreeNamingFileAndKey) {
    TemporaryFolder folder;
    folder.copy(dataFile("truncated.png"), "broken.png");
    const std::string scene = folder.write("scene.json", sceneWithTexture("broken.png"));
    const std::string errors = folder.path() + "/stderr.txt";
    const std::string command = "XDG_CACHE_HOME=" + folder.path() + "/cache " + TESSERA_BINARY + " render " + scene +
                                " -o " + folder.path() + "/out.png --quiet 2> " + errors;
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 3);
    std::ifstream in(errors);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("/materials/m/ao/file"), std::string::npos) << text.str();
    EXPECT_NE(text.str().find("broken.png"), std::string::npos) << text.str();
    EXPECT_FALSE(fs::exists(folder.path() + "/out.png"));
}

TEST(TextureSceneFile, TheStatsJsonReportsTexturesLoadedTheirMemoryAndLookups) {
    TemporaryFolder folder;
    const auto statsOf = [&](const std::string& scene) {
        const std::string stats = folder.path() + "/stats.json";
        const std::string command = "XDG_CACHE_HOME=" + folder.path() + "/cache " + TESSERA_BINARY + " render " +
                                    scene + " -o " + folder.path() + "/out.png --width 40 --height 20 --spp 1 --quiet --stats " +
                                    stats;
        EXPECT_EQ(std::system(command.c_str()), 0) << command;
        std::ifstream in(stats);
        return nlohmann::json::parse(in);
    };
    const nlohmann::json textured = statsOf(TESSERA_SOURCE_DIR "/scenes/textured.json");
    // Albedo (sRGB), normal, roughness, occlusion (shared by the specular map), height, holes.
    EXPECT_EQ(textured["scene"]["textures_loaded"], 6);
    // Each 256 x 256 RGB image and its mip-map's 8 coarser levels (128^2 + 64^2 + ... + 1 texels).
    EXPECT_EQ(textured["scene"]["texture_bytes"], 6 * (256 * 256 + 21845) * 3 * sizeof(float));
    EXPECT_GT(textured["texture_lookups"].get<std::uint64_t>(), 0u);
    EXPECT_GT(textured["rays"]["cutout"].get<std::uint64_t>(), 0u);
    const nlohmann::json cornell = statsOf(TESSERA_SOURCE_DIR "/scenes/cornell.json");
    EXPECT_EQ(cornell["scene"]["textures_loaded"], 0);
    EXPECT_EQ(cornell["scene"]["texture_bytes"], 0);
    EXPECT_EQ(cornell["texture_lookups"], 0);
}

// An OBJ quad with uvs and the MTL beside it; `maps` are the MTL's map statements of material "brick".
std::string writeObjWithMtl(const TemporaryFolder& folder, const std::string& maps, const std::string& more = "") {
    folder.write("model/panel.mtl", "newmtl brick\nKd 0.5 0.5 0.5\n" + maps + "\n" + more);
    return folder.write("model/panel.obj",
                        "mtllib panel.mtl\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"
                        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl brick\nf 1/1 4/4 3/3 2/2\n");
}

SceneDescription loadMeshScene(const TemporaryFolder& folder) {
    return loadSceneText(R"({"camera": {"eye": [0, 3, 3], "look_at": [0, 0, 0]},
                             "image": {"width": 16, "height": 16},
                             "lights": [{"position": [0, 3, 0], "intensity": 5}],
                             "objects": [{"type": "mesh", "file": "model/panel.obj"}]})",
                         "scene.json", folder.path());
}

TEST(TextureMtl, MapsAndTheirOptionsAreReadRelativeToTheMtlsFolder) {
    TemporaryFolder folder;
    folder.copy(dataFile("gray2x2.png"), "model/tex/gray.png");
    folder.copy(dataFile("rgba2x1.png"), "model/tex/cut.png");
    writeObjWithMtl(folder, "map_Kd -s 2 3 1 -o 0.5 0.25 0 -clamp on tex/gray.png\nmap_Ka tex/gray.png\n"
                            "bump -bm 0.2 tex/gray.png\nnorm tex/gray.png\nmap_Pr tex/gray.png\n"
                            "map_Ks tex/gray.png\nmap_Ns tex/gray.png\nmap_d tex/cut.png");
    const SceneDescription d = loadMeshScene(folder);
    EXPECT_TRUE(d.warnings.empty()) << d.warnings.front().text;
    const Material& m = d.scene.material(d.scene.findMaterial("panel.obj/brick"));
    const auto* diffuse = dynamic_cast<const ImageTexture*>(m.texture.get());
    ASSERT_NE(diffuse, nullptr);
    EXPECT_EQ(diffuse->mapping().scale, glm::vec2(2, 3));
    EXPECT_EQ(diffuse->mapping().offset, glm::vec2(0.5f, 0.25f));
    EXPECT_EQ(diffuse->mapping().wrap, WrapMode::clamp);
    EXPECT_FLOAT_EQ(m.bumpScale, 0.2f);
    for (const auto* map : {m.ambientOcclusionMap.get(), m.bumpMap.get(), m.normalMap.get(), m.roughnessMap.get(),
                            m.specularMap.get(), m.shininessMap.get(), m.opacityMap.get()}) {
        EXPECT_NE(dynamic_cast<const ImageTexture*>(map), nullptr);
    }
    // Color maps (map_Kd, map_Ks) decoded from sRGB, data maps linear: two decodings of gray.png.
    EXPECT_EQ(d.textures.loaded, 3u);
    EXPECT_EQ(dynamic_cast<const ImageTexture*>(m.ambientOcclusionMap.get())->image().texel(0, 1)[0], 128.0f / 255.0f);
    EXPECT_EQ(diffuse->image().texel(0, 1)[0], srgbToLinear(128.0f / 255.0f));
    const EffectSet effects = analyzeEffects(d.scene, d.render);
    for (const Effect effect : {Effect::texture, Effect::ambientOcclusionMap, Effect::specularMap, Effect::roughnessMap,
                                Effect::normalMap, Effect::bumpMap, Effect::opacityMap}) {
        EXPECT_TRUE(effects.on(effect)) << effectName(effect);
    }
}

TEST(TextureMtl, MissingTruncatedAndCorruptFilesAreWarningsWithAMagentaFallback) {
    for (const char* name : {"missing.png", "truncated.png", "random_bytes.png", "bad_header16.bmp", "empty.png"}) {
        TemporaryFolder folder;
        if (std::string(name) != "missing.png") {
            folder.copy(dataFile(name), std::string("model/") + name);
        }
        writeObjWithMtl(folder, std::string("map_Kd ") + name + "\nnorm " + name);
        SceneDescription d;
        ASSERT_NO_THROW(d = loadMeshScene(folder)) << name;
        ASSERT_EQ(d.warnings.size(), 2u) << name;  // one for each map
        for (const Warning& warning : d.warnings) {
            const std::string& text = warning.text;
            EXPECT_NE(text.find(folder.path() + "/model/panel.mtl: material 'brick'"), std::string::npos) << text;
            EXPECT_NE(text.find(name), std::string::npos) << text;
            EXPECT_NE(text.find("magenta"), std::string::npos) << text;
        }
        const Material& m = d.scene.material(d.scene.findMaterial("panel.obj/brick"));
        ASSERT_NE(m.texture, nullptr);
        EXPECT_EQ(m.texture->evaluate({0.3f, 0.6f}), glm::vec3(1, 0, 1));
        EXPECT_EQ(m.normalMap, nullptr);
        // The render goes on and shows the magenta.
        const RenderResult result = Renderer(d.scene, d.camera, d.render).render();
        const glm::vec3 center = result.image.at(8, 8);
        EXPECT_GT(center.x, 0.0f);
        EXPECT_EQ(center.y, 0.0f);
        EXPECT_GT(center.z, 0.0f);
    }
}

// Maps that name a device or a FIFO are refused without being read (docs/reliability.md, "Input
// files"): /dev/zero would be read to the end of memory and a FIFO would block forever. Like any
// map that fails, each is a warning and the material shows magenta.
TEST(TextureMtl, DevicesAndFifosAreWarningsWithAMagentaFallbackAndAreNeverRead) {
    TemporaryFolder folder;
    fs::create_directories(folder.path() + "/model");
    ASSERT_EQ(::mkfifo((folder.path() + "/model/pipe.png").c_str(), 0600), 0);
    writeObjWithMtl(folder, "map_Kd /dev/zero\nnorm pipe.png");
    SceneDescription d;
    ASSERT_NO_THROW(d = loadMeshScene(folder));
    ASSERT_EQ(d.warnings.size(), 2u);
    EXPECT_NE(d.warnings[0].text.find("/dev/zero: is a device, a FIFO or a socket, not an image"), std::string::npos)
        << d.warnings[0].text;
    EXPECT_NE(d.warnings[1].text.find("pipe.png: is a device, a FIFO or a socket, not an image"), std::string::npos)
        << d.warnings[1].text;
    const Material& m = d.scene.material(d.scene.findMaterial("panel.obj/brick"));
    ASSERT_NE(m.texture, nullptr);
    EXPECT_EQ(m.texture->evaluate({0.3f, 0.6f}), glm::vec3(1, 0, 1));
}

TEST(TextureMtl, ACaseOnlyMatchIsUsedWithAWarningNamingBoth) {
    TemporaryFolder folder;
    folder.copy(dataFile("gray2x2.png"), "model/Textures/Brick.PNG");
    writeObjWithMtl(folder, "map_Kd textures\\brick.png");
    const SceneDescription d = loadMeshScene(folder);
    ASSERT_EQ(d.warnings.size(), 1u);
    EXPECT_NE(d.warnings[0].text.find("'textures\\brick.png'"), std::string::npos) << d.warnings[0].text;
    EXPECT_NE(d.warnings[0].text.find("model/Textures/Brick.PNG"), std::string::npos) << d.warnings[0].text;
    EXPECT_NE(dynamic_cast<const ImageTexture*>(d.scene.material(d.scene.findMaterial("panel.obj/brick")).texture.get()),
              nullptr);
    EXPECT_EQ(d.textures.loaded, 1u);
}

TEST(TextureMtl, MaterialsNoFaceUsesLoadNothingAndWarnOfNothing) {
    TemporaryFolder folder;
    folder.copy(dataFile("gray2x2.png"), "model/gray.png");
    writeObjWithMtl(folder, "map_Kd gray.png", "newmtl spare\nmap_Kd does_not_exist.png\nmap_Ka gray.png\n");
    const SceneDescription d = loadMeshScene(folder);
    EXPECT_TRUE(d.warnings.empty()) << d.warnings.front().text;
    EXPECT_EQ(d.textures.loaded, 1u);
    EXPECT_EQ(d.scene.material(d.scene.findMaterial("panel.obj/spare")).ambientOcclusionMap, nullptr);
}

}  // namespace
