#pragma once

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace tessera {

// Images into files: PNG (stb_image_write), binary PPM and PFM, chosen by the path's extension.

enum class ImageFormat { png, ppm, pfm };

// How 8-bit formats quantize: sRGB for colors (radiance, albedo), linear for data (normals, depth).
// PFM always stores the floats as they are.
enum class PixelEncoding { srgb, linear };

// The format named by the path's extension (.png, .ppm, .pfm; any letter case); a usage error otherwise.
ImageFormat imageFormatFromPath(const std::string& path);

// Checks that an output file can be created at `path` (a known extension, its folder exists and is
// writable, and it is not a folder) before any work is spent on it; throws Error with `code` otherwise.
void checkOutputWritable(const std::string& path, ExitCode code);

// The bytes of the image's file in `format`, for a caller that writes them itself (a PendingFile).
std::vector<std::uint8_t> encodeImage(const Image& image, ImageFormat format, PixelEncoding encoding);

// Writes the image in the format its extension names. The file is written under a temporary name in
// the same folder and renamed into place, so a failure never leaves a partial file at `path`.
// Throws Error on failure.
void writeImage(const Image& image, const std::string& path, PixelEncoding encoding);

}  // namespace tessera
