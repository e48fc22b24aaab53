#pragma once

#include "tessera/core/Error.hpp"

#include <glm/vec3.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace tessera {

// A width x height grid of linear RGB floats, top row first.
class Image {
public:
    Image() = default;
    Image(int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    glm::vec3& at(int x, int y) { return pixels_[index(x, y)]; }
    const glm::vec3& at(int x, int y) const { return pixels_[index(x, y)]; }

private:
    std::size_t index(int x, int y) const {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
    }
    int width_ = 0;
    int height_ = 0;
    std::vector<glm::vec3> pixels_;
};

// The number of pixels whose floats differ in any channel (an exact comparison; images of one size).
std::size_t countDifferentPixels(const Image& a, const Image& b);

// The most pixels along either side of an image.
constexpr int maxImageSide = 65536;

// The bytes a rendered pixel takes until its file is written: the float image (12), the 8-bit copy
// an encoder makes (3) and the encoded file, at worst as large again (3).
constexpr double imageBytesPerPixel = sizeof(glm::vec3) + 3.0 + 3.0;

// Throws Error with `code` when a side is outside [1, maxImageSide] or when the buffers a render of
// this size needs (imageBytesPerPixel) exceed the memory the machine has available, saying how much
// it would need.
void checkImageSize(long long width, long long height, ExitCode code);

// sRGB transfer function (IEC 61966-2-1) and its inverse, on [0, 1].
float linearToSrgb(float linear);
float srgbToLinear(float encoded);

}  // namespace tessera
