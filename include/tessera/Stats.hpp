#pragma once

#include "tessera/Effects.hpp"

#include <cstdint>
#include <string>

namespace tessera {

// Rays traced, by kind. Each render thread counts into its own copy; copies are summed per tile.
struct RayCounters {
    std::uint64_t primary = 0;
    std::uint64_t shadow = 0;
    std::uint64_t reflection = 0;
    std::uint64_t refraction = 0;
    std::uint64_t cutout = 0;          // rays continued past a cut-out (opacity map) texel
    std::uint64_t textureLookups = 0;  // texture evaluations in shading and cut-out tests (not rays)

    std::uint64_t total() const { return primary + shadow + reflection + refraction + cutout; }
    RayCounters& operator+=(const RayCounters& other);
};

// What one `tessera render` did, for the summary and the --stats JSON file.
struct RenderStats {
    double loadSeconds = 0.0;
    double buildSeconds = 0.0;
    double renderSeconds = 0.0;
    double writeSeconds = 0.0;
    RayCounters rays;
    std::uint64_t nanPixels = 0;  // pixels where a non-finite sample was caught and dropped
    int width = 0;
    int height = 0;
    int spp = 0;
    std::size_t objects = 0;
    std::size_t triangles = 0;
    std::size_t lights = 0;
    std::size_t materials = 0;
    std::size_t texturesLoaded = 0;     // distinct image files decoded
    std::size_t textureBytes = 0;       // their texels in memory
    EffectSet effects;  // what the render traced, and why

    double mraysPerSecond() const;
    std::string toJson() const;   // keys documented in docs/command-line.md
    std::string summary() const;  // human-readable, several lines
};

}  // namespace tessera
