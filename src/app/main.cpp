// The tessera command line: `tessera render` and `tessera info` (docs/command-line.md).
#include "tessera/app/AnimationRender.hpp"
#include "tessera/app/Distributed.hpp"
#include "tessera/bench/Bench.hpp"
#include "tessera/bench/BenchTables.hpp"
#include "tessera/bench/EffectsBench.hpp"
#include "tessera/io/AtomicFile.hpp"
#ifdef TESSERA_HAVE_EMBREE
#include "tessera/bench/EmbreeBench.hpp"
#endif
#include "tessera/app/InterruptWatcher.hpp"
#include "tessera/app/Progress.hpp"
#include "tessera/app/RenderStats.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/io/FrameSet.hpp"
#include "tessera/io/ImageFile.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Renderer.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

namespace {

using namespace tessera;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

struct RenderOptions {
    std::string scenePath;
    std::string output;
    std::optional<int> width, height, spp, tile, threads, maxDepth;
    std::optional<std::uint64_t> seed;
    bool noJitter = false;
    std::optional<Sampling> sampling;  // --sampling
    std::string aov = "none";
    std::string statsPath;
    bool quiet = false;
    std::string effects;  // --effects LIST
    LoadOptions load;
    std::optional<int> frame;  // --frame K: frame K of the scene's animation
};

// `--effects LIST` on `render`, `info` and `bench effects` (docs/command-line.md).
void addEffectsOption(CLI::App& command, std::string& list) {
    command.add_option("--effects", list,
                       "Effects to turn off (-name), force (+name) or all forced (all), comma-separated, "
                       "e.g. --effects=-shadows,-refraction; overrides the scene file's \"effects\"");
}

// The requests of an --effects list (none for ""). Throws a usage error for a bad list.
EffectRequests parseEffectList(const std::string& list) {
    EffectRequests requests;
    if (!list.empty()) {
        applyEffectList(list, "--effects", requests);
    }
    return requests;
}

// --leaf-size, --bvh and --intersector, shared by `render` and `bench`.
void addTreeOptions(CLI::App& command, LoadOptions& load) {
    command.add_option("--leaf-size", load.maxLeafSize, "Most triangles per tree leaf; overrides the scene file")
        ->check(CLI::Range(1, 1 << 20));
    const std::map<std::string, AABBoxTree::Builder> builders = {{"sah", AABBoxTree::Builder::sah},
                                                                 {"midpoint", AABBoxTree::Builder::midpoint}};
    command.add_option("--bvh", load.builder, "Tree builder: sah (default) or midpoint; overrides the scene file")
        ->transform(CLI::CheckedTransformer(builders, CLI::ignore_case));
    const std::map<std::string, TriangleTest> tests = {{"watertight", TriangleTest::watertight},
                                                       {"mt", TriangleTest::mollerTrumbore}};
    command.add_option("--intersector", load.triangleTest,
                       "Ray/triangle test: watertight (default) or mt (Moller-Trumbore); overrides the scene file")
        ->transform(CLI::CheckedTransformer(tests, CLI::ignore_case));
}

// --sampling on `render`: jittered, regular or random (docs/command-line.md).
CLI::Option* addSamplingOption(CLI::App& command, std::optional<Sampling>& sampling) {
    const std::map<std::string, Sampling> names = {
        {"jittered", Sampling::jittered}, {"regular", Sampling::regular}, {"random", Sampling::random}};
    return command
        .add_option("--sampling", sampling,
                    "Samples in a pixel: jittered (one per grid cell, default), regular (cell centers) or random "
                    "(uniform over the pixel); overrides the scene file")
        ->transform(CLI::CheckedTransformer(names, CLI::ignore_case));
}

void printWarnings(const std::vector<std::string>& warnings) {
    for (const std::string& warning : warnings) {
        std::fprintf(stderr, "tessera: warning: %s\n", warning.c_str());
    }
}

void applyOverrides(const RenderOptions& options, RenderSettings& settings) {
    if (options.width) settings.width = *options.width;
    if (options.height) settings.height = *options.height;
    if (options.spp) settings.spp = *options.spp;
    if (options.tile) settings.tileSize = *options.tile;
    if (options.threads) settings.threads = *options.threads;
    if (options.maxDepth) settings.maxDepth = *options.maxDepth;
    if (options.seed) settings.seed = *options.seed;
    if (options.noJitter) settings.sampling = Sampling::regular;
    if (options.sampling) settings.sampling = *options.sampling;
}

Aov parseAov(const std::string& name) {
    const std::map<std::string, Aov> names = {
        {"none", Aov::none}, {"depth", Aov::depth}, {"normal", Aov::normal}, {"albedo", Aov::albedo}};
    return names.at(name);  // CLI11 has already checked the name against the same set
}

// Ctrl-C (SIGINT) or SIGTERM during `render`: the render stops, nothing is written, and the exit
// code is 130 (docs/reliability.md). Thrown once the render has stopped.
Error interruptedError(const InterruptWatcher& watcher) {
    const char* name = watcher.signalReceived() == SIGTERM ? "SIGTERM" : "SIGINT";
    return Error(ExitCode::interrupted, std::string("interrupted by ") + name + "; no image written");
}

// Under MPI (`group.distributed()`), every rank loads the scene and renders the tiles rank 0 hands
// out; rank 0 alone checks and writes the outputs (docs/distributed.md).
int runRender(const RenderOptions& options, const ProcessGroup& group) {
    // From here on Ctrl-C requests `cancel` instead of killing the process; the watcher blocks the
    // signals before the first OpenMP thread exists (the tree build is the first parallel region).
    // Under MPI the ranks keep the signals' default action: mpirun stops them all, and the atomic
    // write leaves no partial file.
    CancelFlag cancel;
    std::optional<InterruptWatcher> watcher;
    if (!group.distributed()) {
        watcher.emplace(cancel);
    }

    // Fail on a bad output path before any time is spent loading or rendering.
    if (!options.output.empty() && group.isRoot()) {
        checkOutputWritable(options.output, ExitCode::usage);
    }
    if (!options.statsPath.empty() && group.isRoot()) {
        checkFileWritable(options.statsPath, ExitCode::usage);
    }
    const EffectRequests commandLineEffects = parseEffectList(options.effects);

    RenderStats stats;
    const auto loadStart = Clock::now();
    SceneDescription description = loadSceneFile(options.scenePath, options.load);
    if (cancel.requested()) {
        throw interruptedError(*watcher);  // loading is not cancellable; stop before the render starts
    }
    stats.buildSeconds = description.buildSeconds;
    stats.loadSeconds = secondsSince(loadStart) - description.buildSeconds;
    printWarnings(description.warnings);
    if (options.frame) {
        poseAtFrame(description, *options.frame, "--frame");
    }

    applyOverrides(options, description.render);
    validateRenderSettings(description.render, SettingsOrigin::commandLine, options.scenePath);
    std::string output = options.output;
    if (output.empty()) {
        output = description.outputPath.empty()
                     ? std::filesystem::path(options.scenePath).stem().string() + ".png"
                     : description.outputPath;
        if (group.isRoot()) {
            checkOutputWritable(output, description.outputPath.empty() ? ExitCode::usage : ExitCode::badInput);
        }
    }

    const RenderSettings& settings = description.render;
    const Scene& scene = description.scene;
    const Renderer renderer(scene, description.camera, settings,
                            analyzeEffects(scene, settings, combineRequests(description.effects, commandLineEffects)));
    stats.width = settings.width;
    stats.height = settings.height;
    stats.spp = renderer.samplesPerPixel();
    stats.objects = scene.objects().size();
    stats.triangles = scene.triangleCount();
    stats.lights = scene.lights().size();
    stats.materials = scene.materials().size();
    stats.texturesLoaded = description.textures.loaded;
    stats.textureBytes = description.textures.memoryBytes;
    stats.effects = renderer.effects();

    const Aov aov = parseAov(options.aov);
    if (group.distributed() && aov != Aov::none) {
#ifdef TESSERA_HAVE_MPI
        meetReady(group);
#endif
        if (!group.isRoot()) {
            return 0;  // an AOV is one ray per pixel: rank 0 renders it alone
        }
    }
    const auto renderStart = Clock::now();
    RenderResult result;
    if (aov == Aov::none && group.distributed()) {
#ifdef TESSERA_HAVE_MPI
        if (!group.isRoot()) {
            renderOverMpi(renderer, group, nullptr);
            return 0;
        }
        ProgressReporter progress(renderer.tileCount(), options.quiet);
        result = renderOverMpi(renderer, group, &progress);
        progress.finish();
#endif
    } else if (aov == Aov::none) {
        ProgressReporter progress(renderer.tileCount(), options.quiet);
        result = renderer.render(&progress, &cancel);
        if (result.cancelled) {
            progress.abandon();
            throw interruptedError(*watcher);
        }
        progress.finish();
    } else {
        result = renderer.renderAov(aov, &cancel);
        if (result.cancelled) {
            throw interruptedError(*watcher);
        }
        if (imageFormatFromPath(output) != ImageFormat::pfm) {
            mapAovForDisplay(aov, result.image);
        }
    }
    stats.renderSeconds = secondsSince(renderStart);
    stats.rays = result.rays;
    stats.nanPixels = result.nanPixels;

    const auto writeStart = Clock::now();
    const bool isData = aov == Aov::depth || aov == Aov::normal;
    writeImage(result.image, output, isData ? PixelEncoding::linear : PixelEncoding::srgb);
    stats.writeSeconds = secondsSince(writeStart);

    if (!options.statsPath.empty()) {
        const std::string json = stats.toJson();
        writeFileAtomically(json.data(), json.size(), options.statsPath);
    }
    if (!options.quiet) {
        std::cout << stats.summary();
        if (group.distributed() && aov == Aov::none) {
            std::cout << "mpi        " << renderer.tileCount() << " tiles handed out by rank 0 to " << group.size() - 1
                      << " ranks\n";
        }
        std::cout << "wrote " << output << "\n";
    }
    return 0;
}

const char* vec3Text(const glm::dvec3& v, char* buffer, std::size_t size) {
    std::snprintf(buffer, size, "(%g, %g, %g)", v.x, v.y, v.z);
    return buffer;
}

// The `animation` line of `tessera info`, for an animated scene.
void printAnimationInfo(const Animation& animation) {
    if (!animation.animated()) {
        return;
    }
    const CameraTracks& camera = animation.camera;
    const bool cameraMoves = !camera.eye.empty() || !camera.lookAt.empty() || !camera.up.empty() || !camera.fovDegrees.empty();
    std::printf("animation  %d frames at %g fps; animates %s%zu object(s) and %zu light(s)\n", animation.frameCount,
                animation.fps, cameraMoves ? "the camera, " : "", animation.objects.size(), animation.lights.size());
}

int runInfo(const std::string& scenePath, const std::string& effects) {
    const EffectRequests commandLineEffects = parseEffectList(effects);
    const SceneDescription description = loadSceneFile(scenePath);
    printWarnings(description.warnings);
    const Scene& scene = description.scene;
    std::map<std::string, int> byType;
    for (const auto& object : scene.objects()) {
        ++byType[object->typeName()];
    }
    char a[96];
    char b[96];
    std::printf("scene      %s\n", scenePath.c_str());
    std::printf("objects    %zu", scene.objects().size());
    const char* separator = " (";
    for (const auto& [type, count] : byType) {
        std::printf("%s%d %s", separator, count, type.c_str());
        separator = ", ";
    }
    std::printf("%s\n", byType.empty() ? "" : ")");
    std::printf("triangles  %zu\n", scene.triangleCount());
    std::printf("materials  %zu", scene.materials().size());
    separator = " (";
    for (const Material& material : scene.materials()) {
        std::printf("%s%s", separator, material.name.empty() ? "<default>" : material.name.c_str());
        separator = ", ";
    }
    std::printf("%s\n", scene.materials().empty() ? "" : ")");
    std::printf("lights     %zu\n", scene.lights().size());
    std::printf("textures   %zu image files decoded, %.1f MiB\n", description.textures.loaded,
                static_cast<double>(description.textures.memoryBytes) / (1024.0 * 1024.0));
    const AABB bounds = scene.boundedObjectsBounds();
    if (bounds.empty()) {
        std::printf("bounds     none (no bounded objects)\n");
    } else {
        const RenderSpace& space = description.renderSpace;
        std::printf("bounds     %s to %s\n", vec3Text(space.toWorld(bounds.min), a, sizeof a),
                    vec3Text(space.toWorld(bounds.max), b, sizeof b));
    }
    const RenderSettings& r = description.render;
    std::printf("image      %d x %d, %d spp (%s), tile %d, max depth %d, seed %llu\n", r.width, r.height, r.spp,
                samplingName(r.sampling), r.tileSize, r.maxDepth, static_cast<unsigned long long>(r.seed));
    const CameraSettings camera = description.worldCamera;
    std::printf("camera     eye %s, look_at %s, fov %g\n", vec3Text(camera.eye, a, sizeof a),
                vec3Text(camera.lookAt, b, sizeof b), static_cast<double>(camera.fovDegrees));
    std::printf("output     %s\n", description.outputPath.empty() ? "(none; -o or <scene>.png)" : description.outputPath.c_str());
    printAnimationInfo(description.animation);
    const EffectSet set = analyzeEffects(scene, r, combineRequests(description.effects, commandLineEffects));
    std::printf("effects    %s", set.describe("           ").c_str());
    return 0;
}

// `tessera animate` (docs/animation.md): the render flags, less those for one image (-o is a folder,
// no --aov or --stats), and the frame selection.
struct AnimateCommand {
    RenderOptions render;
    std::string frames;  // --frames A:B
    std::string shard;   // --shard I/N
    bool force = false;
};

CLI::App* addAnimateCommand(CLI::App& app, AnimateCommand& options) {
    RenderOptions& render = options.render;
    CLI::App* command = app.add_subcommand("animate", "Render an animated scene to a folder of frames");
    command->add_option("scene", render.scenePath, "Scene file (JSON) with an \"animation\" block")->required();
    command->add_option("-o,--output", render.output,
                        "Folder for frame_0001.png, ... (created if missing; default: the scene's name)");
    command->add_option("--frames", options.frames, "Frames to render: A:B, A:, :B or K (default: all)");
    command->add_option("--shard", options.shard, "Render only the frames f with f mod N = I (I/N, 0 <= I < N)");
    command->add_flag("--force", options.force, "Render frames that are already on disk again");
    command->add_option("--width", render.width, "Image width in pixels; overrides the scene file");
    command->add_option("--height", render.height, "Image height in pixels; overrides the scene file");
    command->add_option("--spp", render.spp, "Samples per pixel, a perfect square; overrides the scene file");
    command->add_option("--tile", render.tile, "Tile side in pixels; overrides the scene file");
    command->add_option("-t,--threads", render.threads, "Render threads (0: all cores)");
    command->add_option("--max-depth", render.maxDepth, "Reflection/refraction bounces; overrides the scene file");
    command->add_option("--seed", render.seed, "Sampling seed; overrides the scene file");
    command->add_flag("--no-jitter", render.noJitter, "Sample the centers of the grid cells");
    command->add_flag("-q,--quiet", render.quiet, "No per-frame lines; one final progress line");
    addTreeOptions(*command, render.load);
    addEffectsOption(*command, render.effects);
    return command;
}

int runAnimate(const AnimateCommand& command, const ProcessGroup& group) {
    const RenderOptions& options = command.render;
    AnimateOptions animate;
    animate.commandLineEffects = parseEffectList(options.effects);
    Shard shard;
    if (!command.shard.empty()) {
        shard = parseShard(command.shard, "--shard");
    }
    SceneDescription description = loadSceneFile(options.scenePath, options.load);
    printWarnings(description.warnings);
    if (!description.animation.animated()) {
        throw usageError(options.scenePath + ": the scene has no \"animation\" block; render it with 'tessera render'");
    }
    applyOverrides(options, description.render);
    validateRenderSettings(description.render, SettingsOrigin::commandLine, options.scenePath);
    const int frameCount = description.animation.frameCount;
    const FrameRange range = command.frames.empty() ? FrameRange{1, frameCount}
                                                    : parseFrameRange(command.frames, frameCount, "--frames");
    animate.frames = selectFrames(range, shard);
    animate.outputFolder = options.output.empty() ? std::filesystem::path(options.scenePath).stem().string() : options.output;
    animate.force = command.force;
    animate.quiet = options.quiet;
    AnimateSummary summary;
    if (group.distributed()) {
#ifdef TESSERA_HAVE_MPI
        summary = renderAnimationOverMpi(description, animate, group, stdout, stderr);
#endif
        if (!group.isRoot()) {
            return 0;
        }
    } else {
        summary = renderAnimation(description, animate, stdout, stderr);
    }
    if (!options.quiet) {
        std::printf("animation  %d frames rendered (%d again, damaged on disk), %d on disk skipped, %.3f s, "
                    "%.2f Mrays/s, in %s\n",
                    summary.rendered, summary.replaced, summary.skipped, summary.seconds,
                    summary.seconds > 0.0 ? static_cast<double>(summary.rays.total()) / summary.seconds * 1e-6 : 0.0,
                    animate.outputFolder.c_str());
    }
    return 0;
}

// `tessera bench leaf-size|tile-size|...|effects` and `tessera bench all` (docs/command-line.md).
struct BenchTableCommands {
    BenchOptions options;
    std::string csvPath;                 // --csv FILE for one table
    std::string folder = "docs/bench";   // --out FOLDER for all
    std::vector<std::pair<std::string, CLI::App*>> tables;
    CLI::App* all = nullptr;
};

void addBenchTableCommands(CLI::App& bench, BenchTableCommands& commands) {
    const std::map<std::string, std::string> descriptions = {
        {"leaf-size", "Leaf size 2 to 256 and no tree: build and render time, SAH cost, visits per ray"},
        {"tile-size", "Tile size 8 to 1024 px against render time"},
        {"threads", "Render time on 1 to all cores, with speed-up and efficiency"},
        {"spp", "spp 1 to 64 for jittered, regular and random sampling: time and error against 1024 spp"},
        {"depth", "max_depth 0 to 16: time and error against depth 32"},
        {"builder", "Midpoint against SAH: build and render time, SAH cost, identical images"},
        {"intersector", "Moller-Trumbore against watertight, plain box test against robust: time and leaked rays"},
        {"rays", "Primary and shadow Mrays/s on icosphere7 and the scene"},
        {"effects", "The effects table of the scene (as bench effects)"},
    };
    const auto common = [&](CLI::App& command) {
        command.add_option("--scene", commands.options.scene, "Scene file (JSON); default scenes/bench/kitchen.json");
        command.add_flag("--quick", commands.options.quick, "3 repeats instead of 5, smaller images");
        if (command.get_option_no_throw("--threads") == nullptr) {  // bench rays and effects have theirs
            command.add_option("-t,--threads", commands.options.threads, "Threads (0: all cores)")
                ->check(CLI::NonNegativeNumber);
        }
    };
    for (const std::string& name : benchTableNames()) {
        // `bench rays SCENE` and `bench effects SCENE` exist already: without their SCENE argument
        // they make the table.
        CLI::App* command = nullptr;
        for (CLI::App* existing : bench.get_subcommands([](CLI::App*) { return true; })) {
            command = existing->get_name() == name ? existing : command;
        }
        if (command == nullptr) {
            command = bench.add_subcommand(name, descriptions.at(name));
        }
        common(*command);
        command->add_option("--csv", commands.csvPath, "Also write the table as CSV to this file");
        commands.tables.emplace_back(name, command);
    }
    commands.all = bench.add_subcommand(
        "all", "Every table: results.md (machine at the top), a CSV per table and gnuplot plots into --out");
    common(*commands.all);
    commands.all->add_option("--out", commands.folder, "Folder for the results (default docs/bench)");
}

// Runs the bench table command that was parsed; false when none was.
bool runBenchTableCommands(const BenchTableCommands& commands, const std::string& command) {
    if (commands.all->parsed()) {
        runAllBenchTables(commands.options, commands.folder, command);
        std::printf("wrote %s/results.md\n", commands.folder.c_str());
        return true;
    }
    for (const auto& [name, app] : commands.tables) {
        if (!app->parsed()) {
            continue;
        }
        if (!commands.csvPath.empty()) {
            checkFileWritable(commands.csvPath, ExitCode::usage);
        }
        const BenchTable table = runBenchTable(name, commands.options);
        std::printf("%s\ncommand: %s\n", table.toMarkdown().c_str(), command.c_str());
        if (!commands.csvPath.empty()) {
            const std::string csv = table.toCsv();
            writeFileAtomically(csv.data(), csv.size(), commands.csvPath);
        }
        return true;
    }
    return false;
}

// The command as typed, for benchmark output.
std::string commandText(int argc, char** argv) {
    std::string command = "tessera";
    for (int i = 1; i < argc; ++i) {
        command += std::string(" ") + argv[i];
    }
    return command;
}

// Prints an error and returns its exit code. In an MPI job (docs/distributed.md) an error before the
// ranks start working together is agreed on, so every rank exits with it and it is printed once;
// an error after that ends the whole job (MPI_Abort), since other ranks may be waiting for this one.
int reportError([[maybe_unused]] const ProcessGroup& group, const char* message, int code) {
#ifdef TESSERA_HAVE_MPI
    if (group.distributed()) {
        MpiSession& session = *group.session();
        if (!session.started()) {
            const int jobCode = session.meetAtStart(code);
            if (session.reportsStartError()) {
                const std::string rank = group.isRoot() ? "" : "rank " + std::to_string(group.rank()) + ": ";
                std::fprintf(stderr, "tessera: %serror: %s\n", rank.c_str(), message);
            }
            return jobCode;
        }
        std::fprintf(stderr, "tessera: rank %d: error: %s\n", group.rank(), message);
        std::fflush(stderr);
        MpiSession::abortJob(code);
    }
#endif
    std::fprintf(stderr, "tessera: error: %s\n", message);
    return code;
}

}  // namespace

int main(int argc, char** argv) {
    // Started by mpirun or srun: join the job (docs/distributed.md); otherwise one process alone.
    ProcessGroup group;
#ifdef TESSERA_HAVE_MPI
    std::optional<MpiSession> mpi;
    if (MpiSession::launchedByLauncher()) {
        mpi.emplace(argc, argv);
        group = mpi->group();
    }
#endif
    CLI::App app{"tessera: a Whitted-style CPU ray tracer"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "tessera 0.1.0");

    RenderOptions render;
    CLI::App* renderCommand = app.add_subcommand("render", "Render a scene file to an image");
    renderCommand->add_option("scene", render.scenePath, "Scene file (JSON)")->required();
    renderCommand->add_option("-o,--output", render.output,
                              "Output image (.png, .ppm, .pfm); overrides the scene file's image.output");
    renderCommand->add_option("--width", render.width, "Image width in pixels; overrides the scene file");
    renderCommand->add_option("--height", render.height, "Image height in pixels; overrides the scene file");
    renderCommand->add_option("--spp", render.spp, "Samples per pixel, a perfect square; overrides the scene file");
    renderCommand->add_option("--tile", render.tile, "Tile side in pixels; overrides the scene file");
    renderCommand->add_option("-t,--threads", render.threads, "Render threads (0: all cores)");
    renderCommand->add_option("--max-depth", render.maxDepth, "Reflection/refraction bounces; overrides the scene file");
    renderCommand->add_option("--seed", render.seed, "Sampling seed; overrides the scene file");
    renderCommand->add_flag("--no-jitter", render.noJitter, "Sample the centers of the grid cells (--sampling regular)");
    addSamplingOption(*renderCommand, render.sampling)->excludes("--no-jitter");
    renderCommand->add_option("--aov", render.aov, "Write an AOV instead of the image: depth, normal or albedo")
        ->check(CLI::IsMember({"none", "depth", "normal", "albedo"}));
    renderCommand->add_option("--stats", render.statsPath, "Write render statistics as JSON to this file");
    renderCommand->add_flag("-q,--quiet", render.quiet, "No summary; one final progress line");
    addTreeOptions(*renderCommand, render.load);
    addEffectsOption(*renderCommand, render.effects);
    renderCommand->add_option("--frame", render.frame, "Render frame K of the scene's animation as a still")
        ->check(CLI::PositiveNumber);

    AnimateCommand animate;
    CLI::App* animateCommand = addAnimateCommand(app, animate);

    std::string infoScene;
    std::string infoEffects;
    CLI::App* infoCommand = app.add_subcommand("info", "Describe a scene file without rendering it");
    infoCommand->add_option("scene", infoScene, "Scene file (JSON)")->required();
    addEffectsOption(*infoCommand, infoEffects);

    CLI::App* benchCommand = app.add_subcommand("bench", "Measure tessera on a scene");
    benchCommand->require_subcommand(1);
    CLI::App* benchRays = benchCommand->add_subcommand(
        "rays", "Primary and shadow ray throughput of a scene's trees (closest and any hit), apart from shading");
    std::string benchScene;
    int benchThreads = 0;
    int benchRepeats = 5;
    bool benchJson = false;
    LoadOptions benchLoad;
    benchRays->add_option("scene", benchScene, "Scene file (JSON); without it, the rays table (--scene, --quick)");
    benchRays->add_option("-t,--threads", benchThreads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
    benchRays->add_option("--repeats", benchRepeats, "Measured repeats after one warm-up pass")->check(CLI::Range(1, 1000));
    benchRays->add_flag("--json", benchJson, "Print JSON instead of text");
    addTreeOptions(*benchRays, benchLoad);
    CLI::App* benchEffects = benchCommand->add_subcommand(
        "effects", "Render time and rays of each kind with the effects the scene needs, with all, and with each off");
    EffectsBenchOptions effectsBench;
    benchEffects->add_option("scene", benchScene, "Scene file (JSON); without it, the effects table (--scene, --quick)");
    benchEffects->add_option("-t,--threads", effectsBench.threads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
    benchEffects->add_option("--repeats", effectsBench.repeats, "Timed renders of each variant after one warm-up render")
        ->check(CLI::Range(1, 1000));
    benchEffects->add_option("--width", effectsBench.width, "Image width in pixels; overrides the scene file");
    benchEffects->add_option("--height", effectsBench.height, "Image height in pixels; overrides the scene file");
    benchEffects->add_option("--spp", effectsBench.spp, "Samples per pixel, a perfect square; overrides the scene file");
    benchEffects->add_option("--effects", effectsBench.effects, "One more variant to time, with this effect list");
    addTreeOptions(*benchEffects, effectsBench.load);
    BenchTableCommands benchTables;
    addBenchTableCommands(*benchCommand, benchTables);
#ifdef TESSERA_HAVE_EMBREE
    CLI::App* benchEmbree = benchCommand->add_subcommand(
        "embree", "The same primary rays traced by tessera and by Intel Embree, with build times and differing hits");
    benchEmbree->add_option("scene", benchScene, "Scene file (JSON) of triangle meshes")->required();
    benchEmbree->add_option("-t,--threads", benchThreads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
    benchEmbree->add_option("--repeats", benchRepeats, "Measured repeats after one warm-up pass")->check(CLI::Range(1, 1000));
    addTreeOptions(*benchEmbree, benchLoad);
#endif

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "tessera: error: %s\nRun 'tessera --help' for the usage.\n", e.what());
        return static_cast<int>(ExitCode::usage);
    }

    // Only `render` and `animate` work together over MPI; under mpirun every rank runs the other
    // commands on its own, and reports its errors on its own.
    const ProcessGroup commandGroup = renderCommand->parsed() || animateCommand->parsed() ? group : ProcessGroup{};
    try {
        if (renderCommand->parsed()) {
            return runRender(render, group);
        }
        if (animateCommand->parsed()) {
            return runAnimate(animate, group);
        }
#ifdef TESSERA_HAVE_EMBREE
        if (benchEmbree->parsed()) {
            std::fputs(compareWithEmbree(benchScene, benchThreads, benchRepeats, benchLoad).toText().c_str(), stdout);
            return 0;
        }
#endif
        const bool tableOfRaysOrEffects = (benchRays->parsed() || benchEffects->parsed()) && benchScene.empty();
        if (benchRays->parsed()) {
            benchTables.options.threads = benchThreads;
        } else if (benchEffects->parsed()) {
            benchTables.options.threads = effectsBench.threads;
        }
        if ((tableOfRaysOrEffects || (!benchRays->parsed() && !benchEffects->parsed())) &&
            runBenchTableCommands(benchTables, commandText(argc, argv))) {
            return 0;
        }
        if (benchRays->parsed()) {
            const RayBenchmark result = benchmarkRays(benchScene, benchThreads, benchRepeats, benchLoad);
            if (benchJson) {
                std::fputs(result.toJson().c_str(), stdout);
            } else {
                std::printf("%scommand   %s\n", result.toText().c_str(), commandText(argc, argv).c_str());
            }
            return 0;
        }
        if (benchEffects->parsed()) {
            const EffectsBenchmark result = benchmarkEffects(benchScene, effectsBench);
            std::printf("%scommand      %s\n", result.toText().c_str(), commandText(argc, argv).c_str());
            return 0;
        }
        return runInfo(infoScene, infoEffects);
#ifdef TESSERA_HAVE_MPI
    } catch (const JobFailedElsewhere& failed) {
        return failed.code;
#endif
    } catch (const Error& error) {
        return reportError(commandGroup, error.what(), static_cast<int>(error.code()));
    } catch (const std::bad_alloc&) {
        return reportError(commandGroup, "out of memory", static_cast<int>(ExitCode::failure));
    } catch (const std::exception& error) {
        return reportError(commandGroup, error.what(), static_cast<int>(ExitCode::failure));
    }
}
