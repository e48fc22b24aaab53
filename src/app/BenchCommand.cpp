#include "tessera/app/BenchCommand.hpp"

#include "tessera/app/InterruptWatcher.hpp"
#include "tessera/app/RenderFlags.hpp"
#include "tessera/bench/Bench.hpp"
#include "tessera/bench/EmbreeBench.hpp"
#include "tessera/bench/LoadBench.hpp"
#include "tessera/io/AtomicFile.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>

namespace tessera {

BenchCommand::BenchCommand(CLI::App& app) : Command(app, "bench", "Measure tessera on a scene") {
    command().require_subcommand(1);
    rays_ = command().add_subcommand(
        "rays", "Primary and shadow ray throughput of a scene's trees (closest and any hit), apart from shading");
    rays_->add_option("scene", scene_, "Scene file (JSON); without it, the rays table (--scene, --quick)");
    rays_->add_option("-t,--threads", threads_, "Threads (0: all cores)")->check(threadCountCheck());
    rays_->add_option("--repeats", repeats_, "Measured repeats after one warm-up pass")->check(CLI::Range(1, 1000));
    rays_->add_flag("--json", json_, "Print JSON instead of text");
    addTreeOptions(*rays_, load_);

    effectsCommand_ = command().add_subcommand(
        "effects", "Render time and rays of each kind with the effects the scene needs, with all, and with each off");
    effectsCommand_->add_option("scene", scene_, "Scene file (JSON); without it, the effects table (--scene, --quick)");
    effectsCommand_->add_option("-t,--threads", effects_.threads, "Threads (0: all cores)")->check(threadCountCheck());
    effectsCommand_->add_option("--repeats", effects_.repeats, "Timed renders of each variant after one warm-up render")
        ->check(CLI::Range(1, 1000));
    effectsCommand_->add_option("--width", effects_.width, "Image width in pixels; overrides the scene file")
        ->check(withinRange(imageSideRange));
    effectsCommand_->add_option("--height", effects_.height, "Image height in pixels; overrides the scene file")
        ->check(withinRange(imageSideRange));
    effectsCommand_->add_option("--spp", effects_.spp, "Samples per pixel, a perfect square; overrides the scene file")
        ->check(withinRange(sppRange));
    effectsCommand_->add_option("--effects", effects_.effects, "One more variant to time, with this effect list");
    addTreeOptions(*effectsCommand_, effects_.load);

    loadCommand_ = command().add_subcommand(
        "load", "Load time of an OBJ beside tinyobjloader's parse of it, its tree build, and its load from the "
                "mesh cache");
    loadCommand_->add_option("mesh", mesh_, "OBJ file")->required();
    loadCommand_->add_option("-t,--threads", threads_, "Threads for the tree builds (0: all cores)")
        ->check(threadCountCheck());
    loadCommand_->add_option("--repeats", repeats_, "Measured repeats after one warm-up pass")->check(CLI::Range(1, 1000));
    loadCommand_->add_flag("--no-cache", noCache_, "Leave out the rows of the mesh cache");

    addTableCommands();

    if (embreeIsBuiltIn()) {
        embree_ = command().add_subcommand(
            "embree", "The same primary rays traced by tessera and by Intel Embree, with build times and differing hits");
        embree_->add_option("scene", scene_, "Scene file (JSON) of triangle meshes")->required();
        embree_->add_option("-t,--threads", threads_, "Threads (0: all cores)")->check(threadCountCheck());
        embree_->add_option("--repeats", repeats_, "Measured repeats after one warm-up pass")->check(CLI::Range(1, 1000));
        addTreeOptions(*embree_, load_);
    }
}

// `tessera bench leaf-size|tile-size|...|effects` and `tessera bench all`.
void BenchCommand::addTableCommands() {
    const std::map<std::string, std::string> descriptions = {
        {"leaf-size", "Leaf size 2 to 256 and no tree: build and render time, SAH cost, visits per ray"},
        {"tile-size", "Tile size 8 to 1024 px against render time"},
        {"threads", "Render time on 1 to all cores, with speed-up and efficiency"},
        {"spp", "spp 1 to 64 for jittered, regular and random sampling: time and error against 1024 spp"},
        {"light-samples", "Light samples 1 to 256 per shading point: time and error against 1024"},
        {"adaptive", "Adaptive against uniform jittered sampling on default, cornell, textured and --scene: time, "
                     "mean spp and error against 1024 spp"},
        {"depth", "max_depth 0 to 16: time and error against depth 32"},
        {"builder", "Midpoint against SAH: build and render time, SAH cost, identical images"},
        {"intersector", "Moller-Trumbore against watertight, plain box test against robust: time and leaked rays"},
        {"rays", "Primary and shadow Mrays/s on icosphere7 and the scene"},
        {"effects", "The effects table of the scene (as bench effects)"},
        {"texture-filter", "Bilinear against trilinear texture lookups at 1, 4 and 16 spp on a receding plane and "
                           "textured: time and error against 1024 spp"},
    };
    const auto common = [&](CLI::App& table) {
        // The light-samples table needs emitters, which the kitchen has not.
        if (table.get_name() == "light-samples") {
            table.add_option("--scene", tableOptions_.areaLightScene,
                             "Scene file (JSON) with area lights; default scenes/cornell-area.json");
        } else if (table.get_name() != "texture-filter") {  // its two scenes are fixed
            table.add_option("--scene", tableOptions_.scene, "Scene file (JSON); default scenes/bench/kitchen.json");
        }
        table.add_flag("--quick", tableOptions_.quick, "3 repeats instead of 5, smaller images");
        if (table.get_option_no_throw("--threads") == nullptr) {  // bench rays and effects have theirs
            table.add_option("-t,--threads", tableOptions_.threads, "Threads (0: all cores)")
                ->check(threadCountCheck());
        }
    };
    for (const std::string& name : benchTableNames()) {
        // `bench rays SCENE` and `bench effects SCENE` exist already: without their SCENE argument
        // they make the table.
        CLI::App* table = nullptr;
        for (CLI::App* existing : command().get_subcommands([](CLI::App*) { return true; })) {
            table = existing->get_name() == name ? existing : table;
        }
        if (table == nullptr) {
            table = command().add_subcommand(name, descriptions.at(name));
        }
        common(*table);
        table->add_option("--csv", csvPath_, "Also write the table as CSV to this file");
        tables_.emplace_back(name, table);
    }
    all_ = command().add_subcommand(
        "all", "Every table: results.md (machine at the top), a CSV per table and gnuplot plots into --out");
    common(*all_);
    all_->add_option("--out", folder_, "Folder for the results (default docs/bench)");
}

bool BenchCommand::runTable(const BenchOptions& options, const std::string& commandText) const {
    if (all_->parsed()) {
        runAllBenchTables(options, folder_, commandText);
        std::printf("wrote %s/results.md\n", folder_.c_str());
        return true;
    }
    for (const auto& [name, command] : tables_) {
        if (!command->parsed()) {
            continue;
        }
        if (!csvPath_.empty()) {
            checkFileWritable(csvPath_, ExitCode::usage);
        }
        const BenchTable table = runBenchTable(name, options);
        std::printf("%s\ncommand: %s\n", table.toMarkdown().c_str(), commandText.c_str());
        if (!csvPath_.empty()) {
            const std::string csv = table.toCsv();
            writeFileAtomically(csv.data(), csv.size(), csvPath_);
        }
        return true;
    }
    return false;
}

int BenchCommand::run(const std::string& commandText) const {
    // A signal ends the benchmark at once, with exit code 130 (first, before any OpenMP thread).
    const InterruptWatcher interrupts("the benchmark did not finish");
    if (embree_ != nullptr && embree_->parsed()) {
        std::fputs(compareWithEmbree(scene_, threads_, repeats_, load_).toText().c_str(), stdout);
        return 0;
    }
    if (loadCommand_->parsed()) {
        std::printf("%s\ncommand: %s\n", loadTable(mesh_, repeats_, threads_, !noCache_).toMarkdown().c_str(),
                    commandText.c_str());
        return 0;
    }
    // `bench rays` and `bench effects` make their table without a SCENE, with their own --threads.
    const bool oneScene = rays_->parsed() || effectsCommand_->parsed();
    BenchOptions options = tableOptions_;
    if (rays_->parsed()) {
        options.threads = threads_;
    } else if (effectsCommand_->parsed()) {
        options.threads = effects_.threads;
    }
    if ((!oneScene || scene_.empty()) && runTable(options, commandText)) {
        return 0;
    }
    if (rays_->parsed()) {
        const RayBenchmark result = benchmarkRays(scene_, threads_, repeats_, load_);
        if (json_) {
            std::fputs(result.toJson().c_str(), stdout);
        } else {
            std::printf("%scommand   %s\n", result.toText().c_str(), commandText.c_str());
        }
        return 0;
    }
    const EffectsBenchmark result = benchmarkEffects(scene_, effects_);  // bench effects SCENE
    std::printf("%scommand      %s\n", result.toText().c_str(), commandText.c_str());
    return 0;
}

}  // namespace tessera
