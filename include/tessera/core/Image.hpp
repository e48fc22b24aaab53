#pragma once

#include "tessera/core/Error.hpp"
#include "tessera/core/HugePages.hpp"

#include <glm/vec3.hpp>

#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace tessera {

// A width x height grid of linear RGB floats, top row first.
class Image {
public:
    Image() = default;
    // Every pixel black.
    Image(int width, int height);
    // The pixels left unset, for a caller that writes every one of them before any is read (a
    // render of every tile): no zero fill of a buffer about to be overwritten.
    static Image unfilled(int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    glm::vec3& at(int x, int y) { return pixels_[index(x, y)]; }
    const glm::vec3& at(int x, int y) const { return pixels_[index(x, y)]; }

private:
    std::size_t index(int x, int y) const {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
    }
    // Constructs without arguments by default-initialization, which leaves a glm::vec3 unset, where
    // std::allocator value-initializes (zeroes) it; takes the pixels of a large image on huge pages
    // (allocateHugePageBuffer), whose first touches, by the render's tiles, are then a few faults
    // and not one per 4 KiB.
    template <class T>
    struct DefaultInitAllocator : std::allocator<T> {
        template <class U>
        struct rebind {
            using other = DefaultInitAllocator<U>;
        };
        DefaultInitAllocator() = default;
        template <class U>
        DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
        T* allocate(std::size_t n) { return static_cast<T*>(allocateHugePageBuffer(n * sizeof(T))); }
        void deallocate(T* p, std::size_t n) noexcept { releaseHugePageBuffer(p, n * sizeof(T)); }
        template <class U, class... Args>
        void construct(U* p, Args&&... args) {
            ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
        }
        template <class U>
        void construct(U* p) noexcept {
            ::new (static_cast<void*>(p)) U;
        }
    };

    int width_ = 0;
    int height_ = 0;
    std::vector<glm::vec3, DefaultInitAllocator<glm::vec3>> pixels_;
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
