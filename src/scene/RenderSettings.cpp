#include "tessera/scene/RenderSettings.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"

#include <cmath>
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

std::string IntegerRange::refusal(const std::string& got) const {
    return "must be in [" + std::to_string(low) + ", " + std::to_string(high) + "], got " + got;
}

namespace {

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
