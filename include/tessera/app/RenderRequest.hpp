#pragma once

#include "tessera/app/RenderFlags.hpp"
#include "tessera/io/ImageFile.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/EffectRequests.hpp"

#include <optional>
#include <string>

namespace tessera {

// What `tessera render` was given on its command line, as CLI11 parsed it (RenderCommand binds
// the options to it). Nothing here is checked yet beyond what CLI11 checks (types, --aov's names).
struct RenderOptions {
    std::string scenePath;
    std::string output;        // -o; empty: the scene file's image.output, or <scene>.png
    RenderFlags flags;
    std::string aov = "none";  // --aov: none, depth, normal, albedo or spp
    std::string statsPath;     // --stats; empty: no statistics file
    bool quiet = false;
    std::optional<int> frame;  // --frame K: frame K of the scene's animation, as a still
};

// A `tessera render` that has passed every check. The checks are made here and nowhere else, in
// two steps, so that each error is found before any work is spent that it would waste, and always
// in this order (the tests and the bad-input corpus rely on which error is reported first):
// (The whole-number flags were checked against their ranges as CLI11 parsed them: RenderFlags.hpp.)
//  1. the constructor, before the scene is loaded: -o (a known extension, a folder that exists and
//     can be written, a name that fits, not a folder, a special file or a read-only file), --stats
//     (the same, less the extension), neither of them the scene file nor both one file, --effects
//     (known names, effects that can take the request) and --aov. All usage errors (exit code 2).
//  2. fitScene, on the loaded scene: --frame (the scene is animated and has that frame; the scene
//     is posed at it), the render flags applied to the scene's settings and checked (image size
//     and memory, spp a perfect square; usage errors), without -o the output path: the file's
//     image.output (exit code 3 when it cannot be written) or <scene>.png (exit code 2); then no
//     output may be a file the scene was read from (description.inputFiles).
// The output paths are checked only where `writesOutputs` (rank 0 of an MPI job writes them).
class RenderRequest {
public:
    RenderRequest(const RenderOptions& options, bool writesOutputs);

    // Step 2 of the checks; contract: called once, on the scene loaded from scenePath() with
    // loadOptions(), before output() is read.
    void fitScene(SceneDescription& description);

    const std::string& scenePath() const { return options_.scenePath; }
    LoadOptions loadOptions() const { return options_.flags.loadOptions(); }
    // The --effects list's requests, to be laid over the scene file's.
    const EffectRequests& commandLineEffects() const { return commandLineEffects_; }
    Aov aov() const { return aov_; }
    // The image file, checked: -o's, the scene file's image.output or <scene>.png.
    const std::string& output() const { return output_; }
    // How 8-bit formats store the image: linear for the data AOVs (depth, normal, spp), sRGB for colors.
    PixelEncoding encoding() const;
    const std::string& statsPath() const { return options_.statsPath; }
    bool quiet() const { return options_.quiet; }

private:
    RenderOptions options_;
    bool writesOutputs_;
    EffectRequests commandLineEffects_;
    Aov aov_ = Aov::none;
    std::string output_;
};

}  // namespace tessera
