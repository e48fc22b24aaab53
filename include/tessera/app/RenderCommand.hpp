#pragma once

#include "tessera/app/Command.hpp"
#include "tessera/app/RenderRequest.hpp"

namespace tessera {

class Distribution;

// `tessera render SCENE.json [options]` (docs/command-line.md): one image of a scene file, or one
// of its AOVs, and optionally its statistics as JSON. Under MPI the ranks share the tiles.
class RenderCommand final : public Command {
public:
    // Registers `render` and its options on `app`.
    explicit RenderCommand(CLI::App& app);
    // Renders as parsed and returns the exit code; throws Error for what the user must fix.
    int run(Distribution& distribution) const;

private:
    RenderOptions options_;
    bool verbose_ = false;
};

}  // namespace tessera
