#pragma once

#include "tessera/bench/Bench.hpp"

#include <string>

namespace tessera {

// `tessera bench embree`: the same primary rays as `bench rays`, traced by tessera and by Intel
// Embree 3 over the same triangles, with both build times, both throughputs, their ratio and the
// number of pixels whose hit differs (hit against miss, or distances apart by more than 1e-4
// relative). Built only when Embree is found; the scene must hold meshes only.
struct EmbreeComparison {
    std::string scene;
    std::string cpu;
    std::string embreeVersion;
    int threads = 0;
    int repeats = 0;
    std::size_t triangles = 0;
    std::size_t rays = 0;
    Measurement tesseraBuildSeconds;
    Measurement embreeBuildSeconds;
    Measurement tesseraMraysPerSecond;
    Measurement embreeMraysPerSecond;
    std::size_t differingPixels = 0;

    std::string toText() const;
};

// Whether this build has Embree (CMake found it). Without it `tessera bench embree` is not offered,
// and compareWithEmbree throws.
bool embreeIsBuiltIn();

EmbreeComparison compareWithEmbree(const std::string& scenePath, int threads, int repeats, const LoadOptions& options);

}  // namespace tessera
