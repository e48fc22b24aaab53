#include "tessera/scene/RenderSettings.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"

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

std::string IntegerRange::refusal(const std::string& got) const {
    return "must be in [" + std::to_string(low) + ", " + std::to_string(high) + "], got " + got;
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
    if (!sppRange.contains(settings.spp)) {
        complain("/image/spp", "--spp", sppRange.refusal(std::to_string(settings.spp)));
    }
    const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(settings.spp))));
    if (side * side != settings.spp) {
        const int below = static_cast<int>(std::floor(std::sqrt(static_cast<double>(settings.spp))));
        complain("/image/spp", "--spp",
                 "must be a perfect square (an n x n grid per pixel), got " + std::to_string(settings.spp) + "; try " +
                     std::to_string(below * below) + " or " + std::to_string((below + 1) * (below + 1)));
    }
    if (!tileRange.contains(settings.tileSize)) {
        complain("/image/tile", "--tile", tileRange.refusal(std::to_string(settings.tileSize)));
    }
    if (!maxDepthRange.contains(settings.maxDepth)) {
        complain("/render/max_depth", "--max-depth", maxDepthRange.refusal(std::to_string(settings.maxDepth)));
    }
    if (settings.threads < 0) {
        complain("", "--threads", "must be >= 0 (0: all cores), got " + std::to_string(settings.threads));
    }
}

}  // namespace tessera
