#include "tessera/render/PixelSampler.hpp"

#include <algorithm>
#include <cmath>

namespace tessera {

void SampleTally::addPixel(int samplesTaken) {
    fewest = pixels == 0 ? samplesTaken : std::min(fewest, samplesTaken);
    most = pixels == 0 ? samplesTaken : std::max(most, samplesTaken);
    ++pixels;
    samples += static_cast<std::uint64_t>(samplesTaken);
}

void SampleTally::addPixels(int count, int samplesEach) {
    if (count <= 0) {
        return;
    }
    fewest = pixels == 0 ? samplesEach : std::min(fewest, samplesEach);
    most = pixels == 0 ? samplesEach : std::max(most, samplesEach);
    pixels += static_cast<std::uint64_t>(count);
    samples += static_cast<std::uint64_t>(count) * static_cast<std::uint64_t>(samplesEach);
}

SampleTally& SampleTally::operator+=(const SampleTally& other) {
    if (other.pixels == 0) {
        return *this;
    }
    fewest = pixels == 0 ? other.fewest : std::min(fewest, other.fewest);
    most = pixels == 0 ? other.most : std::max(most, other.most);
    pixels += other.pixels;
    samples += other.samples;
    return *this;
}

double SampleTally::mean() const {
    return pixels > 0 ? static_cast<double>(samples) / static_cast<double>(pixels) : 0.0;
}

double largestVariance(const glm::dvec3& sum, const glm::dvec3& squares, int n) {
    if (n < 2) {
        return 0.0;
    }
    const double count = static_cast<double>(n);
    double largest = 0.0;
    for (int c = 0; c < 3; ++c) {
        largest = std::max(largest, (squares[c] - sum[c] * sum[c] / count) / (count - 1.0));
    }
    return largest;
}

float standardErrorOfMean(const glm::dvec3& sum, const glm::dvec3& squares, int n) {
    return n < 2 ? 0.0f : static_cast<float>(std::sqrt(largestVariance(sum, squares, n) / static_cast<double>(n)));
}

float errorPerSample(const glm::dvec3& sum, const glm::dvec3& squares, int n, double priorVariance, int priorDegrees,
                     double raysPerSample) {
    const double own = static_cast<double>(std::max(0, n - 1));
    const double prior = static_cast<double>(priorDegrees);
    if (own + prior <= 0.0) {
        return 0.0f;
    }
    const double variance = (own * largestVariance(sum, squares, n) + prior * priorVariance) / (own + prior);
    const double count = static_cast<double>(std::max(1, n));
    return static_cast<float>(std::sqrt(variance) / (count * std::sqrt(count * std::max(1.0, raysPerSample))));
}

PixelSampler::PixelSampler(const RenderSettings& settings, bool antiAliasing)
    : seed_(settings.seed),
      sampling_(settings.sampling),
      side_(1),
      adaptive_(antiAliasing && settings.adaptive.on),
      minSamples_(settings.adaptive.minSpp),
      maxSamples_(settings.adaptive.maxSpp),
      threshold_(settings.adaptive.threshold),
      contrast_(settings.adaptive.contrast),
      exposureScale_(std::exp2(settings.exposure)) {
    if (antiAliasing && !adaptive_) {
        side_ = static_cast<int>(std::lround(std::sqrt(static_cast<double>(settings.spp))));
    }
}

std::size_t PixelSampler::tileBufferBytes(int tileWidth, int tileHeight) const {
    if (!adaptive_) {
        return 0;
    }
    const auto pixels = static_cast<std::size_t>(tileWidth) * static_cast<std::size_t>(tileHeight);
    // The estimates, a band of the tile's pixels, and the band's refining list.
    const std::size_t band = static_cast<std::size_t>(bandRows) * static_cast<std::size_t>(tileWidth);
    return pixels * sizeof(PixelEstimate) + band * sizeof(AdaptivePixel) + band * sizeof(std::pair<AdaptivePixel*, glm::ivec2>);
}

int PixelSampler::firstRoundTileRows(int imageWidth, int tileSize) {
    const auto rowPixels = static_cast<std::size_t>(imageWidth) * static_cast<std::size_t>(tileSize);
    return static_cast<int>(std::max<std::size_t>(1, firstRoundPixels / rowPixels));
}

std::size_t PixelSampler::firstRoundBytes(int imageWidth, int imageHeight, int tileSize) const {
    if (!adaptive_) {
        return 0;
    }
    const long long rows = std::min<long long>(imageHeight, static_cast<long long>(firstRoundTileRows(imageWidth, tileSize)) * tileSize + 2);
    return FirstRounds::bytes(static_cast<std::size_t>(rows) * static_cast<std::size_t>(imageWidth));
}

void PixelSampler::FirstRounds::reset(int imageWidth, int top, int bottom) {
    width_ = imageWidth;
    top_ = top;
    bottom_ = bottom;
    pixels_.assign(static_cast<std::size_t>(imageWidth) * static_cast<std::size_t>(bottom - top), AdaptivePixel{});
}

}  // namespace tessera
