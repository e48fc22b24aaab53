#pragma once

#include "tessera/app/Command.hpp"
#include "tessera/app/RenderFlags.hpp"

#include <string>

namespace tessera {

class Distribution;

// `tessera animate SCENE.json [options]` (docs/animation.md): the frames of a scene's animation
// into a folder, skipping those already on disk. Takes the render flags, less those for one image
// (-o is a folder; no --aov, --stats or --frame), and selects frames with --frames and --shard.
// Under MPI the ranks share the frames.
class AnimateCommand final : public Command {
public:
    // Registers `animate` and its options on `app`.
    explicit AnimateCommand(CLI::App& app);
    // Renders as parsed and returns the exit code; throws Error for what the user must fix.
    int run(Distribution& distribution) const;

private:
    std::string scenePath_;
    std::string output_;  // -o: the folder; empty: the scene file's name without .json
    std::string frames_;  // --frames A:B
    std::string shard_;   // --shard I/N
    bool force_ = false;
    bool quiet_ = false;
    bool verbose_ = false;
    RenderFlags flags_;
};

}  // namespace tessera
