#include "tessera/appearance/Texture.hpp"

#include "tessera/appearance/MipMap.hpp"
#include "tessera/appearance/TexelSpan.hpp"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace tessera {

glm::vec3 CheckerboardTexture::evaluate(const glm::vec2& uv) const {
    // Square indices in double so that large uv keep their integer part. The index is a whole
    // number, so index - 2 floor(index / 2) is exactly 0 (even) or 1 (odd, for -1 as for +1), with
    // every step exact: what fmod(index, 2) == 0 says, without fmod's loop (NaN and infinite uv
    // give NaN, odd, as fmod does).
    const double index = std::floor(static_cast<double>(scale_) * uv.x) +
                         std::floor(static_cast<double>(scale_) * uv.y);
    return index - 2.0 * std::floor(index * 0.5) == 0.0 ? even_ : odd_;
}

glm::vec2 CheckerboardTexture::featureSize() const {
    return glm::vec2(proceduralFeatureFraction / scale_);
}

glm::vec3 StripesTexture::evaluate(const glm::vec2& uv) const {
    const double x = static_cast<double>(scale_) * (axis_ == Axis::u ? uv.x : uv.y);
    return x - std::floor(x) < static_cast<double>(fraction_) ? even_ : odd_;
}

glm::vec2 StripesTexture::featureSize() const {
    return glm::vec2(proceduralFeatureFraction / scale_);
}

namespace {

// sqrt(W |scale_u| H |scale_v|): level 0's texels per uv unit, the geometric mean of both axes'.
double texelDensityOf(const TextureImage& image, const TextureMapping& mapping) {
    return std::sqrt(static_cast<double>(image.width) * std::fabs(mapping.scale.x) * static_cast<double>(image.height) *
                     std::fabs(mapping.scale.y));
}

}  // namespace

ImageTexture::ImageTexture(std::shared_ptr<const TextureImage> image, const TextureMapping& mapping)
    : pyramid_(std::make_shared<const MipMap>(std::move(image))),
      mapping_(mapping),
      texelDensity_(texelDensityOf(pyramid_->level(0), mapping)) {}

ImageTexture::ImageTexture(std::shared_ptr<const MipMap> pyramid, const TextureMapping& mapping)
    : pyramid_(std::move(pyramid)), mapping_(mapping), texelDensity_(texelDensityOf(pyramid_->level(0), mapping)) {}

const TextureImage& ImageTexture::image() const {
    return pyramid_->level(0);
}

namespace {

// The bilinear sample of one level at the mapped coordinates (u, v), for an image of `Channels`
// channels: a loop of known length, unrolled, where a loop over image.channels paid the
// vectorizer's set-up (aliasing checks, a remainder loop) for 1 to 4 values; computed in a local
// array, which `out` cannot alias, then stored. The same float operations per channel, so the same
// values bit for bit.
template <int Channels>
void sampleLevelOf(const TextureImage& image, double u, double v, WrapMode wrap, float* out) {
    const TexelSpan x = texelSpan(u * image.width, image.width, wrap);
    const TexelSpan y = texelSpan((1.0 - v) * image.height, image.height, wrap);
    const float* t00 = image.texel(x.first, y.first);
    const float* t10 = image.texel(x.second, y.first);
    const float* t01 = image.texel(x.first, y.second);
    const float* t11 = image.texel(x.second, y.second);
    float value[Channels];
    for (int c = 0; c < Channels; ++c) {
        const float top = t00[c] + x.weight * (t10[c] - t00[c]);
        const float bottom = t01[c] + x.weight * (t11[c] - t01[c]);
        value[c] = top + y.weight * (bottom - top);
    }
    std::copy(value, value + Channels, out);
}

// The trilinear sample of a footprint at level `lambda` > 0 (ImageTexture::sampleFiltered).
template <int Channels>
void sampleFilteredOf(const MipMap& pyramid, double u, double v, WrapMode wrap, float lambda, float* out) {
    const int last = pyramid.levelCount() - 1;
    if (!(lambda < static_cast<float>(last))) {
        sampleLevelOf<Channels>(pyramid.level(last), u, v, wrap, out);
        return;
    }
    const int fine = static_cast<int>(lambda);
    const float weight = lambda - static_cast<float>(fine);
    sampleLevelOf<Channels>(pyramid.level(fine), u, v, wrap, out);
    if (weight > 0.0f) {
        float coarse[Channels];
        sampleLevelOf<Channels>(pyramid.level(fine + 1), u, v, wrap, coarse);
        for (int c = 0; c < Channels; ++c) {
            out[c] += weight * (coarse[c] - out[c]);
        }
    }
}

// Calls `f` with the channel count (1 to 4, TextureImage) as a compile-time constant.
template <typename F>
void withChannels(int channels, F&& f) {
    switch (channels) {
        case 1: f(std::integral_constant<int, 1>{}); break;
        case 2: f(std::integral_constant<int, 2>{}); break;
        case 3: f(std::integral_constant<int, 3>{}); break;
        default: f(std::integral_constant<int, 4>{}); break;
    }
}

glm::vec3 colorOf(const float* value, int channels) {
    return channels >= 3 ? glm::vec3(value[0], value[1], value[2]) : glm::vec3(value[0]);
}

float opacityOf(const float* value, int channels) {
    return channels == 2 || channels == 4 ? value[channels - 1] : value[0];
}

}  // namespace

void ImageTexture::sample(const glm::vec2& uv, float* out) const {
    const double u = static_cast<double>(uv.x) * mapping_.scale.x + mapping_.offset.x;
    const double v = static_cast<double>(uv.y) * mapping_.scale.y + mapping_.offset.y;
    const TextureImage& image = this->image();
    withChannels(image.channels, [&](auto channels) {
        sampleLevelOf<decltype(channels)::value>(image, u, v, mapping_.wrap, out);
    });
}

float ImageTexture::level(float uvWidth) const {
    return static_cast<float>(std::log2(static_cast<double>(uvWidth) * texelDensity_));
}

void ImageTexture::sampleFiltered(const glm::vec2& uv, float uvWidth, float* out) const {
    // A footprint of 0 (every lookup of a bilinear render: Renderer passes 0), below 0 or not a
    // number has a level below 0 or not a number as well: the bilinear lookup, without level()'s log2.
    if (!(uvWidth > 0.0f)) {
        sample(uv, out);
        return;
    }
    const float lambda = level(uvWidth);
    if (!(lambda > 0.0f)) {
        sample(uv, out);  // magnified, or a point: exactly the bilinear lookup of the image
        return;
    }
    const double u = static_cast<double>(uv.x) * mapping_.scale.x + mapping_.offset.x;
    const double v = static_cast<double>(uv.y) * mapping_.scale.y + mapping_.offset.y;
    withChannels(image().channels, [&](auto channels) {
        sampleFilteredOf<decltype(channels)::value>(*pyramid_, u, v, mapping_.wrap, lambda, out);
    });
}

glm::vec3 ImageTexture::evaluate(const glm::vec2& uv) const {
    float value[4];
    sample(uv, value);
    return colorOf(value, image().channels);
}

float ImageTexture::opacity(const glm::vec2& uv) const {
    float value[4];
    sample(uv, value);
    return opacityOf(value, image().channels);
}

glm::vec3 ImageTexture::filtered(const glm::vec2& uv, float uvWidth) const {
    float value[4];
    sampleFiltered(uv, uvWidth, value);
    return colorOf(value, image().channels);
}

float ImageTexture::filteredOpacity(const glm::vec2& uv, float uvWidth) const {
    float value[4];
    sampleFiltered(uv, uvWidth, value);
    return opacityOf(value, image().channels);
}

glm::vec2 ImageTexture::featureSize() const {
    return {1.0f / (static_cast<float>(image().width) * std::fabs(mapping_.scale.x)),
            1.0f / (static_cast<float>(image().height) * std::fabs(mapping_.scale.y))};
}

glm::vec2 ImageTexture::filteredFeatureSize(float uvWidth) const {
    if (!(uvWidth > 0.0f)) {
        return featureSize();  // as sampleFiltered: no level to compute
    }
    const float lambda = level(uvWidth);
    if (!(lambda > 0.0f)) {
        return featureSize();
    }
    const float coarsest = static_cast<float>(pyramid_->levelCount() - 1);
    return featureSize() * std::exp2(std::min(lambda, coarsest));
}

}  // namespace tessera
