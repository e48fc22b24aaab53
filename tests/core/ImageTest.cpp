// Image storage, the sRGB transfer functions and the image-size check made before a render is
// started. The image files are tests/io/ImageFileTest.cpp's.

#include "tessera/core/Error.hpp"
#include "tessera/core/HugePages.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/core/Memory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

using namespace tessera;

// ------------------------------------------------------------------------------------------------
// Image
// ------------------------------------------------------------------------------------------------

TEST(Image, StartsBlackAndAddressesPixelsByColumnAndRow) {
    Image image(3, 2);
    EXPECT_EQ(image.width(), 3);
    EXPECT_EQ(image.height(), 2);
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 3; ++x) {
            EXPECT_EQ(image.at(x, y), glm::vec3(0.0f));
        }
    }
    image.at(2, 0) = {1, 2, 3};
    image.at(0, 1) = {4, 5, 6};
    EXPECT_EQ(image.at(2, 0), glm::vec3(1, 2, 3));
    EXPECT_EQ(image.at(0, 1), glm::vec3(4, 5, 6));
    EXPECT_EQ(image.at(1, 0), glm::vec3(0.0f));
    EXPECT_EQ(image.at(2, 1), glm::vec3(0.0f));
}

TEST(Image, UnfilledHasTheSizeAndKeepsWhatIsWritten) {
    Image image = Image::unfilled(4, 3);
    EXPECT_EQ(image.width(), 4);
    EXPECT_EQ(image.height(), 3);
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 4; ++x) {
            image.at(x, y) = {static_cast<float>(x), static_cast<float>(y), 7.0f};
        }
    }
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 4; ++x) {
            EXPECT_EQ(image.at(x, y), glm::vec3(static_cast<float>(x), static_cast<float>(y), 7.0f));
        }
    }
    const Image copy = image;
    EXPECT_EQ(countDifferentPixels(copy, image), 0u);
}

// A render's image (12 MB at 1000 x 1000) is first touched by its tiles: its pixels start on a huge
// page, so that those touches are a few faults (core/HugePages.hpp); a copy's too; an image made
// black is black there as well.
TEST(Image, LargeImageStartsOnAHugePage) {
    const int side = 1024;  // 12 MiB of pixels
    Image image = Image::unfilled(side, side);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(&image.at(0, 0)) % hugePageBytes, 0u);
    image.at(side - 1, side - 1) = {1, 2, 3};
    const Image copy = image;
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(&copy.at(0, 0)) % hugePageBytes, 0u);
    EXPECT_EQ(copy.at(side - 1, side - 1), glm::vec3(1, 2, 3));
    const Image black(side, side);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(&black.at(0, 0)) % hugePageBytes, 0u);
    for (int y = 0; y < side; y += 37) {
        for (int x = 0; x < side; x += 41) {
            ASSERT_EQ(black.at(x, y), glm::vec3(0.0f)) << x << ", " << y;
        }
    }
    EXPECT_EQ(black.at(side - 1, side - 1), glm::vec3(0.0f));
}

// ------------------------------------------------------------------------------------------------
// sRGB
// ------------------------------------------------------------------------------------------------

TEST(ImageSrgb, KnownValues) {
    EXPECT_EQ(linearToSrgb(0.0f), 0.0f);
    EXPECT_NEAR(linearToSrgb(1.0f), 1.0f, 1e-6f);
    // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7353570.
    EXPECT_NEAR(linearToSrgb(0.5f), 0.7353570f, 1e-6f);
    // Linear segment: 12.92 * 0.001.
    EXPECT_NEAR(linearToSrgb(0.001f), 0.01292f, 1e-7f);
    EXPECT_EQ(srgbToLinear(0.0f), 0.0f);
    EXPECT_NEAR(srgbToLinear(1.0f), 1.0f, 1e-6f);
    // ((0.5 + 0.055) / 1.055)^2.4 = 0.2140411.
    EXPECT_NEAR(srgbToLinear(0.5f), 0.2140411f, 1e-6f);
    EXPECT_NEAR(srgbToLinear(0.02f), 0.02f / 12.92f, 1e-8f);
}

TEST(ImageSrgb, ClampsOutOfRangeInputs) {
    EXPECT_EQ(linearToSrgb(-0.5f), 0.0f);
    EXPECT_NEAR(linearToSrgb(3.0f), 1.0f, 1e-6f);
    EXPECT_EQ(srgbToLinear(-0.5f), 0.0f);
    EXPECT_NEAR(srgbToLinear(3.0f), 1.0f, 1e-6f);
}

TEST(ImageSrgb, SegmentsMeetContinuouslyAtTheBoundary) {
    // The two pieces of IEC 61966-2-1 meet at linear 0.0031308 / encoded 0.04045 up to the standard's
    // rounded constants (their values there differ by about 4e-6 and 4e-7).
    const float below = std::nextafter(0.0031308f, 0.0f);
    const float above = std::nextafter(0.0031308f, 1.0f);
    EXPECT_NEAR(linearToSrgb(below), linearToSrgb(above), 1e-5f);
    EXPECT_NEAR(linearToSrgb(0.0031308f), 0.04045f, 1e-5f);
    EXPECT_NEAR(srgbToLinear(std::nextafter(0.04045f, 0.0f)), srgbToLinear(std::nextafter(0.04045f, 1.0f)), 1e-6f);
}

TEST(ImageSrgb, RoundTripsOnTheUnitInterval) {
    float previous = -1.0f;
    for (int i = 0; i <= 1000; ++i) {
        const float x = static_cast<float>(i) / 1000.0f;
        EXPECT_NEAR(srgbToLinear(linearToSrgb(x)), x, 1e-6f) << x;
        EXPECT_NEAR(linearToSrgb(srgbToLinear(x)), x, 1e-6f) << x;
        const float encoded = linearToSrgb(x);
        EXPECT_GT(encoded, previous) << x;  // strictly increasing
        // The encoding brightens (up to rounding at 1, where 1.055 - 0.055 may round below 1).
        EXPECT_GE(encoded, x - 1e-7f) << x;
        previous = encoded;
    }
}

// ------------------------------------------------------------------------------------------------
// Formats
// ------------------------------------------------------------------------------------------------

// ------------------------------------------------------------------------------------------------
// checkImageSize
// ------------------------------------------------------------------------------------------------

namespace {
void expectSizeRejected(long long width, long long height) {
    try {
        checkImageSize(width, height, ExitCode::badInput);
        ADD_FAILURE() << "no error for " << width << "x" << height;
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        EXPECT_NE(std::string(error.what()).find(std::to_string(width) + "x" + std::to_string(height)),
                  std::string::npos)
            << error.what();
    }
}
}  // namespace

TEST(ImageSize, AcceptsOrdinarySizes) {
    EXPECT_NO_THROW(checkImageSize(1, 1, ExitCode::usage));
    EXPECT_NO_THROW(checkImageSize(1920, 1080, ExitCode::usage));
    // The largest side is allowed while the pixel count stays small (65536 pixels, about 1 MiB).
    EXPECT_NO_THROW(checkImageSize(maxImageSide, 1, ExitCode::usage));
    EXPECT_NO_THROW(checkImageSize(1, maxImageSide, ExitCode::usage));
}

TEST(ImageSize, RejectsZeroNegativeAndOversizedSides) {
    expectSizeRejected(0, 100);
    expectSizeRejected(100, 0);
    expectSizeRejected(-1, 100);
    expectSizeRejected(100, -5);
    expectSizeRejected(maxImageSide + 1, 1);
    expectSizeRejected(1, maxImageSide + 1);
    expectSizeRejected(1LL << 40, 1LL << 40);  // would overflow 32-bit arithmetic
}

TEST(ImageSize, RejectsSizeNeedingMoreMemoryThanTheMachineHas) {
    // 65536 x 65536 pixels at 12 + 3 + 3 bytes each need 65536^2 * 18 = 7.7e10 bytes (72 GiB).
    const double needed = 65536.0 * 65536.0 * 18.0;
    const double available = availableMemoryBytes();
    if (available >= needed) {
        GTEST_SKIP() << "this machine has " << available << " bytes, enough for the largest allowed image";
    }
    try {
        checkImageSize(maxImageSide, maxImageSide, ExitCode::usage);
        ADD_FAILURE() << "no error for 65536x65536";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::usage);
        const std::string message = error.what();
        EXPECT_NE(message.find("needs"), std::string::npos) << message;
        EXPECT_NE(message.find("GiB"), std::string::npos) << message;
        EXPECT_NE(message.find("65536x65536"), std::string::npos) << message;
    }
}
