#pragma once

#include <string>

namespace tessera {

// Fixes up the BMP headers stb_image misreads, so that every valid BMP decodes (issue 16, "Images
// that other viewers open"). stb_image reads 40-, 108- and 124-byte info headers right, but with
// bitfield masks (16- and 32-bit pixels) it takes the masks of a 56-byte BITMAPV3INFOHEADER (what
// Photoshop writes) from the 12 bytes after the header, which are pixels; it refuses the 52-byte
// BITMAPV2INFOHEADER; and it refuses BI_ALPHABITFIELDS (compression 6: four masks, alpha included).
// Each of these is rewritten as the same image with a 108-byte BITMAPV4HEADER (the masks where V4
// keeps them, colour-space fields zero, compression BI_BITFIELDS), which stb_image reads right; the
// pixels and any colour table move with the pixel offset. Returns whether `bytes` was rewritten;
// anything else (other BMPs, other formats, files too short to hold the header) is left as it is,
// for stb_image to decode or reject.
bool widenBmpMaskHeader(std::string& bytes);

}  // namespace tessera
