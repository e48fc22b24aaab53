#pragma once

#include "tessera/render/Effects.hpp"
#include "tessera/render/PixelSampler.hpp"
#include "tessera/render/RayCounters.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

namespace tessera {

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
    int spp = 0;                   // the uniform grid's, or adaptive sampling's min_spp
    AdaptiveSampling adaptive;     // off for uniform sampling
    SampleTally samples;           // what the pixels took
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
