// The three image file formats, atomic writes, and the output-path check made before a render is
// started.

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/io/ImageFile.hpp"

#include <gtest/gtest.h>

#if __has_include(<stb_image.h>)
#include <stb_image.h>
#define TESSERA_TEST_HAS_STB_IMAGE 1
#elif __has_include(<stb/stb_image.h>)
#include <stb/stb_image.h>
#define TESSERA_TEST_HAS_STB_IMAGE 1
#endif

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace tessera;
namespace fs = std::filesystem;

namespace {

// A fresh folder per test, named after the test and the process, removed afterwards.
class ImageFiles : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        folder_ = fs::temp_directory_path() /
                  ("tessera-image-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
        fs::remove_all(folder_);
        fs::create_directories(folder_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(folder_, ec);
    }
    std::string path(const std::string& name) const { return (folder_ / name).string(); }
    std::vector<std::string> entries() const {
        std::vector<std::string> names;
        for (const auto& entry : fs::directory_iterator(folder_)) {
            names.push_back(entry.path().filename().string());
        }
        return names;
    }

    fs::path folder_;
};

std::vector<std::uint8_t> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string asText(const std::vector<std::uint8_t>& bytes, std::size_t count) {
    return std::string(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(std::min(count, bytes.size())));
}

// A 2 x 2 image whose channels cover: 0, 1, out of range (clamped), the linear segment of the sRGB
// curve and a few mid-tones.
Image testImage() {
    Image image(2, 2);
    image.at(0, 0) = {0.0f, 0.5f, 1.0f};
    image.at(1, 0) = {1.0f, 0.2f, 0.001f};
    image.at(0, 1) = {2.0f, -1.0f, 0.5f};
    image.at(1, 1) = {0.0031308f, 0.04f, 0.8f};
    return image;
}

// sRGB bytes of testImage(), top row first: lround(255 * encode(c)) with
//   encode(0.5) = 1.055 * 0.5^(1/2.4) - 0.055 = 0.735357 -> 187.516 -> 188
//   encode(0.2) = 0.484529 -> 123.555 -> 124
//   encode(0.001) = 12.92 * 0.001 = 0.01292 -> 3.295 -> 3   (linear segment)
//   encode(0.0031308) = 0.0404499 -> 10.315 -> 10           (segment boundary)
//   encode(0.04) = 0.220916 -> 56.334 -> 56
//   encode(0.8) = 0.906332 -> 231.115 -> 231
//   2 clamps to 1 -> 255, -1 clamps to 0 -> 0.
const std::vector<std::uint8_t> kSrgbBytes = {0, 188, 255, 255, 124, 3, 255, 0, 188, 10, 56, 231};

// Linear bytes: lround(255 c) after clamping: 0.5 -> 127.5 -> 128 (lround rounds halves away from
// zero), 0.2 -> 51, 0.001 -> 0.255 -> 0, 0.0031308 -> 0.798 -> 1, 0.04 -> 10.2 -> 10, 0.8 -> 204.
const std::vector<std::uint8_t> kLinearBytes = {0, 128, 255, 255, 51, 0, 255, 0, 128, 1, 10, 204};

bool littleEndian() {
    const std::uint16_t probe = 1;
    std::uint8_t first;
    std::memcpy(&first, &probe, 1);
    return first == 1;
}

}  // namespace

TEST(ImageFormat, FromExtensionInAnyCase) {
    EXPECT_EQ(imageFormatFromPath("out.png"), ImageFormat::png);
    EXPECT_EQ(imageFormatFromPath("out.PNG"), ImageFormat::png);
    EXPECT_EQ(imageFormatFromPath("a/b.c/out.Ppm"), ImageFormat::ppm);
    EXPECT_EQ(imageFormatFromPath("OUT.pFm"), ImageFormat::pfm);
    EXPECT_EQ(imageFormatFromPath("/tmp/x.tar.pfm"), ImageFormat::pfm);
}

TEST(ImageFormat, UnknownExtensionIsAUsageError) {
    for (const char* name : {"out.jpg", "out", "out.png.txt", "folder.png/out", "out.pn"}) {
        try {
            imageFormatFromPath(name);
            ADD_FAILURE() << "no error for " << name;
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::usage) << name;
            EXPECT_NE(std::string(error.what()).find(name), std::string::npos) << error.what();
        }
    }
}

TEST_F(ImageFiles, PpmHasP6HeaderAndSrgbBytes) {
    const std::string file = path("out.ppm");
    writeImage(testImage(), file, PixelEncoding::srgb);
    const std::vector<std::uint8_t> bytes = readBytes(file);
    const std::string header = "P6\n2 2\n255\n";
    ASSERT_EQ(bytes.size(), header.size() + 12);
    EXPECT_EQ(asText(bytes, header.size()), header);
    const std::vector<std::uint8_t> pixels(bytes.begin() + static_cast<std::ptrdiff_t>(header.size()), bytes.end());
    EXPECT_EQ(pixels, kSrgbBytes);
}

TEST_F(ImageFiles, PpmLinearEncodingQuantizesWithoutTransferCurve) {
    const std::string file = path("data.PPM");
    writeImage(testImage(), file, PixelEncoding::linear);
    const std::vector<std::uint8_t> bytes = readBytes(file);
    const std::size_t headerSize = std::string("P6\n2 2\n255\n").size();
    ASSERT_EQ(bytes.size(), headerSize + 12);
    const std::vector<std::uint8_t> pixels(bytes.begin() + static_cast<std::ptrdiff_t>(headerSize), bytes.end());
    EXPECT_EQ(pixels, kLinearBytes);
}

TEST_F(ImageFiles, PpmHeaderForNonSquareImage) {
    const std::string file = path("wide.ppm");
    Image image(3, 1);
    image.at(2, 0) = {1.0f, 0.0f, 0.0f};
    writeImage(image, file, PixelEncoding::srgb);
    const std::vector<std::uint8_t> bytes = readBytes(file);
    const std::string header = "P6\n3 1\n255\n";  // width first
    ASSERT_EQ(bytes.size(), header.size() + 9);
    EXPECT_EQ(asText(bytes, header.size()), header);
    EXPECT_EQ(bytes[header.size() + 6], 255);
    EXPECT_EQ(bytes[header.size() + 7], 0);
}

TEST_F(ImageFiles, PfmStoresRowsBottomFirstWithExactFloats) {
    const std::string file = path("out.pfm");
    const Image image = testImage();
    writeImage(image, file, PixelEncoding::srgb);  // the encoding does not apply to PFM
    const std::vector<std::uint8_t> bytes = readBytes(file);
    // A negative scale marks little-endian floats.
    const std::string header = littleEndian() ? "PF\n2 2\n-1.0\n" : "PF\n2 2\n1.0\n";
    ASSERT_EQ(bytes.size(), header.size() + 4 * 12);
    EXPECT_EQ(asText(bytes, header.size()), header);
    std::vector<float> floats(12);
    std::memcpy(floats.data(), bytes.data() + header.size(), 4 * 12);
    // File row 0 is image row 1 (the bottom), file row 1 is image row 0. Values are unclamped.
    const std::vector<float> expected = {2.0f, -1.0f, 0.5f, 0.0031308f, 0.04f, 0.8f,
                                         0.0f, 0.5f, 1.0f, 1.0f, 0.2f, 0.001f};
    EXPECT_EQ(floats, expected);
}

TEST_F(ImageFiles, PngStartsWithSignatureAndDecodesToSrgbBytes) {
    const std::string file = path("out.png");
    writeImage(testImage(), file, PixelEncoding::srgb);
    const std::vector<std::uint8_t> bytes = readBytes(file);
    const std::vector<std::uint8_t> signature = {137, 80, 78, 71, 13, 10, 26, 10};
    ASSERT_GE(bytes.size(), signature.size());
    EXPECT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 8), signature);
    // The IHDR chunk follows: length 13, "IHDR", width 2 and height 2 as big-endian 32-bit integers,
    // bit depth 8 and color type 2 (RGB).
    ASSERT_GE(bytes.size(), 8u + 8u + 13u);
    EXPECT_EQ(asText(std::vector<std::uint8_t>(bytes.begin() + 12, bytes.begin() + 16), 4), "IHDR");
    EXPECT_EQ(bytes[19], 2);  // width, low byte
    EXPECT_EQ(bytes[23], 2);  // height, low byte
    EXPECT_EQ(bytes[24], 8);
    EXPECT_EQ(bytes[25], 2);
#ifdef TESSERA_TEST_HAS_STB_IMAGE
    int width = 0;
    int height = 0;
    int channels = 0;
    unsigned char* decoded =
        stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &width, &height, &channels, 3);
    ASSERT_NE(decoded, nullptr) << stbi_failure_reason();
    EXPECT_EQ(width, 2);
    EXPECT_EQ(height, 2);
    EXPECT_EQ(channels, 3);
    const std::vector<std::uint8_t> pixels(decoded, decoded + 12);
    stbi_image_free(decoded);
    EXPECT_EQ(pixels, kSrgbBytes);
#endif
}

#ifdef TESSERA_TEST_HAS_STB_IMAGE
TEST_F(ImageFiles, PngLinearEncodingDecodesToLinearBytes) {
    const std::string file = path("normals.png");
    writeImage(testImage(), file, PixelEncoding::linear);
    int width = 0;
    int height = 0;
    int channels = 0;
    unsigned char* decoded = stbi_load(file.c_str(), &width, &height, &channels, 3);
    ASSERT_NE(decoded, nullptr) << stbi_failure_reason();
    const std::vector<std::uint8_t> pixels(decoded, decoded + 12);
    stbi_image_free(decoded);
    EXPECT_EQ(pixels, kLinearBytes);
}
#endif

// ------------------------------------------------------------------------------------------------
// Writing
// ------------------------------------------------------------------------------------------------

TEST_F(ImageFiles, WriteIntoMissingFolderFailsAndLeavesNothing) {
    const std::string file = path("missing/out.png");
    try {
        writeImage(testImage(), file, PixelEncoding::srgb);
        ADD_FAILURE() << "no error writing into a missing folder";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::failure);
        EXPECT_NE(std::string(error.what()).find(file), std::string::npos) << error.what();
    }
    EXPECT_FALSE(fs::exists(file));
    EXPECT_TRUE(entries().empty());  // no temporary file next to it either
}

TEST_F(ImageFiles, FailedRenameRemovesTheTemporaryFile) {
    // The target is an existing non-empty folder: the temporary file is written next to it, and the
    // rename over the folder fails. The folder survives and no temporary file is left behind.
    const std::string target = path("taken.ppm");
    fs::create_directories(fs::path(target) / "inner");
    EXPECT_THROW(writeImage(testImage(), target, PixelEncoding::srgb), Error);
    EXPECT_TRUE(fs::is_directory(target));
    EXPECT_TRUE(fs::is_directory(fs::path(target) / "inner"));
    EXPECT_EQ(entries(), std::vector<std::string>{"taken.ppm"});
}

TEST_F(ImageFiles, WriteReplacesAnExistingFileCompletely) {
    const std::string file = path("out.ppm");
    {
        std::ofstream old(file, std::ios::binary);
        old << std::string(10000, 'x');
    }
    writeImage(testImage(), file, PixelEncoding::srgb);
    const std::vector<std::uint8_t> bytes = readBytes(file);
    EXPECT_EQ(bytes.size(), std::string("P6\n2 2\n255\n").size() + 12);  // no tail of the old file
    EXPECT_EQ(asText(bytes, 2), "P6");
    EXPECT_EQ(entries(), std::vector<std::string>{"out.ppm"});  // no temporary file left
}

TEST_F(ImageFiles, WrittenFileHasOrdinaryPermissions) {
    // mkstemp creates 0600; the writer widens it to what a new file gets under the umask.
    const std::string file = path("out.pfm");
    writeImage(testImage(), file, PixelEncoding::srgb);
    const mode_t mask = ::umask(0);
    ::umask(mask);
    struct stat info {};
    ASSERT_EQ(::stat(file.c_str(), &info), 0);
    EXPECT_EQ(info.st_mode & 0777, 0666 & ~mask);
}

TEST_F(ImageFiles, UnknownExtensionIsRejectedBeforeWriting) {
    const std::string file = path("out.bmp");
    try {
        writeImage(testImage(), file, PixelEncoding::srgb);
        ADD_FAILURE() << "no error for .bmp";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::usage);
    }
    EXPECT_TRUE(entries().empty());
}

// ------------------------------------------------------------------------------------------------
// checkOutputWritable
// ------------------------------------------------------------------------------------------------

TEST_F(ImageFiles, CheckOutputWritableAcceptsAWritableFolder) {
    EXPECT_NO_THROW(checkOutputWritable(path("out.png"), ExitCode::usage));
    EXPECT_TRUE(entries().empty());  // checking creates nothing
    // An existing file may be replaced.
    std::ofstream(path("existing.ppm")) << "x";
    EXPECT_NO_THROW(checkOutputWritable(path("existing.ppm"), ExitCode::usage));
}

TEST_F(ImageFiles, CheckOutputWritableRejectsMissingFolder) {
    try {
        checkOutputWritable(path("missing/out.png"), ExitCode::badInput);
        ADD_FAILURE() << "no error for a missing folder";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);  // the caller's code
        EXPECT_NE(std::string(error.what()).find("does not exist"), std::string::npos) << error.what();
    }
}

TEST_F(ImageFiles, CheckOutputWritableRejectsAFolder) {
    fs::create_directories(path("render.png"));
    try {
        checkOutputWritable(path("render.png"), ExitCode::usage);
        ADD_FAILURE() << "no error for a folder";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::usage);
        EXPECT_NE(std::string(error.what()).find("folder"), std::string::npos) << error.what();
    }
}

TEST_F(ImageFiles, CheckOutputWritableRejectsUnknownExtensionWithTheCallersCode) {
    try {
        checkOutputWritable(path("out.gif"), ExitCode::badInput);
        ADD_FAILURE() << "no error for .gif";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
    }
}

TEST_F(ImageFiles, CheckOutputWritableRejectsAFileUsedAsFolder) {
    std::ofstream(path("plain")) << "x";
    EXPECT_THROW(checkOutputWritable(path("plain/out.png"), ExitCode::usage), Error);
}

