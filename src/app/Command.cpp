#include "tessera/app/Command.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>

namespace tessera {

Command::Command(CLI::App& app, const char* name, const char* description)
    : command_(app.add_subcommand(name, description)) {}

bool Command::parsed() const {
    return command_->parsed();
}

void printWarnings(const SceneDescription& description) {
    for (const std::string& warning : description.warnings) {
        std::fprintf(stderr, "tessera: warning: %s\n", warning.c_str());
    }
}

}  // namespace tessera
