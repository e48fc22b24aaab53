#include "tessera/appearance/Texture.hpp"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>

namespace tessera {

glm::vec3 CheckerboardTexture::evaluate(const glm::vec2& uv) const {
    // Square indices in double so that large uv keep their integer part; fmod keeps the sign, so
    // both +1 and -1 mean odd.
    const double index = std::floor(static_cast<double>(scale_) * uv.x) +
                         std::floor(static_cast<double>(scale_) * uv.y);
    return std::fmod(index, 2.0) == 0.0 ? even_ : odd_;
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

ImageTexture::ImageTexture(std::shared_ptr<const TextureImage> image, const TextureMapping& mapping)
    : image_(std::move(image)), mapping_(mapping) {}

namespace {

// The two texel indices a bilinear lookup blends along one axis of `size` texels, and the weight of
// the second, for the continuous texel coordinate `s` (texel i has its center at i + 0.5).
struct Span {
    int first;
    int second;
    float weight;
};

Span span(double s, int size, WrapMode wrap) {
    const double centered = s - 0.5;
    const double below = std::floor(centered);
    const auto weight = static_cast<float>(centered - below);
    if (wrap == WrapMode::clamp) {
        const double last = static_cast<double>(size - 1);
        return {static_cast<int>(std::clamp(below, 0.0, last)), static_cast<int>(std::clamp(below + 1.0, 0.0, last)),
                weight};
    }
    // Repeat: the index modulo size, computed in double so that a uv of 1e6 or -1e6 keeps its
    // fraction (a float has no fraction left at 1e7 * size).
    const double n = static_cast<double>(size);
    const double wrapped = below - n * std::floor(below / n);  // in [0, size)
    const int first = std::min(static_cast<int>(wrapped), size - 1);
    return {first, first + 1 == size ? 0 : first + 1, weight};
}

}  // namespace

void ImageTexture::sample(const glm::vec2& uv, float* out) const {
    const TextureImage& image = *image_;
    const double u = static_cast<double>(uv.x) * mapping_.scale.x + mapping_.offset.x;
    const double v = static_cast<double>(uv.y) * mapping_.scale.y + mapping_.offset.y;
    const Span x = span(u * image.width, image.width, mapping_.wrap);
    const Span y = span((1.0 - v) * image.height, image.height, mapping_.wrap);
    const float* t00 = image.texel(x.first, y.first);
    const float* t10 = image.texel(x.second, y.first);
    const float* t01 = image.texel(x.first, y.second);
    const float* t11 = image.texel(x.second, y.second);
    for (int c = 0; c < image.channels; ++c) {
        const float top = t00[c] + x.weight * (t10[c] - t00[c]);
        const float bottom = t01[c] + x.weight * (t11[c] - t01[c]);
        out[c] = top + y.weight * (bottom - top);
    }
}

glm::vec3 ImageTexture::evaluate(const glm::vec2& uv) const {
    float value[4];
    sample(uv, value);
    return image_->channels >= 3 ? glm::vec3(value[0], value[1], value[2]) : glm::vec3(value[0]);
}

float ImageTexture::opacity(const glm::vec2& uv) const {
    float value[4];
    sample(uv, value);
    const int channels = image_->channels;
    return channels == 2 || channels == 4 ? value[channels - 1] : value[0];
}

glm::vec2 ImageTexture::featureSize() const {
    return {1.0f / (static_cast<float>(image_->width) * std::fabs(mapping_.scale.x)),
            1.0f / (static_cast<float>(image_->height) * std::fabs(mapping_.scale.y))};
}

}  // namespace tessera
