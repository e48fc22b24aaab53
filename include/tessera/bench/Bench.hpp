#pragma once

#include "tessera/io/SceneLoader.hpp"

#include <string>
#include <vector>

namespace tessera {

// Median, minimum and maximum of repeated measurements.
struct Measurement {
    double median = 0.0;
    double min = 0.0;
    double max = 0.0;

    static Measurement of(std::vector<double> samples);
};

// `tessera bench rays`: the ray throughput of a scene's trees, apart from shading. After one warm-up
// pass, each repeat traces one primary ray per pixel center (closest hit), then one shadow ray per hit
// toward the first light (any hit), as tinybvh's speed test and Embree's benchmarks do.
struct RayBenchmark {
    std::string scene;
    std::string cpu;
    int threads = 0;
    int repeats = 0;
    int width = 0;
    int height = 0;
    std::size_t triangles = 0;
    std::size_t treeBytes = 0;     // triangles, attributes and trees of every mesh
    Measurement buildSeconds;      // all trees of the scene, over `repeats` loads
    Measurement primaryMraysPerSecond;
    Measurement shadowMraysPerSecond;
    std::size_t primaryRays = 0;   // per repeat
    std::size_t primaryHits = 0;
    std::size_t shadowRays = 0;    // per repeat (0 when the scene has no light)
    std::size_t shadowBlocked = 0;

    std::string toText() const;
    std::string toJson() const;
};

// Throws Error for a scene that cannot be loaded. threads = 0 uses every core; repeats >= 1.
RayBenchmark benchmarkRays(const std::string& scenePath, int threads, int repeats, const LoadOptions& options);

// The build time of a scene's trees over `repeats` loads, after one warm-up load that also pays for
// the first touch of the memory the allocator hands out, which the timed loads reuse.
Measurement measureSceneBuilds(const std::string& scenePath, int repeats, const LoadOptions& options);

// The processor's model name (from /proc/cpuinfo), or "unknown".
std::string cpuModel();

}  // namespace tessera
