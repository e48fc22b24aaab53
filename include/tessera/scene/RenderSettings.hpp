#pragma once

#include "tessera/core/Image.hpp"

#include <glm/vec3.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace tessera {

// How a scene asks to be rendered: image size, sampling, tiles, threads, recursion and the light
// the scene gives rays that find nothing. Read from the scene file's "image" and "render" objects
// and overridden by command-line flags; the Renderer takes it as it is (docs/scene-format.md).

// The deepest recursion a scene may ask for. Each level can branch into a reflected and a refracted
// ray, so the work is bounded by the scene's geometry rather than 2^depth, but the call stack is not.
constexpr int maxRecursionDepth = 64;

// Where the spp samples of a pixel lie (image.sampling, --sampling). With one sample per pixel (or
// anti-aliasing switched off) it is the pixel center in every mode.
enum class Sampling {
    jittered,  // one uniform random point in each cell of the n x n grid (stratified sampling)
    regular,   // the center of each grid cell (--no-jitter)
    random,    // n * n independent uniform points over the whole pixel (pure random sampling)
};

// "jittered", "regular", "random": the names of the scene file and the command line.
const char* samplingName(Sampling sampling);
std::optional<Sampling> samplingFromName(const std::string& name);

// How image textures are looked up (render.texture_filter, --texture-filter).
enum class TextureFilter {
    bilinear,   // the four texels around the hit's uv, at full resolution (aliases where texels are small)
    trilinear,  // the mip-map levels that match the ray cone's footprint, each bilinear, blended (MipMap)
};

// "bilinear", "trilinear": the names of the scene file and the command line.
const char* textureFilterName(TextureFilter filter);
std::optional<TextureFilter> textureFilterFromName(const std::string& name);
constexpr TextureFilter allTextureFilters[] = {TextureFilter::bilinear, TextureFilter::trilinear};

// The most light samples a shading point may take from the area lights (render.light_samples,
// --light-samples): a 32 x 32 grid, past which the shadow rays of one hit outweigh any image.
constexpr int maxLightSamples = 1024;
// Adaptive supersampling (image.adaptive, --adaptive): each pixel starts with min_spp samples of
// its progressive stratified sequence (SampleSequence) and, while its samples disagree (their
// standard deviation over their count to the power 1.5 and the square root of their mean rays per
// sample above `threshold`, or, for the
// first refinement, its first-round mean differing from a neighbour's by more than `contrast`),
// doubles them, round by round, up to max_spp (PixelSampler).
struct AdaptiveSampling {
    bool on = false;
    int minSpp = 4;            // a power of 2 or a perfect square >= 2: the first round, samples that can disagree
    int maxSpp = 64;           // min_spp times a power of 2: the most samples the rounds reach
    // In [0, 1], of values in [0, 1]: 0 refines any disagreement, 1 never refines. 0.005 makes the
    // first refinement the one 0.01 made under the rule before adaptive19, s / n (4^1.5 / 4 = 2),
    // for a pixel of 1 ray a sample (its rays per sample c divide the measure by sqrt(c) since
    // adaptive21).
    float threshold = 0.005f;
    float contrast = 0.1f;     // in [0, 1], of values in [0, 1]: 1 turns the neighbour test off
};

// The largest spp, uniform or adaptive, a scene may ask for: a 256 x 256 grid per pixel.
constexpr int maxSamplesPerPixel = 1 << 16;

struct RenderSettings {
    int width = 800;
    int height = 600;
    int spp = 1;           // samples per pixel: a perfect square n * n (the jittered grid)
    AdaptiveSampling adaptive;  // when on, it decides the samples and `spp` is not used
    Sampling sampling = Sampling::jittered;
    int tileSize = 16;     // square tiles, in pixels
    int threads = 0;       // 0: OpenMP's default (all cores)
    int maxDepth = 5;      // reflection/refraction bounces after the primary hit
    std::uint64_t seed = 0;
    glm::vec3 ambient{0.05f};    // ambient light
    glm::vec3 background{0.0f};  // radiance of rays that leave the scene
    float exposure = 0.0f;       // stops: the image is scaled by 2^exposure before encoding
    // Points drawn on the area lights per shading point, a perfect square n * n (a jittered grid
    // over the emitters' area); one shadow ray each.
    int lightSamples = 16;
    TextureFilter textureFilter = TextureFilter::trilinear;
};

// The whole numbers a setting may take. A scene key and the flag that overrides it share one range,
// so both refuse the same values in the same words (docs/command-line.md).
struct IntegerRange {
    long long low;
    long long high;

    bool contains(long long value) const { return value >= low && value <= high; }
    // "must be in [1, 65536], got 70000", `got` as the file or the command line wrote it.
    std::string refusal(const std::string& got) const;
};

// Sides past maxImageSide are refused by checkImageSize, whose message says how much memory the
// request would need; this range only keeps the value an int.
constexpr IntegerRange imageSideRange{1, std::numeric_limits<int>::max()};
// image.spp, --spp: 256 x 256 samples, far past any converged pixel (docs/performance.md's spp table
// stops at 1024).
constexpr IntegerRange sppRange{1, maxSamplesPerPixel};
// image.tile, --tile: no tile is wider than the widest image.
constexpr IntegerRange tileRange{1, maxImageSide};
// render.max_depth, --max-depth.
constexpr IntegerRange maxDepthRange{0, maxRecursionDepth};
// render.seed, --seed: a JSON integer the file can write exactly.
constexpr IntegerRange seedRange{0, std::numeric_limits<long long>::max()};
// render.leaf_size, --leaf-size.
constexpr IntegerRange leafSizeRange{1, 1 << 20};

enum class SettingsOrigin { sceneFile, commandLine };

// Checks render settings that flags may have changed after loading (image size and memory, spp a
// perfect square within sppRange, the adaptive limits, tileRange, maxDepthRange, threads >= 0, light
// samples a perfect square in [1, maxLightSamples]). Throws an input error naming the scene file and the
// JSON path (exit code 3) or a usage error naming the flag (exit code 2), per `origin`.
void validateRenderSettings(const RenderSettings& settings, SettingsOrigin origin, const std::string& sceneName);

}  // namespace tessera
