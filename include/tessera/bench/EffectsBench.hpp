#pragma once

#include "tessera/bench/Bench.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Effects.hpp"
#include "tessera/render/RayCounters.hpp"

#include <optional>
#include <string>
#include <vector>

namespace tessera {

// What `tessera bench effects` renders beyond the scene file: the overrides keep a run short.
struct EffectsBenchOptions {
    int threads = 0;  // 0: every core
    int repeats = 3;  // timed renders of each variant, after one warm-up render of each
    std::optional<int> width, height, spp;
    std::string effects;  // --effects: one more variant with this list (empty: none)
    LoadOptions load;
};

// One way of rendering the scene: a set of effect requests on top of the scene file's.
struct EffectsVariant {
    std::string name;  // "auto", "all", "-shadows", ... or the --effects list
    EffectSet effects;
    Measurement renderSeconds;
    RayCounters rays;                        // of one render (every render of a variant traces the same)
    std::size_t pixelsDifferingFromAll = 0;  // exact float comparison with the image of `all`
};

// `tessera bench effects`: the render time and the rays of each kind of the scene rendered with the
// effects it needs (auto), with every effect's work at every hit (all, the general tracer), and with
// each effect that auto turns on switched off alone. The variants' timed renders are interleaved, so
// that a drift of the machine's speed touches them alike.
struct EffectsBenchmark {
    std::string scene;
    std::string cpu;
    int threads = 0;
    int repeats = 0;
    int width = 0;
    int height = 0;
    int spp = 0;
    int maxDepth = 0;
    std::vector<EffectsVariant> variants;  // auto, all, each "-name", then the --effects list
    std::vector<std::string> offInAuto;    // switching these off would change nothing
    std::vector<std::string> reportedOnly; // on in auto, but not something a render can switch off

    std::string toText() const;
};

// Throws Error for a scene that cannot be loaded (exit code 3) or bad options (exit code 2).
EffectsBenchmark benchmarkEffects(const std::string& scenePath, const EffectsBenchOptions& options);

}  // namespace tessera
