#pragma once

#include "tessera/app/Command.hpp"
#include "tessera/bench/BenchTables.hpp"
#include "tessera/bench/EffectsBench.hpp"
#include "tessera/io/SceneLoader.hpp"

#include <string>
#include <utility>
#include <vector>

namespace tessera {

// `tessera bench ...` (docs/command-line.md): `bench rays SCENE` and `bench effects SCENE` measure
// one scene; `bench load MESH.obj` the load of an OBJ (io/MeshCache's cache included); `bench embree SCENE` (where Embree is built in) compares with Intel Embree; the tables
// of `make bench` (`bench leaf-size`, ..., and `bench rays` and `bench effects` without SCENE) and
// `bench all`. Not distributed: under mpirun every rank runs it on its own.
class BenchCommand final : public Command {
public:
    // Registers `bench` and its subcommands on `app`.
    explicit BenchCommand(CLI::App& app);
    // Runs the subcommand that was parsed and returns the exit code; `commandText` is the command
    // as typed, which the results quote. Throws Error for a bad scene or option.
    int run(const std::string& commandText) const;

private:
    void addTableCommands();
    // Runs the table (or `bench all`) that was parsed; false when none was.
    bool runTable(const BenchOptions& options, const std::string& commandText) const;

    // bench rays SCENE and bench embree SCENE (bench effects SCENE shares the scene)
    std::string scene_;
    int threads_ = 0;
    int repeats_ = 5;
    bool json_ = false;
    LoadOptions load_;
    CLI::App* rays_ = nullptr;
    CLI::App* embree_ = nullptr;
    // bench load MESH.obj
    std::string mesh_;
    bool noCache_ = false;
    CLI::App* loadCommand_ = nullptr;
    // bench effects SCENE
    EffectsBenchOptions effects_;
    CLI::App* effectsCommand_ = nullptr;
    // the tables and bench all
    BenchOptions tableOptions_;
    std::string csvPath_;                // --csv FILE for one table
    std::string folder_ = "docs/bench";  // --out FOLDER for all
    std::vector<std::pair<std::string, CLI::App*>> tables_;
    CLI::App* all_ = nullptr;
};

}  // namespace tessera
