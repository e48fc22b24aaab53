// Texture files as inputs: the input-file policy (regular files only, never blocking) and the
// memory texture decoding may take, checked from the image header before any texel is decoded
// (docs/reliability.md, "Input files" and "Memory").

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/io/ImageFile.hpp"
#include "tessera/io/TextureFile.hpp"

#include "support/TesseraProcess.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

namespace {

using namespace tessera;
namespace fs = std::filesystem;

// A folder of its own, removed at the end of the test.
class TextureFolder : public ::testing::Test {
protected:
    std::string path(const std::string& name) const { return (folder_.work() / name).string(); }

    // A valid 2 x 2 PNG written by tessera, whose IHDR then claims a width x height gray image: a
    // small file whose header asks for a huge image, the shape of a decompression bomb. (Gray, since
    // stb_image itself refuses PNGs of more than 2^30 bytes: 32000 x 32000 passes with one channel.)
    std::string pngClaiming(const std::string& name, std::uint32_t width, std::uint32_t height) const {
        const std::string file = path(name);
        writeImage(Image(2, 2), file, PixelEncoding::linear);
        std::vector<char> bytes;
        {
            std::ifstream in(file, std::ios::binary);
            bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        }
        // The signature (8 bytes), the IHDR length and type (8 bytes), then width and height,
        // big-endian. stb_image does not check chunk CRCs, so the header reads as written.
        for (int i = 0; i < 4; ++i) {
            bytes[static_cast<std::size_t>(16 + i)] = static_cast<char>(width >> (24 - 8 * i));
            bytes[static_cast<std::size_t>(20 + i)] = static_cast<char>(height >> (24 - 8 * i));
        }
        bytes[25] = 0;  // color type 0: gray
        std::ofstream(file, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        return file;
    }

    tessera::testing::TempFolder folder_;  // removed with everything in it at the end of the test
};

std::string decodeError(const std::string& path, double memoryLimitBytes) {
    try {
        decodeTextureFile(path, ColorSpace::srgb, memoryLimitBytes);
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        return error.what();
    }
    return "";
}

TEST_F(TextureFolder, AHeaderAskingForMoreThanTheLimitIsRefusedBeforeDecodingWithTheAmount) {
    const std::string bomb = pngClaiming("bomb.png", 32000, 32000);
    ASSERT_LT(fs::file_size(bomb), 200u);
    // 32000 x 32000 texels of one channel, 4 bytes of float texel and 1 of stb_image's buffer each,
    // and the float texels of the mip-map's 15 coarser levels (16000^2 + 8000^2 + ... + 1).
    double pyramid = 0.0;
    for (double side = 16000.0; side >= 1.0; side = std::floor(side / 2.0)) {
        pyramid += side * side;
        if (side == 1.0) {
            break;
        }
    }
    const double needed = 32000.0 * 32000.0 * 5.0 + pyramid * 4.0;
    EXPECT_EQ(decodedTextureBytes(32000, 32000, 1, 1), needed);
    EXPECT_EQ(decodeError(bomb, 1e9), bomb + ": is a 32000 x 32000 image with 1 channel: decoding it needs " +
                                          humanBytes(needed) + " of memory, more than the " + humanBytes(1e9) +
                                          " left for textures");
}

TEST_F(TextureFolder, ASrgbColorMapsPyramidAveragesInLinearLight) {
    // Black and white texels, 0 and 255 in the file: decoded from sRGB they are 0 and 1, and their
    // mean, the 1 x 1 level, is 0.5. Averaging the stored codes instead (127.5) and then decoding
    // would give 0.214, the darkening that sRGB-space mip-maps show at every edge.
    const std::string file = path("black-white.png");
    Image image(2, 1);
    image.at(1, 0) = glm::vec3(1.0f);
    writeImage(image, file, PixelEncoding::linear);
    TextureCache cache;
    const auto pyramid = cache.load(file, ColorSpace::srgb);
    ASSERT_EQ(pyramid->levelCount(), 2);
    EXPECT_EQ(pyramid->level(0).texel(0, 0)[0], 0.0f);
    EXPECT_EQ(pyramid->level(0).texel(1, 0)[0], 1.0f);
    EXPECT_FLOAT_EQ(pyramid->level(1).texel(0, 0)[0], 0.5f);
    const double codeAverage = std::pow((127.5 / 255.0 + 0.055) / 1.055, 2.4);
    EXPECT_GT(std::fabs(pyramid->level(1).texel(0, 0)[0] - codeAverage), 0.25);
    // A texture of it filtered over the whole image reads that mean too.
    const ImageTexture texture(pyramid, TextureMapping{});
    EXPECT_FLOAT_EQ(texture.filtered({0.5f, 0.5f}, 1.0f).x, 0.5f);
}

TEST_F(TextureFolder, AnImageWithinTheLimitDecodesAsBefore) {
    const std::string file = path("small.png");
    writeImage(Image(2, 2), file, PixelEncoding::linear);
    const auto image = decodeTextureFile(file, ColorSpace::linear, decodedTextureBytes(2, 2, 3, 1));
    ASSERT_NE(image, nullptr);
    EXPECT_EQ(image->width, 2);
    EXPECT_EQ(image->channels, 3);
}

TEST_F(TextureFolder, TheCacheCountsEveryDecodedImageAgainstOneLimit) {
    const std::string file = path("small.png");
    writeImage(Image(2, 2), file, PixelEncoding::linear);
    // 72 bytes while decoding (60 of stb_image's buffer and the texels, 12 of the 1 x 1 mip-map
    // level), 60 kept.
    const double one = decodedTextureBytes(2, 2, 3, 1);
    EXPECT_EQ(one, 72.0);
    TextureCache cache(one + 10.0);
    EXPECT_NE(cache.load(file, ColorSpace::srgb), nullptr);
    EXPECT_EQ(cache.memoryBytes(), (2u * 2u + 1u) * 3u * sizeof(float));
    // The same file in another color space is a second image: 60 bytes are taken, 22 are left.
    try {
        cache.load(file, ColorSpace::linear);
        ADD_FAILURE() << "a second image past the limit was decoded";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("more than the 22 B left for textures"), std::string::npos)
            << error.what();
    }
    EXPECT_EQ(cache.loadedCount(), 1u);
}

TEST_F(TextureFolder, DevicesFoldersAndFifosAreRefusedWithoutBeingRead) {
    const std::string fifo = path("pipe.png");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const double unlimited = std::numeric_limits<double>::infinity();
    EXPECT_EQ(decodeError(fifo, unlimited), fifo + ": is a device, a FIFO or a socket, not an image");
    EXPECT_EQ(decodeError("/dev/zero", unlimited), "/dev/zero: is a device, a FIFO or a socket, not an image");
    EXPECT_EQ(decodeError("/dev/urandom", unlimited), "/dev/urandom: is a device, a FIFO or a socket, not an image");
    EXPECT_EQ(decodeError(folder_.work().string(), unlimited), folder_.work().string() + ": is a folder, not an image");
}

}  // namespace
