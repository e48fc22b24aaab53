#pragma once

#include "tessera/io/SceneLoader.hpp"
#include "tessera/scene/EffectRequests.hpp"
#include "tessera/scene/RenderSettings.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace CLI {
class App;
class Validator;
}

namespace tessera {

// The flags that override how a scene file asks to be rendered, shared by `tessera render` and
// `tessera animate` (docs/command-line.md): image size, samples (uniform or adaptive), tiles, threads, depth, seed, the
// trees (given before loading, since the trees are built as meshes are read) and the effects.
// Unset flags leave the scene file's values alone.
struct RenderFlags {
    std::optional<int> width, height, spp, tile, threads, maxDepth;
    std::optional<int> lightSamples;   // --light-samples
    bool adaptive = false;                       // --adaptive
    std::optional<int> minSpp, maxSpp;           // --min-spp, --max-spp (turn adaptive sampling on)
    std::optional<float> adaptiveThreshold;      // --adaptive-threshold (likewise)
    std::optional<float> adaptiveContrast;       // --adaptive-contrast (likewise)
    std::optional<std::uint64_t> seed;
    bool noJitter = false;
    std::optional<Sampling> sampling;  // --sampling, on `render` only (addSamplingTo)
    std::optional<TextureFilter> textureFilter;  // --texture-filter
    LoadOptions load;                  // --leaf-size, --bvh, --intersector, --eye, --look-at, --fov
    std::string effects;               // --effects LIST, read by parseEffectList

    // Registers the flags on `command`; they write into this object, which must outlive the parse.
    void addTo(CLI::App& command);
    // Registers --sampling, which excludes --no-jitter (its regular sampling). Call after addTo.
    void addSamplingTo(CLI::App& command);

    // Overrides the loaded scene's render settings with the flags that were given, then checks
    // the result (image size and memory, spp a perfect square, tile, max depth, threads): a usage
    // error naming the flag, since the file's own values were checked when it was loaded.
    void applyTo(SceneDescription& description, const std::string& scenePath) const;
    // The flags' values in place of the settings' where they were given, unchecked.
    void overrideSettings(RenderSettings& settings) const;
    // `load`, with the flags' overrides of the render settings (LoadOptions::renderOverrides), so
    // that the load's memory budget sets aside the image that will be rendered.
    LoadOptions loadOptions() const;
};

// The check of a whole-number flag within a setting's range, worded as its scene key's refusal:
// "--spp: must be in [1, 65536], got 70000" (a CLI::ValidationError, exit code 2).
CLI::Validator withinRange(const IntegerRange& range);
// The check of --threads: 0 (all cores) up to the CPUs this process may run on. Render threads never
// wait on anything but each other, so one beyond the CPUs adds a stack and no speed, and tens of
// thousands would exhaust what the system can create; the image is the same for any count.
CLI::Validator threadCountCheck();

// --leaf-size, --bvh and --intersector, on their own for the `bench` commands.
void addTreeOptions(CLI::App& command, LoadOptions& load);

// The user's folder of the mesh cache (io/MeshCache): $XDG_CACHE_HOME/tessera, else
// $HOME/.cache/tessera (the XDG Base Directory Specification; a relative XDG_CACHE_HOME is
// ignored, as it says); "" when neither variable gives one.
std::string userMeshCacheFolder();

// The mesh cache for a command that loads scenes: `load.meshCacheFolder` is the user's folder,
// and `--no-cache` empties it (meshes are then parsed and built, and nothing is cached).
void addMeshCacheOption(CLI::App& command, LoadOptions& load);

// `--effects LIST` with the help of `render`, `animate` and `info`.
void addEffectsOption(CLI::App& command, std::string& list);

// The requests of an --effects list (none for ""). Throws a usage error for a bad list.
EffectRequests parseEffectList(const std::string& list);

}  // namespace tessera
