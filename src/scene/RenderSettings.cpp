#include "tessera/scene/RenderSettings.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"

#include <algorithm>
#include <cmath>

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
    const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(settings.spp))));
    if (settings.spp < 1 || side * side != settings.spp) {
        const int below = std::max(1, static_cast<int>(std::floor(std::sqrt(static_cast<double>(std::max(1, settings.spp))))));
        complain("/image/spp", "--spp",
                 "must be a perfect square (an n x n grid per pixel), got " + std::to_string(settings.spp) + "; try " +
                     std::to_string(below * below) + " or " + std::to_string((below + 1) * (below + 1)));
    }
    if (settings.tileSize < 1) {
        complain("/image/tile", "--tile", "must be >= 1, got " + std::to_string(settings.tileSize));
    }
    if (settings.maxDepth < 0 || settings.maxDepth > maxRecursionDepth) {
        complain("/render/max_depth", "--max-depth",
                 "must be in [0, " + std::to_string(maxRecursionDepth) + "], got " + std::to_string(settings.maxDepth));
    }
    if (settings.threads < 0) {
        complain("", "--threads", "must be >= 0 (0: all cores), got " + std::to_string(settings.threads));
    }
}

}  // namespace tessera
