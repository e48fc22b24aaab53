// tessera_texgen: writes the project's own textures (textures/README.md) into a folder, the same
// bytes on every run: a tileable brick wall as a matching set of albedo (sRGB), height, normal
// (tangent space, OpenGL +Y), roughness and ambient-occlusion maps (linear), and a cut-out mask of
// round holes for opacity maps. Random variation comes from the project's PCG32, seeded per brick
// and per texel, so nothing depends on the machine or the run.
//
// Usage: tessera_texgen OUTPUT_FOLDER

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/io/ImageFile.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

namespace {

using tessera::Image;
using tessera::PixelEncoding;
using tessera::Random;

constexpr int size = 256;        // texels per side; every pattern below tiles at this size
constexpr int brickWidth = 64;   // 4 bricks per row
constexpr int brickHeight = 32;  // 8 rows, every other one shifted by half a brick
constexpr float mortar = 3.0f;   // mortar half-width between bricks, in texels
constexpr float bevel = 5.0f;    // width of the rounded brick edge, in texels
constexpr std::uint64_t brickSeed = 1;
constexpr std::uint64_t grainSeed = 2;

struct BrickTexel {
    int brickX;      // which brick (row-relative column), for per-brick color
    int brickY;
    float edge;      // texels to the nearest mortar line (negative inside the mortar)
};

BrickTexel brickAt(int x, int y) {
    const int row = y / brickHeight;
    const int shifted = (x + (row % 2 == 1 ? brickWidth / 2 : 0)) % size;
    const int column = shifted / brickWidth;
    const float inX = static_cast<float>(shifted % brickWidth) + 0.5f;
    const float inY = static_cast<float>(y % brickHeight) + 0.5f;
    const float toSide = std::min(inX, static_cast<float>(brickWidth) - inX);
    const float toTop = std::min(inY, static_cast<float>(brickHeight) - inY);
    return {column, row, std::min(toSide, toTop) - mortar};
}

float smoothstep(float edge0, float edge1, float x) {
    const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

// Fine grain in [0, 1), one value per texel.
float grain(int x, int y) {
    return Random::forPixel(grainSeed, x, y).nextFloat();
}

// Height in [0, 1]: mortar at 0, brick faces at 0.85 to 1 with rounded edges and a little grain.
float heightAt(int x, int y) {
    const BrickTexel b = brickAt(x, y);
    const float face = smoothstep(0.0f, bevel, b.edge);
    return face * (0.9f + 0.1f * grain(x, y)) + (1.0f - face) * 0.1f * grain(x, y);
}

Image makeAlbedo() {
    Image image(size, size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const BrickTexel b = brickAt(x, y);
            Random brick = Random::forPixel(brickSeed, b.brickX, b.brickY);
            // Linear reflectances of fired clay, varied per brick; light gray mortar.
            const float shade = 0.75f + 0.5f * brick.nextFloat();
            const glm::vec3 clay = glm::vec3(0.42f, 0.13f, 0.07f) * shade + glm::vec3(0.03f, 0.02f, 0.0f) * brick.nextFloat();
            const glm::vec3 lime(0.34f, 0.32f, 0.28f);
            const float face = smoothstep(-1.0f, 1.0f, b.edge);
            const float speckle = 0.9f + 0.2f * grain(x, y);
            image.at(x, y) = glm::clamp((face * clay + (1.0f - face) * lime) * speckle, 0.0f, 1.0f);
        }
    }
    return image;
}

Image makeHeight() {
    Image image(size, size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            image.at(x, y) = glm::vec3(heightAt(x, y));
        }
    }
    return image;
}

// The tangent-space normal of the height field at `strength` texel widths per unit of height:
// central differences with wrap-around; +x to the right, +y up the image (OpenGL), stored (n + 1) / 2.
Image makeNormal(float strength) {
    Image image(size, size);
    const auto h = [](int x, int y) { return heightAt((x + size) % size, (y + size) % size); };
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float dx = 0.5f * (h(x + 1, y) - h(x - 1, y)) * strength;
            const float dUp = 0.5f * (h(x, y - 1) - h(x, y + 1)) * strength;  // rows run down, v up
            const glm::vec3 n = glm::normalize(glm::vec3(-dx, -dUp, 1.0f));
            image.at(x, y) = 0.5f * n + 0.5f;
        }
    }
    return image;
}

Image makeRoughness() {
    Image image(size, size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float face = smoothstep(0.0f, bevel, brickAt(x, y).edge);
            image.at(x, y) = glm::vec3(face * (0.45f + 0.2f * grain(x, y)) + (1.0f - face) * 0.95f);
        }
    }
    return image;
}

Image makeAmbientOcclusion() {
    Image image(size, size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            image.at(x, y) = glm::vec3(0.35f + 0.65f * smoothstep(-mortar, 2.0f * bevel, brickAt(x, y).edge));
        }
    }
    return image;
}

// Opacity 1 except in a 4 x 4 grid of round holes of radius 20 texels (antialiased over one texel).
Image makeHoles() {
    Image image(size, size);
    constexpr int cell = size / 4;
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float cx = static_cast<float>(x % cell) + 0.5f - 0.5f * cell;
            const float cy = static_cast<float>(y % cell) + 0.5f - 0.5f * cell;
            image.at(x, y) = glm::vec3(std::clamp(std::sqrt(cx * cx + cy * cy) - 20.0f + 0.5f, 0.0f, 1.0f));
        }
    }
    return image;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: tessera_texgen OUTPUT_FOLDER\n";
        return static_cast<int>(tessera::ExitCode::usage);
    }
    const std::filesystem::path folder = argv[1];
    try {
        const auto write = [&](const Image& image, const char* name, PixelEncoding encoding) {
            const std::string path = (folder / name).string();
            tessera::writeImage(image, path, encoding);
            std::cout << "wrote " << path << "\n";
        };
        write(makeAlbedo(), "brick_albedo.png", PixelEncoding::srgb);
        write(makeHeight(), "brick_height.png", PixelEncoding::linear);
        write(makeNormal(8.0f), "brick_normal.png", PixelEncoding::linear);
        write(makeRoughness(), "brick_roughness.png", PixelEncoding::linear);
        write(makeAmbientOcclusion(), "brick_ao.png", PixelEncoding::linear);
        write(makeHoles(), "holes_opacity.png", PixelEncoding::linear);
    } catch (const tessera::Error& error) {
        std::cerr << "tessera_texgen: error: " << error.what() << "\n";
        return static_cast<int>(error.code());
    }
    return 0;
}
