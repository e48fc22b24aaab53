// BMP textures as other viewers open them (issue 16): 40-, 52-, 56-, 108- and 124-byte info headers,
// bitfield masks at 16 and 32 bits (BI_BITFIELDS and BI_ALPHABITFIELDS), bottom-up and top-down
// rows. Each test writes its BMP itself, byte by byte from Microsoft's layout, decodes it with
// decodeTextureFile and compares every texel with the value its bits give.

#include "tessera/io/BmpHeader.hpp"
#include "tessera/io/TextureFile.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using namespace tessera;
namespace fs = std::filesystem;

void put16(std::string& out, std::uint32_t v) {
    out.push_back(static_cast<char>(v & 0xFF));
    out.push_back(static_cast<char>((v >> 8) & 0xFF));
}
void put32(std::string& out, std::uint32_t v) {
    put16(out, v & 0xFFFF);
    put16(out, v >> 16);
}

// The pixels' masks: red, green, blue, alpha (0: no alpha).
using Masks = std::array<std::uint32_t, 4>;

struct BmpLayout {
    std::uint32_t headerSize;  // 40, 52, 56, 108 or 124
    std::uint32_t compression; // 3: BI_BITFIELDS, 6: BI_ALPHABITFIELDS
    int bitsPerPixel;          // 16 or 32
    bool topDown;              // negative height: rows stored top first
};

// A width x height BMP of `pixels` (packed values, top row first) with `masks`, laid out as
// `layout` says: with a 40-byte header the masks follow it (three, or four with
// BI_ALPHABITFIELDS); the larger headers hold them (V2: three; V3, V4, V5: four).
std::string writeBmp(const BmpLayout& layout, const Masks& masks, int width, int height,
                     const std::vector<std::uint32_t>& pixels) {
    const int bytesPerPixel = layout.bitsPerPixel / 8;
    const int rowBytes = (width * bytesPerPixel + 3) / 4 * 4;
    const std::size_t masksAfterHeader =
        layout.headerSize == 40 ? (layout.compression == 6 ? 16 : 12) : 0;
    const std::uint32_t pixelOffset = 14 + layout.headerSize + static_cast<std::uint32_t>(masksAfterHeader);
    const std::uint32_t fileSize = pixelOffset + static_cast<std::uint32_t>(rowBytes * height);
    std::string out = "BM";
    put32(out, fileSize);
    put32(out, 0);
    put32(out, pixelOffset);
    put32(out, layout.headerSize);
    put32(out, static_cast<std::uint32_t>(width));
    put32(out, static_cast<std::uint32_t>(layout.topDown ? -height : height));
    put16(out, 1);
    put16(out, static_cast<std::uint32_t>(layout.bitsPerPixel));
    put32(out, layout.compression);
    put32(out, static_cast<std::uint32_t>(rowBytes * height));
    put32(out, 2835);  // 72 dpi
    put32(out, 2835);
    put32(out, 0);
    put32(out, 0);
    const std::size_t masksInHeader = layout.headerSize == 52 ? 3 : layout.headerSize > 52 ? 4 : 0;
    for (std::size_t i = 0; i < masksInHeader; ++i) {
        put32(out, masks[i]);
    }
    if (layout.headerSize >= 108) {
        put32(out, 0x73524742);  // LCS_sRGB
        out.resize(14 + layout.headerSize, '\0');  // endpoints, gammas (and V5's intent and profile)
    }
    for (std::size_t i = 0; i < masksAfterHeader / 4; ++i) {
        put32(out, masks[i]);
    }
    EXPECT_EQ(out.size(), pixelOffset);
    for (int row = 0; row < height; ++row) {
        const int y = layout.topDown ? row : height - 1 - row;
        std::string line;
        for (int x = 0; x < width; ++x) {
            const std::uint32_t p = pixels[static_cast<std::size_t>(y * width + x)];
            for (int b = 0; b < bytesPerPixel; ++b) {
                line.push_back(static_cast<char>((p >> (8 * b)) & 0xFF));
            }
        }
        line.resize(static_cast<std::size_t>(rowBytes), '\0');
        out += line;
    }
    return out;
}

// A channel's bits as 8 bits, the usual expansion: the bits repeated from the top
// (5 bits abcde -> abcdeabc), so that 0 stays 0 and all ones become 255.
int expandTo8Bits(std::uint32_t value, int bits) {
    int result = 0;
    for (int filled = 0; filled < 8; filled += bits) {
        result |= static_cast<int>(value) << (8 - bits) >> filled;
    }
    return result & 0xFF;
}

int lowestBit(std::uint32_t mask) {
    int shift = 0;
    while (((mask >> shift) & 1u) == 0) {
        ++shift;
    }
    return shift;
}
int bitCount(std::uint32_t mask) {
    int count = 0;
    for (; mask != 0; mask &= mask - 1) {
        ++count;
    }
    return count;
}

class BmpFile : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        file_ = fs::temp_directory_path() / ("tessera-bmp-" + std::string(info->name()) + "-" +
                                             std::to_string(::getpid()) + ".bmp");
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove(file_, ec);
    }

    // Writes the BMP, decodes it as linear data and checks every channel of every texel.
    void expectDecodesExactly(const BmpLayout& layout, const Masks& masks) {
        const int width = 3;  // odd, so that 16-bit rows carry padding
        const int height = 2;
        std::vector<std::uint32_t> pixels;
        std::uint32_t seed = 0x9E3779B9u;
        const std::uint32_t all = masks[0] | masks[1] | masks[2] | masks[3];
        for (int i = 0; i < width * height; ++i) {
            seed = seed * 1664525u + 1013904223u;  // any bits, but never a pixel of alpha 0
            pixels.push_back((seed & all) | (masks[3] & (masks[3] & ~(masks[3] - 1))));
        }
        pixels[0] = all;  // white, opaque
        pixels[1] = 0u | (masks[3] != 0 ? masks[3] : 0u);  // black
        {
            std::ofstream out(file_, std::ios::binary);
            out << writeBmp(layout, masks, width, height, pixels);
        }
        std::shared_ptr<const TextureImage> image;
        ASSERT_NO_THROW(image = decodeTextureFile(file_.string(), ColorSpace::linear));
        ASSERT_EQ(image->width, width);
        ASSERT_EQ(image->height, height);
        const int channels = masks[3] != 0 ? 4 : 3;
        ASSERT_EQ(image->channels, channels);
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
                const std::uint32_t p = pixels[static_cast<std::size_t>(y * width + x)];
                for (int c = 0; c < channels; ++c) {
                    const std::uint32_t mask = masks[static_cast<std::size_t>(c)];
                    const int expected = expandTo8Bits((p & mask) >> lowestBit(mask), bitCount(mask));
                    EXPECT_EQ(image->texel(x, y)[c], static_cast<float>(expected) / 255.0f)
                        << "texel (" << x << ", " << y << ") channel " << c;
                }
            }
        }
    }

    fs::path file_;
};

constexpr Masks rgb565{0xF800, 0x07E0, 0x001F, 0};
constexpr Masks argb1555{0x7C00, 0x03E0, 0x001F, 0x8000};
constexpr Masks rgb444Alpha4{0x0F00, 0x00F0, 0x000F, 0xF000};
// 32 bits in an order no default has: alpha low, then blue, green, red.
constexpr Masks rgba8888{0xFF000000u, 0x00FF0000u, 0x0000FF00u, 0x000000FFu};
constexpr Masks xrgb8888{0x00FF0000u, 0x0000FF00u, 0x000000FFu, 0};

TEST_F(BmpFile, FortyByteHeaderWithBitfieldMasksAfterIt) {
    expectDecodesExactly({40, 3, 16, false}, rgb565);
    expectDecodesExactly({40, 3, 32, false}, xrgb8888);
    expectDecodesExactly({40, 3, 16, true}, rgb565);
}

TEST_F(BmpFile, FortyByteHeaderWithAlphaBitfields) {
    expectDecodesExactly({40, 6, 16, false}, argb1555);
    expectDecodesExactly({40, 6, 32, true}, rgba8888);
}

TEST_F(BmpFile, FiftyTwoByteV2HeaderWithItsThreeMasks) {
    expectDecodesExactly({52, 3, 16, false}, rgb565);
    expectDecodesExactly({52, 3, 32, true}, xrgb8888);
}

// Photoshop's 16-bit BMPs: stb_image alone reads the pixels after the header as masks here.
TEST_F(BmpFile, FiftySixByteV3HeaderWithFourMasksAsPhotoshopWritesIt) {
    expectDecodesExactly({56, 3, 16, false}, rgb565);
    expectDecodesExactly({56, 3, 16, false}, argb1555);
    expectDecodesExactly({56, 3, 16, true}, rgb444Alpha4);
    expectDecodesExactly({56, 3, 32, false}, rgba8888);
    expectDecodesExactly({56, 6, 32, true}, rgba8888);
}

TEST_F(BmpFile, V4AndV5HeadersWithMasks) {
    for (const std::uint32_t header : {108u, 124u}) {
        expectDecodesExactly({header, 3, 16, false}, rgb565);
        expectDecodesExactly({header, 3, 16, true}, argb1555);
        expectDecodesExactly({header, 3, 32, false}, rgba8888);
    }
}

TEST(BmpHeader, LeavesOtherFilesAsTheyAre) {
    std::string png = "\x89PNG\r\n\x1a\n and more";
    EXPECT_FALSE(widenBmpMaskHeader(png));
    EXPECT_EQ(png, "\x89PNG\r\n\x1a\n and more");
    std::string shortBmp = "BM\x10";
    EXPECT_FALSE(widenBmpMaskHeader(shortBmp));
    std::string v4 = writeBmp({108, 3, 16, false}, rgb565, 1, 1, {0xF800});
    const std::string before = v4;
    EXPECT_FALSE(widenBmpMaskHeader(v4));
    EXPECT_EQ(v4, before);
    std::string v3 = writeBmp({56, 3, 16, false}, rgb565, 1, 1, {0xF800});
    EXPECT_TRUE(widenBmpMaskHeader(v3));
    EXPECT_EQ(v3.size(), 14u + 108u + 4u);  // one pixel, its row padded to 4 bytes
}

}  // namespace
