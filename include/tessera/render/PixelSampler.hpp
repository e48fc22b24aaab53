#pragma once

#include "tessera/core/Random.hpp"
#include "tessera/scene/RenderSettings.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace tessera {

// How many samples the pixels of a render took, for the stats: their sum, the fewest and the most.
struct SampleTally {
    std::uint64_t pixels = 0;
    std::uint64_t samples = 0;
    int fewest = 0;  // of one pixel; 0 while no pixel is counted
    int most = 0;

    void addPixel(int samplesTaken);
    SampleTally& operator+=(const SampleTally& other);
    double mean() const;  // samples per pixel; 0 while no pixel is counted
};

// What one pixel's samples say: their mean and how many were traced.
struct PixelEstimate {
    glm::vec3 mean{0.0f};          // of the finite samples; 0 when none is finite
    int samples = 0;               // traced, the non-finite ones included
    bool caughtNonFinite = false;  // a sample was NaN or infinite and was left out of the mean
};

// Mitchell 1987, "Generating Antialiased Images at Low Sampling Densities" (SIGGRAPH 87), section 3:
// the contrast (highest - lowest) / (highest + lowest) of a channel's samples, taken per channel
// and the largest of the three returned. 0 where a channel is 0 throughout. Contract: the values
// are >= 0 (radiance).
float mitchellContrast(const glm::vec3& lowest, const glm::vec3& highest);

// The samples of one pixel on a side x side grid over it, exactly one in each cell, that can be
// refined: each cell splits into 2 x 2 quarters, the sample it holds stays in its quarter and each
// of the three other quarters gets a new jittered sample, so that every cell of the finer grid
// again holds exactly one sample (hierarchical stratification; the refined pixel is a jittered
// 2n x 2n grid). Positions are in the pixel's own units, [0, 1) x [0, 1).
class RefinableGrid {
public:
    // The jittered side x side grid, drawn cell by cell in row order, two draws (x, y) per cell:
    // the draws of the uniform jittered sampler, so that a grid never refined is that sampler's.
    RefinableGrid(int side, Random& random);

    // Quarters every cell; the new samples, in the order they were drawn, become fresh().
    void refine(Random& random);

    int side() const { return side_; }
    // The samples added by the constructor or the last refine().
    const std::vector<glm::vec2>& fresh() const { return fresh_; }

private:
    int side_;
    std::vector<glm::vec2> cells_;  // side_ * side_ positions, cell (i, j) at j * side_ + i
    std::vector<glm::vec2> fresh_;
};

// The samples of each pixel and their mean: the n x n grid of image.spp (jittered, regular or
// random), or, with image.adaptive on, a jittered grid of min_spp samples refined while the samples
// disagree (Mitchell contrast above the threshold) and the pixel has fewer than max_spp
// (docs/scene-format.md). Each pixel draws from its own generator, seeded from the scene seed and
// the pixel alone, and its refinement depends only on its own samples: the image is the same for
// any thread count, tile size or number of MPI ranks.
class PixelSampler {
public:
    // Contract: `settings` passed validateRenderSettings. Without anti-aliasing every pixel takes
    // one sample, at its center.
    PixelSampler(const RenderSettings& settings, bool antiAliasing);

    // The estimate of pixel (x, y), whose samples at image positions (sx, sy) `radiance(sx, sy)`
    // returns.
    template <class Radiance>
    PixelEstimate estimate(int x, int y, Radiance&& radiance) const;

    bool adaptive() const { return adaptive_; }
    int fewestSamples() const { return side_ * side_; }  // per pixel
    int mostSamples() const { return adaptive_ ? maxSamples_ : side_ * side_; }

private:
    struct Sum {
        glm::vec3 total{0.0f};
        int finite = 0;
        int traced = 0;
        bool caught = false;
        glm::vec3 lowest{std::numeric_limits<float>::infinity()};
        glm::vec3 highest{0.0f};

        // `trackRange`: also keep the lowest and highest value of each channel (adaptive only, so
        // that uniform sampling pays nothing for it).
        void add(const glm::vec3& sample, bool trackRange) {
            ++traced;
            if (std::isfinite(sample.x) && std::isfinite(sample.y) && std::isfinite(sample.z)) {
                total += sample;
                ++finite;
                if (trackRange) {
                    lowest = glm::vec3(std::fmin(lowest.x, sample.x), std::fmin(lowest.y, sample.y),
                                       std::fmin(lowest.z, sample.z));
                    highest = glm::vec3(std::fmax(highest.x, sample.x), std::fmax(highest.y, sample.y),
                                        std::fmax(highest.z, sample.z));
                }
            } else {
                caught = true;
            }
        }
        PixelEstimate estimate() const {
            return {finite > 0 ? total / static_cast<float>(finite) : glm::vec3(0.0f), traced, caught};
        }
    };

    std::uint64_t seed_;
    Sampling sampling_;
    int side_;          // of the uniform grid, or of the first adaptive round
    bool adaptive_;
    int maxSamples_;    // adaptive: max_spp
    float threshold_;   // adaptive: the contrast above which a pixel is refined
};

template <class Radiance>
PixelEstimate PixelSampler::estimate(int x, int y, Radiance&& radiance) const {
    Random random = Random::forPixel(seed_, x, y);
    Sum sum;
    if (!adaptive_) {
        // An n x n grid over the pixel; jittered: each sample uniform inside its cell (stratified
        // sampling); regular: at the cell's center; random: uniform over the whole pixel, ignoring
        // the grid. One sample is the pixel center in every mode.
        const int side = side_;
        const bool randomOffsets = sampling_ != Sampling::regular && side > 1;
        const bool wholePixel = sampling_ == Sampling::random;
        for (int j = 0; j < side; ++j) {
            for (int i = 0; i < side; ++i) {
                const float offsetX = randomOffsets ? random.nextFloat() : 0.5f;
                const float offsetY = randomOffsets ? random.nextFloat() : 0.5f;
                const float cellX = wholePixel ? 0.0f : static_cast<float>(i);
                const float cellY = wholePixel ? 0.0f : static_cast<float>(j);
                const float cells = wholePixel ? 1.0f : static_cast<float>(side);
                const float sx = static_cast<float>(x) + (cellX + offsetX) / cells;
                const float sy = static_cast<float>(y) + (cellY + offsetY) / cells;
                sum.add(radiance(sx, sy), false);
            }
        }
        return sum.estimate();
    }
    RefinableGrid grid(side_, random);
    for (;;) {
        for (const glm::vec2& position : grid.fresh()) {
            sum.add(radiance(static_cast<float>(x) + position.x, static_cast<float>(y) + position.y), true);
        }
        const bool agree = sum.finite == 0 || !(mitchellContrast(sum.lowest, sum.highest) > threshold_);
        if (agree || 4 * sum.traced > maxSamples_) {
            return sum.estimate();
        }
        grid.refine(random);
    }
}

}  // namespace tessera
