#pragma once

#include "tessera/app/Command.hpp"
#include <string>

namespace tessera {

// `tessera info SCENE.json [--effects LIST]` (docs/command-line.md): what a scene file holds (objects
// by type, triangles, materials, lights, textures, bounds, image, camera, output, animation) and
// which effects a render would trace, without rendering.
class InfoCommand final : public Command {
public:
    // Registers `info` and its options on `app`.
    explicit InfoCommand(CLI::App& app);
    // Prints the description on stdout and returns the exit code; throws Error for a bad scene.
    int run() const;

private:
    std::string scenePath_;
    std::string effects_;  // --effects LIST
    bool verbose_ = false;  // --verbose
    LoadOptions load_;      // the mesh cache, or none with --no-cache
};

}  // namespace tessera
