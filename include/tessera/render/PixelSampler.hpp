#pragma once

#include "tessera/core/Random.hpp"
#include "tessera/render/CancelFlag.hpp"
#include "tessera/render/SampleSequence.hpp"
#include "tessera/render/Tiles.hpp"
#include "tessera/scene/RenderSettings.hpp"

#include <glm/common.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace tessera {

// How many samples the pixels of a render took, for the stats: their sum, the fewest and the most.
struct SampleTally {
    std::uint64_t pixels = 0;
    std::uint64_t samples = 0;
    int fewest = 0;  // of one pixel; 0 while no pixel is counted
    int most = 0;

    void addPixel(int samplesTaken);
    void addPixels(int count, int samplesEach);  // as `count` calls of addPixel(samplesEach)
    SampleTally& operator+=(const SampleTally& other);
    double mean() const;  // samples per pixel; 0 while no pixel is counted
};

// What one pixel's samples say: their mean and how many were traced.
struct PixelEstimate {
    glm::vec3 mean{0.0f};          // of the finite samples; 0 when none is finite
    int samples = 0;               // traced, the non-finite ones included
    bool caughtNonFinite = false;  // a sample was NaN or infinite and was left out of the mean
};

// The stopping rule's measure of how much a pixel's samples disagree: the estimated standard error
// of their mean, sqrt(s^2 / n) with s^2 the unbiased sample variance (Lee, Redner and Uselton 1985,
// "Statistically Optimized Sampling for Distributed Ray Tracing", SIGGRAPH 85: sample a pixel until
// the variance estimate of its mean falls below a tolerance), of the channel where it is largest.
// `sum` and `squares` are the sums of the n values and of their squares, or of the values less
// any one constant (which leaves the variance as it is); 0 for n < 2.
float standardErrorOfMean(const glm::dvec3& sum, const glm::dvec3& squares, int n);

// The unbiased sample variance of the n values whose sums are `sum` and `squares` (as for
// standardErrorOfMean), of the channel where it is largest; 0 for n < 2.
double largestVariance(const glm::dvec3& sum, const glm::dvec3& squares, int n);

// Adaptive sampling's stopping rule: s / n^1.5, s the pixel's estimated standard deviation of one
// sample, of the channel where it is largest (the same sums as standardErrorOfMean). Refining a
// pixel of n samples costs n more; spending samples where the squared error removed per sample is
// largest (the image's total squared error, what its RMSE measures, for the fewest samples) refines
// a pixel while that measure is above one level for the whole image, the threshold. For samples
// without correlation the variance of the mean is s^2 / n, a round removes half of it, s^2 / 2n
// per n samples, and the measure is s / n (the rule until adaptive19). A pixel's rounds are
// stratified (SampleSequence), and the variance of a stratified mean falls faster: as n^-1.5
// where an edge crosses the pixel and n^-2 where it is smooth (Mitchell 1996, "Consequences of
// Stratified Sampling in Graphics", SIGGRAPH 96), so a round removes ~ s^2 n^-p per n samples and
// the measure is s / n^((p + 1) / 2): s / n^1.25 at edges, s / n^1.5 where smooth. Replayed offline
// on the four bench scenes (docs/sampling.md: adaptive18's replay, adaptive19's bench), n^1.5 took the
// fewest rays at uniform 64's error of n, n^1.25, n^1.5 and n^2 on three of the four. Against a
// tolerance on the standard error, which every pixel must meet, the rule stops pixels whose
// samples disagree a little sooner and spends the samples saved where they disagree most
// (docs/bench/results.md at 89eb639 measures both).
// s^2 is the pixel's sample variance moderated by a prior, `priorVariance` counted as
// `priorDegrees` degrees of freedom beside the sample's own n - 1: (ν s_own^2 + ν0 s0^2) / (ν + ν0),
// the posterior variance estimate of empirical Bayes shrinkage (Smyth 2004, "Linear Models and
// Empirical Bayes Methods for Assessing Differential Expression in Microarray Experiments",
// Stat. Appl. Genet. Mol. Biol. 3(1): the moderated variance, a scaled inverse chi-square prior).
// The variance of 4 or 8 samples is itself noisy (a pixel whose first samples all fall on one side
// of an edge estimates 0); the sampler's prior is its neighbours' first-round variance, so that
// smoothing the error estimate over the neighbourhood (Rousselle, Knaus and Zwicker 2011,
// "Adaptive Sampling and Reconstruction using Greedy Error Minimization", filter the per-pixel
// error estimates) carries an edge a pixel's own samples missed, fading as its own samples add up.
// With `priorDegrees` 0, the sample variance alone; 0 for n < 2 without a prior.
// The measure is per ray, not per sample: s / (n^1.5 sqrt(c)), c = `raysPerSample` the pixel's
// mean rays per camera sample (its camera ray and every ray that led to, >= 1). A round of n
// samples costs n c rays, and the image's squared error for the fewest rays refines where a round
// removes the most squared error per ray: s^2 n^-3 / c, whose square root this is. It is Neyman's
// optimum allocation with costs (Neyman 1934, "On the Two Different Aspects of the Representative
// Method", J. R. Stat. Soc. 97(4); Cochran 1977, "Sampling Techniques", 3rd ed., section 5.5:
// stratum h takes n_h proportional to N_h S_h / sqrt(c_h) for a sample of fixed cost), with
// Mitchell's stratified rate in place of 1 / n. A pixel whose camera ray alone is traced (c = 1)
// has s / n^1.5, the rule before the cost (adaptive20).
float errorPerSample(const glm::dvec3& sum, const glm::dvec3& squares, int n, double priorVariance = 0.0,
                     int priorDegrees = 0, double raysPerSample = 1.0);

// The samples of each pixel and their mean: the n x n grid of image.spp (jittered, regular or
// random), or, with image.adaptive on, the first min_spp samples of the pixel's progressive
// sequence (SampleSequence: Owen-scrambled Sobol, each power-of-two prefix stratified), doubled
// round by round, up to max_spp, while the samples disagree: their standard deviation, as the
// image shows them, over their count to the power 1.5 and the square root of their mean rays per
// sample above the threshold (errorPerSample, s / (n^1.5 sqrt(c)), Mitchell 1996's rate for
// stratified samples and Neyman's allocation with costs; their variance moderated by the mean of the 8 neighbours' first-
// round variances, counted as min_spp - 1 degrees of freedom), or, for the first refinement, the mean of the pixel's
// first round differing from one of its 8 neighbours' by more than the contrast limit in some
// channel (Mitchell 1987, "Generating Antialiased Images at Low Sampling Densities", SIGGRAPH 87:
// supersample where the contrast among a region's initial samples is high). The neighbour test
// sees what a pixel's own samples cannot: a sub-pixel feature that all its first samples missed,
// or first samples that agree because they all saturate (docs/scene-format.md).
// Each pixel's sequence is scrambled from the scene seed and the pixel alone, and its
// refinement depends only on its own samples and its neighbours' first rounds, traced once into
// FirstRounds for the tiles on both sides of them: the image is the same for any thread count,
// tile size or number of MPI ranks.
class PixelSampler {
public:
    // Contract: `settings` passed validateRenderSettings. Without anti-aliasing every pixel takes
    // one sample, at its center.
    PixelSampler(const RenderSettings& settings, bool antiAliasing);

    // Uniform sampling only (contract: !adaptive()): the estimate of pixel (x, y), whose samples at
    // image positions (sx, sy) `radiance(sx, sy)` returns. A request on `cancel` (may be null) is
    // also looked at once per row of the grid (at most 256 samples), so that a pixel of 65536
    // samples cannot hold a stop up; the estimate is then of no use, as is the image.
    template <class Radiance>
    PixelEstimate estimate(int x, int y, Radiance&& radiance, const CancelFlag* cancel = nullptr) const;

    // The most pixels estimateBlock() takes at once, and the most samples traceFirstRounds() and
    // estimateTile() hand over at once.
    static constexpr int maxBlockPixels = 64;

    // Adaptive sampling: the first rounds (samples [0, min_spp) of each pixel's sequence) of pixels
    // of image rows [top, bottom), traced once by traceFirstRounds() for every tile that reads them:
    // estimateTile() reads those of a tile and of the one-pixel ring around it, which its
    // neighbouring tiles read too. Each pixel's first round is the same whichever call traces it.
    class FirstRounds;

    // Adaptive sampling only (contract: adaptive(), `region` inside the image and `rounds` holding
    // its rows): the first rounds of the pixels (x, y) of `region` for which `needed(x, y)`, into
    // `rounds`, handed over as estimateTile() hands over its samples (round 0), region bandRows rows
    // at a time in blocks of blockColumns columns. Calls on regions that do not overlap may run at
    // once on one `rounds`. `cancel` is looked at before each batch is traced; the first rounds are
    // then of no use.
    template <class Needed, class BatchRadiance>
    void traceFirstRounds(const Tile& region, Needed&& needed, BatchRadiance&& radiance, FirstRounds& rounds,
                          const CancelFlag* cancel = nullptr) const;

    // Adaptive sampling only (contract: adaptive(), `tile` inside the imageWidth x imageHeight
    // image, and `rounds` holding the traced first rounds of the tile and of the one-pixel ring
    // around it inside the image): the estimates of the pixels of `tile`, in row order, into
    // `estimates`, refined from their first rounds in `rounds` (which this leaves as it is); an
    // estimate's `samples` counts the pixel's first round and its refinement. The samples are
    // handed over in batches, so that the caller can trace a batch's camera rays together (a
    // packet): `radiance(positions, count, round, samples, rays)` gets the image positions of count <=
    // maxBlockPixels samples, all of them of refinement round `round` (round r > 0: samples
    // [min_spp 2^(r-1), min_spp 2^r) of each pixel's sequence), and writes their radiance into
    // samples[0, count) and the rays each cost (its camera ray and every ray that led to, >= 1;
    // the stopping rule's c) into rays[0, count). A batch holds the samples of nearby pixels: the tile is taken bandRows
    // rows at a time, its pixels in blocks of blockColumns columns, each pixel's samples together
    // in the order of the sequence. Each pixel samples its own sequence and refines on its own
    // samples and its neighbours' first rounds alone, so each estimate is the same for any
    // batching. `cancel` is looked at before each batch is traced and each pixel's refinement;
    // the estimates are then of no use.
    template <class BatchRadiance>
    void estimateTile(const Tile& tile, int imageWidth, int imageHeight, const FirstRounds& rounds,
                      BatchRadiance&& radiance, std::vector<PixelEstimate>& estimates,
                      const CancelFlag* cancel = nullptr) const;

    // Adaptive sampling: how many rows of tiles of `tileSize` pixels a render refines from one
    // FirstRounds (of their rows and the pixel rows above and below them): as many as make up
    // firstRoundPixels pixels of an image `imageWidth` wide, at least 1. And the most bytes that
    // FirstRounds then holds (0 for uniform sampling).
    static int firstRoundTileRows(int imageWidth, int tileSize);
    std::size_t firstRoundBytes(int imageWidth, int imageHeight, int tileSize) const;
    // 2^18 pixels (40 MiB at sizeof(AdaptivePixel), 160 bytes): a 1920-pixel-wide image 8 rows of
    // tiles of 16 at a time, so that the pixel rows traced twice (those above and below each set of
    // tile rows) are 2 in 128; a 128 x 128 image all at once.
    static constexpr std::size_t firstRoundPixels = std::size_t{1} << 18;

    // Adaptive sampling: the most bytes estimateTile() holds at once for a tile of tileWidth x
    // tileHeight pixels: its estimates, and a band of bandRows rows of the tile's pixels and its
    // list of refining pixels. 0 for uniform sampling, whose blocks are on the stack.
    std::size_t tileBufferBytes(int tileWidth, int tileHeight) const;

    // estimateTile() takes a tile in bands of bandRows rows of pixels and lists the pixels of a band
    // in blocks of blockColumns columns: 8 x 8, the blocks of uniform sampling's packets.
    static constexpr int bandRows = 8;
    static constexpr int blockColumns = 8;

    // Uniform sampling only (contract: !adaptive(), and `block` holds at most maxBlockPixels
    // pixels): the estimates of the pixels of `block`, taken sample index by sample index so that
    // the caller can trace the block's rays of one index together (a packet). For each index,
    // `radiance(positions, count, samples)` gets the image positions of that sample of each of the
    // block's `count` pixels, in row order, and writes their radiance into samples[0, count).
    // estimates[k] is then the k-th pixel's in row order. Each pixel draws from its own generator
    // exactly as estimate() does, so each estimate is estimate()'s, bit for bit. `cancel` is looked
    // at once per row of the sample grid, as in estimate().
    template <class BlockRadiance>
    void estimateBlock(const Tile& block, BlockRadiance&& radiance, PixelEstimate* estimates,
                       const CancelFlag* cancel = nullptr) const;

    bool adaptive() const { return adaptive_; }
    int fewestSamples() const { return adaptive_ ? minSamples_ : side_ * side_; }  // per pixel
    int mostSamples() const { return adaptive_ ? maxSamples_ : side_ * side_; }

private:
    // Uniform sampling: the image position of sample (i, j) of pixel (x, y)'s grid, its offsets
    // drawn from `random`, the pixel's generator (two draws, x then y, unless the grid is regular).
    // An n x n grid over the pixel; jittered: each sample uniform inside its cell (stratified
    // sampling); regular: at the cell's center; random: uniform over the whole pixel, ignoring the
    // grid. One sample is the pixel center in every mode.
    glm::vec2 uniformSample(int x, int y, int i, int j, Random& random) const {
        return uniformPosition(x, y, i, j, uniformOffset(random));
    }
    // Its two parts: the offset inside the cell (or the pixel), drawn; and the image position.
    glm::vec2 uniformOffset(Random& random) const {
        const bool randomOffsets = sampling_ != Sampling::regular && side_ > 1;
        const float offsetX = randomOffsets ? random.nextFloat() : 0.5f;
        const float offsetY = randomOffsets ? random.nextFloat() : 0.5f;
        return {offsetX, offsetY};
    }
    glm::vec2 uniformPosition(int x, int y, int i, int j, const glm::vec2& offset) const {
        const bool wholePixel = sampling_ == Sampling::random;
        const float cellX = wholePixel ? 0.0f : static_cast<float>(i);
        const float cellY = wholePixel ? 0.0f : static_cast<float>(j);
        const float cells = wholePixel ? 1.0f : static_cast<float>(side_);
        return {static_cast<float>(x) + (cellX + offset.x) / cells, static_cast<float>(y) + (cellY + offset.y) / cells};
    }

    struct Sum {
        glm::vec3 total{0.0f};
        int finite = 0;
        int traced = 0;
        bool caught = false;
        // Adaptive only: the sums of the samples and of their squares as the image shows them (times
        // 2^exposure, clamped to [0, 1], the range an 8-bit image holds), each less the first
        // sample's value: the variance is the same, and samples that agree give exactly 0.
        glm::dvec3 first{0.0};
        glm::dvec3 shown{0.0};
        glm::dvec3 shownSquares{0.0};

        // `exposureScale` > 0: also sum the shown values (adaptive only, so that uniform sampling
        // pays nothing for it).
        void add(const glm::vec3& sample, float exposureScale) {
            ++traced;
            if (std::isfinite(sample.x) && std::isfinite(sample.y) && std::isfinite(sample.z)) {
                total += sample;
                ++finite;
                if (exposureScale > 0.0f) {
                    const glm::dvec3 value = glm::clamp(glm::dvec3(sample * exposureScale), 0.0, 1.0);
                    if (finite == 1) {
                        first = value;
                    }
                    shown += value - first;
                    shownSquares += (value - first) * (value - first);
                }
            } else {
                caught = true;
            }
        }
        PixelEstimate estimate() const {
            return {finite > 0 ? total / static_cast<float>(finite) : glm::vec3(0.0f), traced, caught};
        }
        // Adaptive only: the mean of the shown values; 0 when no sample is finite.
        glm::dvec3 shownMean() const {
            return finite > 0 ? first + shown / static_cast<double>(finite) : glm::dvec3(0.0);
        }
    };

    // Uniform (estimateBlock): what the estimates of a block's pixels read of their samples, Sum's
    // mean and non-finite flag without the shown sums, a channel an array so that four pixels'
    // samples are added in SSE lanes (every x86-64 has SSE2). Each lane's operations are Sum::add's
    // scalar ones: the same float additions in the same order, bit for bit.
    struct UniformSums {
        alignas(16) float total[3][maxBlockPixels] = {};
        alignas(16) std::int32_t finite[maxBlockPixels] = {};
        alignas(16) std::int32_t caught[maxBlockPixels] = {};  // all bits set once a sample was not finite

        // Adds samples[k] to pixel k's sums, k in [0, count). Without branches: v - v is +0 for a
        // finite v and NaN for an infinite or NaN one, so the sum of the three is 0 exactly when all
        // three are finite. A left-out sample adds +0, which leaves a total as it is: it starts at
        // +0, and a float sum is -0 only of two -0s.
        void add(const glm::vec3* samples, int count) {
            static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 must be three packed floats");
            const __m128 zero = _mm_setzero_ps();
            const __m128i allSet = _mm_set1_epi32(-1);
            int k = 0;
            for (; k + 4 <= count; k += 4) {
                // Four samples, x y z each, from three loads: a = x0 y0 z0 x1, b = y1 z1 x2 y2,
                // c = z2 x3 y3 z3; then their x, y and z apart.
                const float* first = &samples[k].x;
                const __m128 a = _mm_loadu_ps(first);
                const __m128 b = _mm_loadu_ps(first + 4);
                const __m128 c = _mm_loadu_ps(first + 8);
                const __m128 x = _mm_shuffle_ps(a, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 1, 2, 2)), _MM_SHUFFLE(2, 0, 3, 0));
                const __m128 y = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 1, 1)),
                                                _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 2, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
                const __m128 z = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2)),
                                                _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 3, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0));
                const __m128 difference =
                    _mm_add_ps(_mm_add_ps(_mm_sub_ps(x, x), _mm_sub_ps(y, y)), _mm_sub_ps(z, z));
                const __m128 isFinite = _mm_cmpeq_ps(difference, zero);  // false for NaN
                _mm_store_ps(total[0] + k, _mm_add_ps(_mm_load_ps(total[0] + k), _mm_and_ps(isFinite, x)));
                _mm_store_ps(total[1] + k, _mm_add_ps(_mm_load_ps(total[1] + k), _mm_and_ps(isFinite, y)));
                _mm_store_ps(total[2] + k, _mm_add_ps(_mm_load_ps(total[2] + k), _mm_and_ps(isFinite, z)));
                const __m128i finiteMask = _mm_castps_si128(isFinite);  // -1 where finite
                auto* finiteAt = reinterpret_cast<__m128i*>(finite + k);
                auto* caughtAt = reinterpret_cast<__m128i*>(caught + k);
                _mm_store_si128(finiteAt, _mm_sub_epi32(_mm_load_si128(finiteAt), finiteMask));
                _mm_store_si128(caughtAt, _mm_or_si128(_mm_load_si128(caughtAt), _mm_andnot_si128(finiteMask, allSet)));
            }
            for (; k < count; ++k) {
                const glm::vec3& sample = samples[k];
                const bool isFinite = (sample.x - sample.x) + (sample.y - sample.y) + (sample.z - sample.z) == 0.0f;
                total[0][k] += isFinite ? sample.x : 0.0f;
                total[1][k] += isFinite ? sample.y : 0.0f;
                total[2][k] += isFinite ? sample.z : 0.0f;
                finite[k] += isFinite ? 1 : 0;
                caught[k] |= isFinite ? 0 : -1;
            }
        }
        // Pixel k's, of `traced` samples.
        PixelEstimate estimate(int k, int traced) const {
            const glm::vec3 sum(total[0][k], total[1][k], total[2][k]);
            return {finite[k] > 0 ? sum / static_cast<float>(finite[k]) : glm::vec3(0.0f), traced, caught[k] != 0};
        }
    };

    // Adaptive: a pixel's state from its first round on.
    struct AdaptivePixel {
        SampleSequence sequence;
        Sum sum;               // of every sample so far (sum.traced: the sequence's samples taken)
        std::uint64_t rays = 0;  // that every sample so far cost (the radiance callback's), for c
        glm::dvec3 shownMean;  // of the first round's samples, for the neighbour test
        double firstVariance = 0.0;  // of the first round's shown samples (largestVariance), the neighbours' prior
        double neighbourVariance = 0.0;  // the mean of its neighbours' firstVariance: its errorPerSample's prior
        bool contrasts = false;  // the neighbour test: its first round's mean differs from a neighbour's
    };

    // Adaptive: samples gathered for the radiance callback of estimateTile(), maxBlockPixels at a
    // time, each added to its pixel's sum once traced, in the order they were gathered. Once
    // `cancel` is requested no batch is traced (a refinement round can hold millions of samples).
    template <class BatchRadiance>
    class SampleBatch {
    public:
        SampleBatch(BatchRadiance& radiance, float exposureScale, const CancelFlag* cancel)
            : radiance_(radiance), exposureScale_(exposureScale), cancel_(cancel) {}
        // Gathers the next `count` samples of `pixel`'s sequence, the pixel's corner at (x, y).
        void addNext(AdaptivePixel& pixel, int x, int y, int count, int round) {
            const auto first = static_cast<std::uint32_t>(pixel.sum.traced);
            for (std::uint32_t index = first; index < first + static_cast<std::uint32_t>(count); ++index) {
                if (count_ == maxBlockPixels) {
                    flush(round);
                }
                const glm::vec2 position = pixel.sequence.sample(index);
                positions_[count_] = {static_cast<float>(x) + position.x, static_cast<float>(y) + position.y};
                owners_[count_++] = &pixel;
            }
        }
        // Traces the samples gathered so far, every one of them of refinement round `round`.
        void flush(int round) {
            if (count_ == 0) {
                return;
            }
            if (cancel_ != nullptr && cancel_->requested()) {
                count_ = 0;  // the estimates are of no use now
                return;
            }
            radiance_(static_cast<const glm::vec2*>(positions_), count_, round, static_cast<glm::vec3*>(samples_),
                      static_cast<std::uint32_t*>(rays_));
            for (int k = 0; k < count_; ++k) {
                owners_[k]->sum.add(samples_[k], exposureScale_);
                owners_[k]->rays += rays_[k];
            }
            count_ = 0;
        }

    private:
        BatchRadiance& radiance_;
        float exposureScale_;
        const CancelFlag* cancel_;
        int count_ = 0;
        glm::vec2 positions_[maxBlockPixels];
        AdaptivePixel* owners_[maxBlockPixels];
        glm::vec3 samples_[maxBlockPixels];
        std::uint32_t rays_[maxBlockPixels];
    };

    // Adaptive: whether two first-round means differ by more than the contrast limit in a channel.
    bool contrasting(const glm::dvec3& a, const glm::dvec3& b) const {
        const glm::dvec3 difference = glm::abs(a - b);
        return difference.x > contrast_ || difference.y > contrast_ || difference.z > contrast_;
    }

    std::uint64_t seed_;
    Sampling sampling_;
    int side_;          // of the uniform grid; 1 with adaptive sampling or without anti-aliasing
    bool adaptive_;
    int minSamples_;    // adaptive: min_spp
    int maxSamples_;    // adaptive: max_spp
    float threshold_;   // adaptive: the errorPerSample above which a pixel is refined
    double contrast_;   // adaptive: the neighbour difference above which a pixel is refined once
    float exposureScale_;  // 2^exposure, for the values the image shows
};

// The first rounds of image rows [top_, bottom_), row by row, each row the image's width.
class PixelSampler::FirstRounds {
public:
    // Holds rows [top, bottom) of an image `imageWidth` pixels wide, none of them traced yet.
    void reset(int imageWidth, int top, int bottom);
    // The bytes a buffer of `pixels` pixels holds.
    static std::size_t bytes(std::size_t pixels) { return pixels * sizeof(AdaptivePixel); }

private:
    friend class PixelSampler;
    AdaptivePixel& at(int x, int y) {
        return pixels_[static_cast<std::size_t>(y - top_) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)];
    }
    const AdaptivePixel& at(int x, int y) const {
        return pixels_[static_cast<std::size_t>(y - top_) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)];
    }
    int width_ = 0;
    int top_ = 0;
    int bottom_ = 0;
    std::vector<AdaptivePixel> pixels_;
};

template <class Radiance>
PixelEstimate PixelSampler::estimate(int x, int y, Radiance&& radiance, const CancelFlag* cancel) const {
    const auto cancelled = [cancel] { return cancel != nullptr && cancel->requested(); };
    Random random = Random::forPixel(seed_, x, y);
    Sum sum;
    for (int j = 0; j < side_ && !cancelled(); ++j) {
        for (int i = 0; i < side_; ++i) {
            const glm::vec2 position = uniformSample(x, y, i, j, random);
            sum.add(radiance(position.x, position.y), 0.0f);
        }
    }
    return sum.estimate();
}

template <class Needed, class BatchRadiance>
void PixelSampler::traceFirstRounds(const Tile& region, Needed&& needed, BatchRadiance&& radiance, FirstRounds& rounds,
                                    const CancelFlag* cancel) const {
    SampleBatch<BatchRadiance> batch(radiance, exposureScale_, cancel);
    for (int y0 = region.y0; y0 < region.y1; y0 += bandRows) {
        const int y1 = std::min(region.y1, y0 + bandRows);
        for (int x0 = region.x0; x0 < region.x1; x0 += blockColumns) {
            for (int y = y0; y < y1; ++y) {
                for (int x = x0; x < std::min(region.x1, x0 + blockColumns); ++x) {
                    if (needed(x, y)) {
                        AdaptivePixel& pixel = rounds.at(x, y);
                        pixel.sequence = SampleSequence(seed_, x, y);
                        pixel.sum = Sum{};
                        pixel.rays = 0;
                        batch.addNext(pixel, x, y, minSamples_, 0);
                    }
                }
            }
        }
    }
    batch.flush(0);
    for (int y = region.y0; y < region.y1; ++y) {
        for (int x = region.x0; x < region.x1; ++x) {
            if (needed(x, y)) {
                AdaptivePixel& pixel = rounds.at(x, y);
                pixel.shownMean = pixel.sum.shownMean();
                pixel.firstVariance = largestVariance(pixel.sum.shown, pixel.sum.shownSquares, pixel.sum.finite);
            }
        }
    }
}

template <class BatchRadiance>
void PixelSampler::estimateTile(const Tile& tile, int imageWidth, int imageHeight, const FirstRounds& rounds,
                                BatchRadiance&& radiance, std::vector<PixelEstimate>& estimates,
                                const CancelFlag* cancel) const {
    const auto cancelled = [cancel] { return cancel != nullptr && cancel->requested(); };
    const int tileWidth = tile.x1 - tile.x0;
    estimates.assign(static_cast<std::size_t>(tileWidth) * static_cast<std::size_t>(tile.y1 - tile.y0), PixelEstimate{});
    // The tile's ring inside the image, whose first rounds the neighbour test reads.
    const int left = std::max(0, tile.x0 - 1);
    const int right = std::min(imageWidth, tile.x1 + 1);
    const int top = std::max(0, tile.y0 - 1);
    const int bottom = std::min(imageHeight, tile.y1 + 1);
    // A band's pixels, refined from copies of their first rounds (`rounds` stays as it is for the
    // neighbouring tiles' tests).
    std::vector<AdaptivePixel> band(static_cast<std::size_t>(bandRows) * static_cast<std::size_t>(tileWidth));
    const auto bandPixel = [&](int x, int y) -> AdaptivePixel& {
        return band[static_cast<std::size_t>((y % bandRows) * tileWidth + (x - tile.x0))];
    };
    SampleBatch<BatchRadiance> batch(radiance, exposureScale_, cancel);
    std::vector<std::pair<AdaptivePixel*, glm::ivec2>> refining;  // a band's pixels still refined, and where
    for (int y0 = tile.y0; y0 < tile.y1; y0 += bandRows) {
        const int y1 = std::min(tile.y1, y0 + bandRows);
        refining.clear();
        for (int x0 = tile.x0; x0 < tile.x1; x0 += blockColumns) {
            for (int y = y0; y < y1; ++y) {
                for (int x = x0; x < std::min(tile.x1, x0 + blockColumns); ++x) {
                    // Mitchell's test, against each neighbour inside the image (all of them traced), and
                    // the mean of the neighbours' first-round variances, the prior of errorPerSample.
                    AdaptivePixel& pixel = bandPixel(x, y);
                    pixel = rounds.at(x, y);
                    pixel.contrasts = false;
                    double variances = 0.0;
                    int neighbours = 0;
                    for (int ny = std::max(top, y - 1); ny <= std::min(bottom - 1, y + 1); ++ny) {
                        for (int nx = std::max(left, x - 1); nx <= std::min(right - 1, x + 1); ++nx) {
                            if (nx != x || ny != y) {
                                const AdaptivePixel& neighbour = rounds.at(nx, ny);
                                pixel.contrasts = pixel.contrasts || contrasting(pixel.shownMean, neighbour.shownMean);
                                variances += neighbour.firstVariance;
                                ++neighbours;
                            }
                        }
                    }
                    pixel.neighbourVariance = neighbours > 0 ? variances / neighbours : 0.0;
                    refining.emplace_back(&pixel, glm::ivec2(x, y));
                }
            }
        }
        // Refinement round by round, each doubling the samples of the pixels it refines (the
        // pixels of a round all hold min_spp 2^(round - 1) samples before it).
        for (int round = 1; !refining.empty(); ++round) {
            const auto stops = [&](const std::pair<AdaptivePixel*, glm::ivec2>& entry) {
                const Sum& sum = entry.first->sum;
                const double raysPerSample = static_cast<double>(entry.first->rays) / static_cast<double>(std::max(1, sum.traced));
                const bool disagree = errorPerSample(sum.shown, sum.shownSquares, sum.finite, entry.first->neighbourVariance,
                                                     minSamples_ - 1, raysPerSample) > threshold_ ||
                                      (round == 1 && entry.first->contrasts);
                return !disagree || 2 * sum.traced > maxSamples_;
            };
            refining.erase(std::remove_if(refining.begin(), refining.end(), stops), refining.end());
            for (const auto& [pixel, at] : refining) {
                if (cancelled()) {
                    return;  // a round of a large max_spp is itself millions of samples
                }
                batch.addNext(*pixel, at.x, at.y, pixel->sum.traced, round);
            }
            batch.flush(round);
            if (cancelled()) {
                return;
            }
        }
        for (int y = y0; y < y1; ++y) {
            for (int x = tile.x0; x < tile.x1; ++x) {
                estimates[static_cast<std::size_t>((y - tile.y0) * tileWidth + (x - tile.x0))] = bandPixel(x, y).sum.estimate();
            }
        }
    }
}

template <class BlockRadiance>
void PixelSampler::estimateBlock(const Tile& block, BlockRadiance&& radiance, PixelEstimate* estimates,
                                 const CancelFlag* cancel) const {
    const int count = (block.x1 - block.x0) * (block.y1 - block.y0);
    Random randoms[maxBlockPixels];
    UniformSums sums;
    int k = 0;
    for (int y = block.y0; y < block.y1; ++y) {
        for (int x = block.x0; x < block.x1; ++x, ++k) {
            randoms[k] = Random::forPixel(seed_, x, y);
        }
    }
    glm::vec2 offsets[maxBlockPixels];
    glm::vec2 positions[maxBlockPixels];
    glm::vec3 samples[maxBlockPixels];
    int traced = 0;  // samples of each pixel
    for (int j = 0; j < side_ && !(cancel != nullptr && cancel->requested()); ++j) {
        for (int i = 0; i < side_; ++i) {
            // The draws, generator by generator; then the positions, a loop the compiler can run in
            // SIMD lanes (uniformSample's operations).
            for (k = 0; k < count; ++k) {
                offsets[k] = uniformOffset(randoms[k]);
            }
            k = 0;
            for (int y = block.y0; y < block.y1; ++y) {
                for (int x = block.x0; x < block.x1; ++x, ++k) {
                    positions[k] = uniformPosition(x, y, i, j, offsets[k]);
                }
            }
            radiance(static_cast<const glm::vec2*>(positions), count, static_cast<glm::vec3*>(samples));
            sums.add(static_cast<const glm::vec3*>(samples), count);
            ++traced;
        }
    }
    for (k = 0; k < count; ++k) {
        estimates[k] = sums.estimate(k, traced);
    }
}

}  // namespace tessera
