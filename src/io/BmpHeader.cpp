#include "tessera/io/BmpHeader.hpp"

#include <array>
#include <cstdint>

namespace tessera {

namespace {

// Offsets in a BMP file (Microsoft, "Bitmap Header Types"): the 14-byte BITMAPFILEHEADER, then the
// info header, whose first 40 bytes are the same in every version from BITMAPINFOHEADER on.
constexpr std::size_t fileSizeAt = 2;
constexpr std::size_t pixelOffsetAt = 10;
constexpr std::size_t infoHeaderAt = 14;
constexpr std::size_t compressionAt = infoHeaderAt + 16;
constexpr std::size_t masksAt = infoHeaderAt + 40;  // V2/V3 keep the masks here, as V4 does
constexpr std::uint32_t v4HeaderSize = 108;

constexpr std::uint32_t biBitfields = 3;
constexpr std::uint32_t biAlphaBitfields = 6;

std::uint32_t read32(const std::string& bytes, std::size_t at) {
    std::uint32_t value = 0;
    for (std::size_t i = 0; i < 4; ++i) {
        value |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
    }
    return value;
}

void write32(std::string& bytes, std::size_t at, std::uint32_t value) {
    for (std::size_t i = 0; i < 4; ++i) {
        bytes[at + i] = static_cast<char>((value >> (8 * i)) & 0xFFu);
    }
}

}  // namespace

bool widenBmpMaskHeader(std::string& bytes) {
    if (bytes.size() < masksAt || bytes[0] != 'B' || bytes[1] != 'M') {
        return false;
    }
    const std::uint32_t headerSize = read32(bytes, infoHeaderAt);
    const std::uint32_t compression = read32(bytes, compressionAt);
    if (compression != biBitfields && compression != biAlphaBitfields) {
        return false;
    }
    // The bytes the masks take after the first 40 of the info header, and how many masks there are.
    std::size_t maskBytes = 0;
    std::size_t maskCount = 0;
    if (headerSize == 52 || headerSize == 56) {
        maskBytes = headerSize - 40;
        maskCount = maskBytes / 4;
    } else if (headerSize == 40 && compression == biAlphaBitfields) {
        maskBytes = 16;  // the four masks follow the header
        maskCount = 4;
    } else {
        return false;  // 40 with BI_BITFIELDS, 108 and 124: stb_image reads them right
    }
    const std::uint32_t pixelOffset = read32(bytes, pixelOffsetAt);
    if (bytes.size() < masksAt + maskBytes || pixelOffset < masksAt + maskBytes) {
        return false;  // too short or inconsistent: stb_image will say what is wrong
    }
    std::array<std::uint32_t, 4> masks{};  // red, green, blue, alpha; no alpha mask: 0
    for (std::size_t i = 0; i < maskCount; ++i) {
        masks[i] = read32(bytes, masksAt + 4 * i);
    }
    const std::size_t grown = infoHeaderAt + v4HeaderSize - (masksAt + maskBytes);
    std::string widened = bytes.substr(0, masksAt);
    widened.resize(infoHeaderAt + v4HeaderSize, '\0');  // the colour-space fields stay zero
    for (std::size_t i = 0; i < 4; ++i) {
        write32(widened, masksAt + 4 * i, masks[i]);
    }
    widened.append(bytes, masksAt + maskBytes, std::string::npos);
    write32(widened, infoHeaderAt, v4HeaderSize);
    write32(widened, compressionAt, biBitfields);
    write32(widened, pixelOffsetAt, pixelOffset + static_cast<std::uint32_t>(grown));
    write32(widened, fileSizeAt, static_cast<std::uint32_t>(widened.size()));
    bytes = std::move(widened);
    return true;
}

}  // namespace tessera
