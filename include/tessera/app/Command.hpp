#pragma once

#include "tessera/io/SceneLoader.hpp"

namespace CLI {
class App;
}

namespace tessera {

// A subcommand of `tessera` (render, animate, info, bench): the derived class registers its options
// in its constructor, and CLI11 parses them into its members, so a command must outlive the parse
// and is not copyable. Each command has its own `run`, taking what it needs.
class Command {
public:
    Command(const Command&) = delete;
    Command& operator=(const Command&) = delete;

    // Whether the command line named this command.
    bool parsed() const;

protected:
    // Registers the subcommand `name` on `app`.
    Command(CLI::App& app, const char* name, const char* description);
    ~Command() = default;

    CLI::App& command() const { return *command_; }

private:
    CLI::App* command_;
};

// `--verbose` on a command that loads a scene: every warning in full rather than one line per kind,
// and the loader's notes (how each mesh was loaded).
void addVerboseFlag(CLI::App& command, bool& verbose);

// The scene loader's warnings (a missing MTL, a skipped face, ...) on stderr, for the commands that
// load a scene: one line per warning of a kind that occurs once, one line with a count and the first
// examples for a kind that occurs more often, every warning in full if `verbose` (io/Warnings.hpp),
// then, if `verbose`, the notes ("tessera: note: mesh cache: ...").
void printWarnings(const SceneDescription& description, bool verbose);

}  // namespace tessera
