#include "tessera/core/Image.hpp"

#include "tessera/core/Memory.hpp"

#include <algorithm>
#include <cmath>

namespace tessera {

Image::Image(int width, int height)
    : width_(width), height_(height),
      pixels_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), glm::vec3(0.0f)) {}

Image Image::unfilled(int width, int height) {
    Image image;
    image.width_ = width;
    image.height_ = height;
    image.pixels_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    return image;
}

std::size_t countDifferentPixels(const Image& a, const Image& b) {
    std::size_t different = 0;
    for (int y = 0; y < a.height(); ++y) {
        for (int x = 0; x < a.width(); ++x) {
            const glm::vec3& p = a.at(x, y);
            const glm::vec3& q = b.at(x, y);
            if (!(p.x == q.x && p.y == q.y && p.z == q.z)) {
                ++different;
            }
        }
    }
    return different;
}

float linearToSrgb(float linear) {
    const float c = std::clamp(linear, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

float srgbToLinear(float encoded) {
    const float c = std::clamp(encoded, 0.0f, 1.0f);
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}


void checkImageSize(long long width, long long height, ExitCode code) {
    const double pixels = static_cast<double>(width) * static_cast<double>(height);
    const double needed = pixels * imageBytesPerPixel;
    if (width < 1 || height < 1 || width > maxImageSide || height > maxImageSide) {
        const std::string need = width > 0 && height > 0 ? " (it would need " + humanBytes(needed) + " of memory)" : "";
        throw Error(code, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                              " is out of range: each side must be in [1, " + std::to_string(maxImageSide) + "]" + need);
    }
    const double available = availableMemoryBytes();
    if (available > 0.0 && needed > available) {
        throw Error(code, "image size " + std::to_string(width) + "x" + std::to_string(height) + " needs " +
                              humanBytes(needed) + " of memory; this machine has " + humanBytes(available) +
                              " available");
    }
}

}  // namespace tessera
