#include "tessera/app/Command.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>

namespace tessera {

Command::Command(CLI::App& app, const char* name, const char* description)
    : command_(app.add_subcommand(name, description)) {}

bool Command::parsed() const {
    return command_->parsed();
}

void addVerboseFlag(CLI::App& command, bool& verbose) {
    command.add_flag("--verbose", verbose,
                     "Print every warning in full (repeated ones are otherwise counted), and how each mesh was "
                     "loaded (the mesh cache)");
}

void printWarnings(const SceneDescription& description, bool verbose) {
    for (const std::string& line : warningLines(description.warnings, verbose)) {
        std::fprintf(stderr, "tessera: warning: %s\n", line.c_str());
    }
    if (verbose) {
        for (const std::string& note : description.notes) {
            std::fprintf(stderr, "tessera: note: %s\n", note.c_str());
        }
    }
}

}  // namespace tessera
