#include "tessera/scene/RenderSettings.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

namespace {

std::string numberText(float value) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", static_cast<double>(value));
    return text;
}

bool isPerfectSquare(int n) {
    const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
    return n >= 1 && side * side == n;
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
    const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(settings.spp))));
    if (settings.spp < 1 || side * side != settings.spp) {
        const int below = std::max(1, static_cast<int>(std::floor(std::sqrt(static_cast<double>(std::max(1, settings.spp))))));
        complain("/image/spp", "--spp",
                 "must be a perfect square (an n x n grid per pixel), got " + std::to_string(settings.spp) + "; try " +
                     std::to_string(below * below) + " or " + std::to_string((below + 1) * (below + 1)));
    }
    const AdaptiveSampling& adaptive = settings.adaptive;
    if (adaptive.on) {
        const int low = adaptive.minSpp;
        if (low < 4 || low > maxSamplesPerPixel || !isPerfectSquare(low)) {
            complain("/image/adaptive/min_spp", "--min-spp",
                     "must be a perfect square in [4, " + std::to_string(maxSamplesPerPixel) +
                         "] (an n x n grid with n >= 2, whose samples can disagree), got " + std::to_string(low));
        }
        // The grids a refinement reaches: min_spp times 1, 4, 16, ...
        long long below = low;
        while (below * 4 <= adaptive.maxSpp && below * 4 <= maxSamplesPerPixel) {
            below *= 4;
        }
        if (adaptive.maxSpp != below) {
            const std::string limits = "must be min_spp (" + std::to_string(low) +
                                       ") times a power of 4 (each refinement quarters the cells of the grid), at most " +
                                       std::to_string(maxSamplesPerPixel) + ", got " + std::to_string(adaptive.maxSpp);
            const bool roomAbove = below * 4 <= maxSamplesPerPixel && adaptive.maxSpp > low;
            complain("/image/adaptive/max_spp", "--max-spp",
                     limits + "; try " + std::to_string(below) + (roomAbove ? " or " + std::to_string(below * 4) : ""));
        }
        if (!(adaptive.threshold >= 0.0f && adaptive.threshold <= 1.0f)) {
            complain("/image/adaptive/threshold", "--adaptive-threshold",
                     "must be in [0, 1] (a standard error of image values in [0, 1]), got " + numberText(adaptive.threshold));
        }
        if (settings.sampling != Sampling::jittered) {
            complain("/image/sampling", "--sampling/--no-jitter",
                     std::string("adaptive sampling refines a jittered grid, got ") + samplingName(settings.sampling) +
                         "; use jittered or turn adaptive sampling off");
        }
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
