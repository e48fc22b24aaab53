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

float standardErrorOfMean(const glm::dvec3& sum, const glm::dvec3& squares, int n) {
    if (n < 2) {
        return 0.0f;
    }
    const double count = static_cast<double>(n);
    double largest = 0.0;
    for (int c = 0; c < 3; ++c) {
        const double variance = std::max(0.0, (squares[c] - sum[c] * sum[c] / count) / (count - 1.0));
        largest = std::max(largest, variance / count);
    }
    return static_cast<float>(std::sqrt(largest));
}

float errorPerSample(const glm::dvec3& sum, const glm::dvec3& squares, int n) {
    return standardErrorOfMean(sum, squares, n) / std::sqrt(static_cast<float>(std::max(1, n)));
}

RefinableGrid::RefinableGrid(int side, Random& random) : side_(side) {
    cells_.reserve(static_cast<std::size_t>(side) * static_cast<std::size_t>(side));
    const auto cells = static_cast<float>(side);
    for (int j = 0; j < side; ++j) {
        for (int i = 0; i < side; ++i) {
            const float offsetX = random.nextFloat();
            const float offsetY = random.nextFloat();
            cells_.emplace_back((static_cast<float>(i) + offsetX) / cells, (static_cast<float>(j) + offsetY) / cells);
        }
    }
    fresh_ = cells_;
}

void RefinableGrid::refine(Random& random) {
    const int side = 2 * side_;
    const auto cells = static_cast<float>(side);
    std::vector<glm::vec2> refined(static_cast<std::size_t>(side) * static_cast<std::size_t>(side));
    fresh_.clear();
    fresh_.reserve(3 * cells_.size());  // three new samples for each cell
    // The quarter (0 or 1) of cell `cell` of the old grid along one axis that `position` lies in;
    // clamped, since a position on the far edge of its cell can round onto the next one.
    const auto quarter = [&](float position, int cell) {
        return std::clamp(static_cast<int>(std::floor(position * cells)) - 2 * cell, 0, 1);
    };
    for (int j = 0; j < side_; ++j) {
        for (int i = 0; i < side_; ++i) {
            const glm::vec2 kept = cells_[static_cast<std::size_t>(j * side_ + i)];
            const int keptX = quarter(kept.x, i);
            const int keptY = quarter(kept.y, j);
            for (int b = 0; b < 2; ++b) {
                for (int a = 0; a < 2; ++a) {
                    const int cellX = 2 * i + a;
                    const int cellY = 2 * j + b;
                    glm::vec2& slot = refined[static_cast<std::size_t>(cellY * side + cellX)];
                    if (a == keptX && b == keptY) {
                        slot = kept;
                        continue;
                    }
                    const float offsetX = random.nextFloat();
                    const float offsetY = random.nextFloat();
                    slot = glm::vec2((static_cast<float>(cellX) + offsetX) / cells,
                                     (static_cast<float>(cellY) + offsetY) / cells);
                    fresh_.push_back(slot);
                }
            }
        }
    }
    side_ = side;
    cells_ = std::move(refined);
}

PixelSampler::PixelSampler(const RenderSettings& settings, bool antiAliasing)
    : seed_(settings.seed),
      sampling_(settings.sampling),
      side_(1),
      adaptive_(antiAliasing && settings.adaptive.on),
      maxSamples_(settings.adaptive.maxSpp),
      threshold_(settings.adaptive.threshold),
      contrast_(settings.adaptive.contrast),
      exposureScale_(std::exp2(settings.exposure)) {
    const int firstSamples = adaptive_ ? settings.adaptive.minSpp : settings.spp;
    if (antiAliasing) {
        side_ = static_cast<int>(std::lround(std::sqrt(static_cast<double>(firstSamples))));
    }
}

std::size_t PixelSampler::tileBufferBytes(int tileWidth, int tileHeight) const {
    if (!adaptive_) {
        return 0;
    }
    const auto pixels = static_cast<std::size_t>(tileWidth) * static_cast<std::size_t>(tileHeight);
    const auto ringWidth = static_cast<std::size_t>(tileWidth) + 2;
    // A grid's cells and its fresh samples: at most max_spp and three quarters of it.
    const std::size_t grid = 2 * static_cast<std::size_t>(maxSamples_) * sizeof(glm::vec2);
    // The estimates, bandRows + 2 stored rows of the tile and its ring, and a band's refining list.
    const std::size_t band = static_cast<std::size_t>(bandRows) * static_cast<std::size_t>(tileWidth);
    return pixels * sizeof(PixelEstimate) + (bandRows + 2) * ringWidth * (sizeof(AdaptivePixel) + grid) +
           band * sizeof(std::pair<AdaptivePixel*, glm::ivec2>);
}

}  // namespace tessera
