#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <memory>
#include <vector>

namespace tessera {

// A value as a function of surface coordinates: a color (linear RGB) for color maps, or data
// (roughness, occlusion, height, a tangent-space normal, opacity) in its first channel or all three.
// One abstraction for every source: constant, procedural and image.
class Texture {
public:
    virtual ~Texture() = default;
    virtual glm::vec3 evaluate(const glm::vec2& uv) const = 0;
    // The opacity a cut-out reads: an image's alpha channel where it has one, else its first channel.
    virtual float opacity(const glm::vec2& uv) const { return evaluate(uv).x; }
    // The value averaged over a footprint `uvWidth` across (in uv units) around uv: an image looks it
    // up trilinearly in its mip-map (MipMap); the procedural textures are not filtered and return
    // evaluate(uv). A footprint no wider than a texel (0 included) gives exactly evaluate(uv).
    virtual glm::vec3 filtered(const glm::vec2& uv, float /*uvWidth*/) const { return evaluate(uv); }
    virtual float filteredOpacity(const glm::vec2& uv, float /*uvWidth*/) const { return opacity(uv); }
    // The uv step across which the texture changes appreciably (one texel of an image), for the finite
    // differences of a bump map.
    virtual glm::vec2 featureSize() const = 0;
    // The same for lookups filtered over `uvWidth`: one texel of the level they read, so that a bump
    // map's differences span what its filtered lookups can tell apart; featureSize() where the
    // footprint is no wider than a texel, and for textures that are not filtered.
    virtual glm::vec2 filteredFeatureSize(float /*uvWidth*/) const { return featureSize(); }
};

// The feature size of the procedural patterns, as a fraction of their period (a checkerboard square,
// a stripe pair): the finite-difference step of a bump map, and so the width of the ridges it raises
// at the pattern's edges, which are steps.
constexpr float proceduralFeatureFraction = 1.0f / 16.0f;

class ConstantTexture final : public Texture {
public:
    explicit ConstantTexture(const glm::vec3& color) : color_(color) {}
    glm::vec3 evaluate(const glm::vec2&) const override { return color_; }
    glm::vec2 featureSize() const override { return glm::vec2(1.0f); }  // any step: the value is flat

private:
    glm::vec3 color_;
};

// Squares of two colors: `scale` squares per unit of u and of v. Correct for negative uv (the report's
// version mirrors around zero because it takes abs of a truncated modulus).
class CheckerboardTexture final : public Texture {
public:
    CheckerboardTexture(float scale, const glm::vec3& even, const glm::vec3& odd)
        : scale_(scale), even_(even), odd_(odd) {}
    glm::vec3 evaluate(const glm::vec2& uv) const override;
    glm::vec2 featureSize() const override;

private:
    float scale_;
    glm::vec3 even_;
    glm::vec3 odd_;
};

// Parallel stripes of two colors across u (or v): `scale` pairs of stripes per unit, each pair an
// `even` stripe of width `fraction` / scale followed by an `odd` one.
class StripesTexture final : public Texture {
public:
    enum class Axis { u, v };
    StripesTexture(float scale, float fraction, Axis axis, const glm::vec3& even, const glm::vec3& odd)
        : scale_(scale), fraction_(fraction), axis_(axis), even_(even), odd_(odd) {}
    glm::vec3 evaluate(const glm::vec2& uv) const override;
    glm::vec2 featureSize() const override;

private:
    float scale_;
    float fraction_;
    Axis axis_;
    glm::vec3 even_;
    glm::vec3 odd_;
};

// How an image file's values are turned into the linear values shading uses.
enum class ColorSpace {
    srgb,    // color maps (diffuse, specular): 8- and 16-bit values are decoded from sRGB
    linear,  // data maps (roughness, occlusion, normal, bump, opacity), and HDR files always
};

// Decoded texels: width x height, 1 to 4 channels of linear floats, top row first. Shared by every
// texture that samples the same file in the same color space.
struct TextureImage {
    int width = 0;
    int height = 0;
    int channels = 0;  // 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA
    std::vector<float> texels;

    std::size_t memoryBytes() const { return texels.capacity() * sizeof(float); }
    const float* texel(int x, int y) const {
        return texels.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                                static_cast<std::size_t>(x)) *
                                   static_cast<std::size_t>(channels);
    }
};

enum class WrapMode {
    repeat,  // the image tiles the uv plane (the default)
    clamp,   // uv outside [0, 1] take the nearest edge texel (MTL -clamp on)
};

// Where an image lies in uv: the lookup is at uv * scale + offset (MTL -s and -o).
struct TextureMapping {
    glm::vec2 scale{1.0f};
    glm::vec2 offset{0.0f};
    WrapMode wrap = WrapMode::repeat;
};

class MipMap;

// An image sampled with bilinear filtering (evaluate), or trilinear filtering over its mip-map
// (filtered). Texel (x, y) of every level has its center at u = (x + 0.5) / width,
// v = 1 - (y + 0.5) / height: v runs up the image, as in OBJ files and OpenGL, so that row 0 (the top
// of the file) is at v = 1.
class ImageTexture final : public Texture {
public:
    // Contract: `image` is non-null and has at least one texel. Builds the image's mip-map.
    ImageTexture(std::shared_ptr<const TextureImage> image, const TextureMapping& mapping);
    // Shares a mip-map already built (one per decoded image, however many maps use it).
    // Contract: `pyramid` is non-null.
    ImageTexture(std::shared_ptr<const MipMap> pyramid, const TextureMapping& mapping);

    glm::vec3 evaluate(const glm::vec2& uv) const override;
    float opacity(const glm::vec2& uv) const override;
    glm::vec3 filtered(const glm::vec2& uv, float uvWidth) const override;
    float filteredOpacity(const glm::vec2& uv, float uvWidth) const override;
    glm::vec2 featureSize() const override;
    glm::vec2 filteredFeatureSize(float uvWidth) const override;
    const TextureImage& image() const;
    const MipMap& pyramid() const { return *pyramid_; }
    const TextureMapping& mapping() const { return mapping_; }

    // The mip-map level a footprint `uvWidth` across (in the texture's uv, before its mapping) calls
    // for: lambda = log2(uvWidth sqrt(W |scale_u| H |scale_v|)), the footprint's width in texels of
    // level 0, the geometric mean of its texel counts along u and v (the texel density of the Delta
    // term of Akenine-Moller et al. 2019, "Texture Level of Detail Strategies for Real-Time Ray
    // Tracing", Ray Tracing Gems ch. 20). Unclamped: below 0 is magnification.
    float level(float uvWidth) const;

    // All channels of the bilinear sample at uv of level 0, in `out` (image().channels values).
    void sample(const glm::vec2& uv, float* out) const;
    // All channels of the trilinear sample at uv for a footprint `uvWidth` across: the bilinear
    // samples of the two levels around level(uvWidth), blended by its fraction; level 0 alone where
    // level(uvWidth) <= 0 (or is not a number), the 1 x 1 level past the last.
    void sampleFiltered(const glm::vec2& uv, float uvWidth, float* out) const;

private:
    std::shared_ptr<const MipMap> pyramid_;
    TextureMapping mapping_;
    double texelDensity_;  // sqrt(W |scale_u| H |scale_v|) of level 0, once rather than per lookup (level)
};

}  // namespace tessera
