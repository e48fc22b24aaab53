// Texture files as inputs: the input-file policy (regular files only, never blocking) and the
// memory texture decoding may take, checked from the image header before any texel is decoded
// (docs/reliability.md, "Input files" and "Memory").

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/io/ImageFile.hpp"
#include "tessera/io/TextureFile.hpp"

#include "support/TesseraProcess.hpp"

#include <gtest/gtest.h>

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
    // 32000 x 32000 texels of one channel, 4 bytes of float texel and 1 of stb_image's buffer each.
    const double needed = 32000.0 * 32000.0 * 5.0;
    EXPECT_EQ(decodedTextureBytes(32000, 32000, 1, 1), needed);
    EXPECT_EQ(decodeError(bomb, 1e9), bomb + ": is a 32000 x 32000 image with 1 channel: decoding it needs " +
                                          humanBytes(needed) + " of memory, more than the " + humanBytes(1e9) +
                                          " left for textures");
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
    const double one = decodedTextureBytes(2, 2, 3, 1);  // 60 bytes while decoding, 48 kept
    TextureCache cache(one + 10.0);
    EXPECT_NE(cache.load(file, ColorSpace::srgb), nullptr);
    EXPECT_EQ(cache.memoryBytes(), 2u * 2u * 3u * sizeof(float));
    // The same file in another color space is a second image: 48 bytes are taken, 22 are left.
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
