#include "tessera/scene/RenderSettings.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace tessera {

const char* samplingName(Sampling sampling) {
    switch (sampling) {
        case Sampling::jittered: return "jittered";
        case Sampling::regular: return "regular";
        case Sampling::random: return "random";
    }
    return "jittered";
}

std::optional<Sampling> samplingFromName(const std::string& name) {
    for (const Sampling sampling : {Sampling::jittered, Sampling::regular, Sampling::random}) {
        if (name == samplingName(sampling)) {
            return sampling;
        }
    }
    return std::nullopt;
}

const char* textureFilterName(TextureFilter filter) {
    return filter == TextureFilter::bilinear ? "bilinear" : "trilinear";
}

std::optional<TextureFilter> textureFilterFromName(const std::string& name) {
    for (const TextureFilter filter : allTextureFilters) {
        if (name == textureFilterName(filter)) {
            return filter;
        }
    }
    return std::nullopt;
}

std::string IntegerRange::refusal(const std::string& got) const {
    return "must be in [" + std::to_string(low) + ", " + std::to_string(high) + "], got " + got;
}

namespace {

std::string numberText(float value) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", static_cast<double>(value));
    return text;
}

bool isPowerOfTwo(int n) {
    return n >= 1 && (n & (n - 1)) == 0;
}

bool isPerfectSquare(int n) {
    const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
    return n >= 1 && side * side == n;
}

// "5; try 4 or 9": the value and the perfect squares on either side of it, none above `largest`
// (a perfect square).
std::string nearSquares(int n, int largest = std::numeric_limits<int>::max()) {
    if (n >= largest) {
        return std::to_string(n) + "; try " + std::to_string(largest);
    }
    const int below = std::max(1, static_cast<int>(std::floor(std::sqrt(static_cast<double>(std::max(1, n))))));
    return std::to_string(n) + "; try " + std::to_string(below * below) + " or " + std::to_string((below + 1) * (below + 1));
}

}  // namespace

void validateRenderSettings(const RenderSettings& settings, SettingsOrigin origin, const std::string& sceneName) {
    const bool fromFile = origin == SettingsOrigin::sceneFile;
    const auto complain = [&](const char* sceneKey, const char* flag, const std::string& what) {
        if (fromFile) {
            throw inputError(sceneName, sceneKey, what);
        }
        throw usageError(std::string(flag) + ": " + what);
    };
    const ExitCode code = fromFile ? ExitCode::badInput : ExitCode::usage;
    try {
        checkImageSize(settings.width, settings.height, code);
    } catch (const Error& error) {
        complain("/image", "--width/--height", error.what());
    }
    if (!sppRange.contains(settings.spp)) {
        complain("/image/spp", "--spp", sppRange.refusal(std::to_string(settings.spp)));
    }
    if (!isPerfectSquare(settings.spp)) {
        complain("/image/spp", "--spp", "must be a perfect square (an n x n grid per pixel), got " + nearSquares(settings.spp));
    }
    const AdaptiveSampling& adaptive = settings.adaptive;
    if (adaptive.on) {
        const int low = adaptive.minSpp;
        // A pixel's samples come from its own sequence, not a grid (SampleSequence): a power of 2 is
        // a stratified prefix of it, a perfect square the count of an n x n grid; at least 2, whose
        // samples can disagree.
        if (low < 2 || low > maxSamplesPerPixel || !(isPowerOfTwo(low) || isPerfectSquare(low))) {
            complain("/image/adaptive/min_spp", "--min-spp",
                     "must be a power of 2 or a perfect square in [2, " + std::to_string(maxSamplesPerPixel) +
                         "] (at least 2 samples, which can disagree), got " + std::to_string(low));
        }
        // The counts a pixel's rounds reach: min_spp times 1, 2, 4, ...
        long long below = low;
        while (below * 2 <= adaptive.maxSpp && below * 2 <= maxSamplesPerPixel) {
            below *= 2;
        }
        if (adaptive.maxSpp != below) {
            const std::string limits = "must be min_spp (" + std::to_string(low) +
                                       ") times a power of 2 (each round doubles a pixel's samples), at most " +
                                       std::to_string(maxSamplesPerPixel) + ", got " + std::to_string(adaptive.maxSpp);
            const bool roomAbove = below * 2 <= maxSamplesPerPixel && adaptive.maxSpp > low;
            complain("/image/adaptive/max_spp", "--max-spp",
                     limits + "; try " + std::to_string(below) + (roomAbove ? " or " + std::to_string(below * 2) : ""));
        }
        if (!(adaptive.threshold >= 0.0f && adaptive.threshold <= 1.0f)) {
            complain("/image/adaptive/threshold", "--adaptive-threshold",
                     "must be in [0, 1] (a standard error over the root of the samples, of image values in "
                     "[0, 1]), got " + numberText(adaptive.threshold));
        }
        if (!(adaptive.contrast >= 0.0f && adaptive.contrast <= 1.0f)) {
            complain("/image/adaptive/contrast", "--adaptive-contrast",
                     "must be in [0, 1] (a difference of image values in [0, 1]; 1 turns the neighbour test off), got " +
                         numberText(adaptive.contrast));
        }
        if (settings.sampling != Sampling::jittered) {
            complain("/image/sampling", "--sampling/--no-jitter",
                     std::string("adaptive sampling takes stratified samples of its own, got ") + samplingName(settings.sampling) +
                         "; use jittered or turn adaptive sampling off");
        }
    }
    if (!tileRange.contains(settings.tileSize)) {
        complain("/image/tile", "--tile", tileRange.refusal(std::to_string(settings.tileSize)));
    }
    if (!maxDepthRange.contains(settings.maxDepth)) {
        complain("/render/max_depth", "--max-depth", maxDepthRange.refusal(std::to_string(settings.maxDepth)));
    }
    if (settings.lightSamples < 1 || settings.lightSamples > maxLightSamples || !isPerfectSquare(settings.lightSamples)) {
        complain("/render/light_samples", "--light-samples",
                 "must be a perfect square in [1, " + std::to_string(maxLightSamples) +
                     "] (an n x n grid over the area lights per shading point), got " + nearSquares(settings.lightSamples, maxLightSamples));
    }
    if (settings.threads < 0) {
        complain("", "--threads", "must be >= 0 (0: all cores), got " + std::to_string(settings.threads));
    }
}

}  // namespace tessera
