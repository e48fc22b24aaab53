#include "tessera/app/RenderCommand.hpp"

#include "tessera/app/Distribution.hpp"
#include "tessera/app/InterruptWatcher.hpp"
#include "tessera/app/Progress.hpp"
#include "tessera/app/RenderStats.hpp"
#include "tessera/app/Stopwatch.hpp"
#include "tessera/io/AtomicFile.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <iostream>
#include <optional>
#include <vector>

namespace tessera {

namespace {

// Ctrl-C (SIGINT) or SIGTERM during `render` of a process alone: nothing is written, and the exit
// code is 130 (docs/reliability.md). The watcher ends the process at once while the scene loads and
// the image is encoded, and stops the render and the writing through its flag. It exists from the
// start, before the first OpenMP thread (the tree build is the first parallel region). Under MPI
// the ranks keep the signals' default action: mpirun stops them all, and the writes leave no
// partial file.
class Interruption {
public:
    explicit Interruption(bool watchSignals) {
        if (watchSignals) {
            watcher_.emplace("no image written");
        }
    }

    const CancelFlag* flag() const { return watcher_ ? &watcher_->flag() : nullptr; }
    // The phases of InterruptWatcher.
    void cooperate() {
        if (watcher_) {
            watcher_->cooperate();
        }
    }
    void endOnSignal() {
        if (watcher_) {
            watcher_->endOnSignal();
        }
    }
    // Contract: a stop was requested, which only the watcher does.
    Error error() const { return watcher_->interrupted(); }

private:
    std::optional<InterruptWatcher> watcher_;
};

// The scene file of the request, loaded, with the load and build times in `stats`.
SceneDescription loadScene(const RenderRequest& request, bool verbose, RenderStats& stats) {
    const Stopwatch load;
    SceneDescription description = loadSceneFile(request.scenePath(), request.loadOptions());
    stats.buildSeconds = description.buildSeconds;
    stats.loadSeconds = load.seconds() - description.buildSeconds;
    printWarnings(description, verbose);
    return description;
}

// The scene and the render's shape, for the summary and the --stats file.
void describeRender(const SceneDescription& description, const Renderer& renderer, RenderStats& stats) {
    const Scene& scene = description.scene;
    stats.width = renderer.settings().width;
    stats.height = renderer.settings().height;
    stats.spp = renderer.samplesPerPixel();
    if (renderer.sampler().adaptive()) {
        stats.adaptive = renderer.settings().adaptive;
    }
    stats.objects = scene.objects().size();
    stats.triangles = scene.triangleCount();
    stats.lights = scene.lights().size();
    stats.materials = scene.materials().size();
    stats.texturesLoaded = description.textures.loaded;
    stats.textureBytes = description.textures.memoryBytes;
    stats.effects = renderer.effects();
}

// The shaded image, with the progress line on rank 0; under MPI the ranks share the tiles. Nothing
// on the other ranks of a job: their tiles are with rank 0.
std::optional<RenderResult> renderShaded(const RenderRequest& request, const Renderer& renderer,
                                         Distribution& distribution, Interruption& interruption) {
    std::optional<ProgressReporter> progress;
    if (distribution.isRoot()) {
        progress.emplace(renderer.tileCount(), request.quiet());
    }
    interruption.cooperate();
    RenderResult result = distribution.renderImage(renderer, progress ? &*progress : nullptr, interruption.flag());
    if (!distribution.isRoot()) {
        return std::nullopt;
    }
    if (result.cancelled) {
        progress->abandon();
        throw interruption.error();
    }
    progress->finish();
    return result;
}

// The AOV image, mapped for display unless it goes to a PFM. Rank 0 renders an AOV alone once every
// rank is ready (it is one ray per pixel, but for spp), and the other ranks get nothing.
std::optional<RenderResult> renderAov(const RenderRequest& request, const Renderer& renderer,
                                      Distribution& distribution, Interruption& interruption) {
    distribution.meetReady();
    if (!distribution.isRoot()) {
        return std::nullopt;
    }
    interruption.cooperate();
    RenderResult result = renderer.renderAov(request.aov(), interruption.flag());
    if (result.cancelled) {
        throw interruption.error();
    }
    if (imageFormatFromPath(request.output()) != ImageFormat::pfm) {
        mapAovForDisplay(request.aov(), result.image);
    }
    return result;
}

// The image file and the --stats file, committed together or not at all, then (unless quiet) the
// summary on stdout. Encoding cannot be stopped midway and writes nothing: a signal then ends the
// process. Writing the files checks the flag between pieces; once they are committed, a signal
// has nothing left to stop.
void writeOutputs(const RenderRequest& request, const RenderResult& result, const Renderer& renderer,
                  const Distribution& distribution, RenderStats& stats, Interruption& interruption) {
    const Stopwatch write;
    interruption.endOnSignal();
    const std::vector<std::uint8_t> image =
        encodeImage(result.image, imageFormatFromPath(request.output()), request.encoding());
    interruption.cooperate();
    try {
        PendingFile imageFile(image.data(), image.size(), request.output(), interruption.flag());
        stats.writeSeconds = write.seconds();
        std::optional<PendingFile> statsFile;
        if (!request.statsPath().empty()) {
            const std::string json = stats.toJson();
            statsFile.emplace(json.data(), json.size(), request.statsPath(), interruption.flag());
        }
        if (interruption.flag() != nullptr && interruption.flag()->requested()) {
            throw interruption.error();
        }
        imageFile.commit();
        if (statsFile) {
            try {
                statsFile->commit();
            } catch (const Error&) {
                imageFile.withdraw();
                throw;
            }
        }
    } catch (const Error& error) {
        if (error.code() == ExitCode::interrupted) {
            throw interruption.error();  // the PendingFile's own words do not name the signal
        }
        throw;
    }
    if (!request.quiet()) {
        std::cout << stats.summary();
        if (distribution.distributed() && request.aov() == Aov::none) {
            std::cout << "mpi        " << renderer.tileCount() << " tiles handed out by rank 0 to "
                      << distribution.size() - 1 << " ranks\n";
        }
        std::cout << "wrote " << request.output() << "\n";
    }
}

}  // namespace

RenderCommand::RenderCommand(CLI::App& app) : Command(app, "render", "Render a scene file to an image") {
    command().add_option("scene", options_.scenePath, "Scene file (JSON)")->required();
    command().add_option("-o,--output", options_.output,
                         "Output image (.png, .ppm, .pfm); overrides the scene file's image.output");
    options_.flags.addTo(command());
    options_.flags.addSamplingTo(command());
    command().add_option("--aov", options_.aov,
                         "Write an AOV instead of the image: depth, normal, albedo or spp (the samples each pixel took)")
        ->check(CLI::IsMember({"none", "depth", "normal", "albedo", "spp"}));
    command().add_option("--stats", options_.statsPath, "Write render statistics as JSON to this file");
    command().add_flag("-q,--quiet", options_.quiet, "No summary; one final progress line");
    addVerboseFlag(command(), verbose_);
    command().add_option("--frame", options_.frame, "Render frame K of the scene's animation as a still")
        ->check(CLI::PositiveNumber);
}

// Options -> checked request -> scene -> renderer -> image -> files. Under MPI every rank loads the
// scene and renders the tiles rank 0 hands out; rank 0 alone checks and writes the outputs
// (docs/distributed.md).
int RenderCommand::run(Distribution& distribution) const {
    Interruption interruption(!distribution.distributed());
    RenderRequest request(options_, distribution.isRoot());
    RenderStats stats;
    SceneDescription description = loadScene(request, verbose_, stats);
    request.fitScene(description);
    const Renderer renderer(description.scene, description.camera, description.render,
                            analyzeEffects(description.scene, description.render,
                                           combineRequests(description.effects, request.commandLineEffects())));
    describeRender(description, renderer, stats);

    const Stopwatch render;
    const std::optional<RenderResult> result = request.aov() == Aov::none
                                                   ? renderShaded(request, renderer, distribution, interruption)
                                                   : renderAov(request, renderer, distribution, interruption);
    if (!result) {
        return 0;  // a rank of a job other than 0: its part of the work is with rank 0
    }
    stats.renderSeconds = render.seconds();
    stats.rays = result->rays;
    stats.nanPixels = result->nanPixels;
    stats.samples = result->samples;
    writeOutputs(request, *result, renderer, distribution, stats, interruption);
    return 0;
}

}  // namespace tessera
