#include "tessera/app/AnimateCommand.hpp"

#include "tessera/app/AnimationRender.hpp"
#include "tessera/app/Distribution.hpp"
#include "tessera/app/InterruptWatcher.hpp"
#include "tessera/io/FrameSet.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <optional>

namespace tessera {

AnimateCommand::AnimateCommand(CLI::App& app)
    : Command(app, "animate", "Render an animated scene to a folder of frames") {
    command().add_option("scene", scenePath_, "Scene file (JSON) with an \"animation\" block")->required();
    command().add_option("-o,--output", output_,
                         "Folder for frame_0001.png, ... (created if missing; default: the scene's name)");
    command().add_option("--frames", frames_, "Frames to render: A:B, A:, :B or K (default: all)");
    command().add_option("--shard", shard_, "Render only the frames f with f mod N = I (I/N, 0 <= I < N)");
    command().add_flag("--force", force_, "Render frames that are already on disk again");
    flags_.addTo(command());
    command().add_flag("-q,--quiet", quiet_, "No per-frame lines; one final progress line");
    addVerboseFlag(command(), verbose_);
}

int AnimateCommand::run(Distribution& distribution) const {
    // Signals as for `render` (RenderCommand.cpp): first, before any OpenMP thread, and only for a
    // process alone.
    std::optional<InterruptWatcher> interrupts;
    if (!distribution.distributed()) {
        interrupts.emplace("the frames written before it are complete, the one under way was not written");
    }
    AnimateOptions animate;
    animate.interrupts = interrupts ? &*interrupts : nullptr;
    animate.commandLineEffects = parseEffectList(flags_.effects);
    Shard shard;
    if (!shard_.empty()) {
        shard = parseShard(shard_, "--shard");
    }
    SceneDescription description = loadSceneFile(scenePath_, flags_.loadOptions());
    printWarnings(description, verbose_);
    if (!description.animation.animated()) {
        throw usageError(scenePath_ + ": the scene has no \"animation\" block; render it with 'tessera render'");
    }
    flags_.applyTo(description, scenePath_);
    const int frameCount = description.animation.frameCount;
    const FrameRange range = frames_.empty() ? FrameRange{1, frameCount} : parseFrameRange(frames_, frameCount, "--frames");
    animate.frames = selectFrames(range, shard);
    animate.outputFolder = output_.empty() ? std::filesystem::path(scenePath_).stem().string() : output_;
    animate.force = force_;
    animate.quiet = quiet_;

    const AnimateSummary summary = distribution.renderAnimation(description, animate, stdout, stderr);
    if (!distribution.isRoot()) {
        return 0;  // rank 0 reports for the job
    }
    if (!quiet_) {
        std::printf("animation  %d frames rendered (%d again, damaged on disk), %d on disk skipped, %.3f s, "
                    "%.2f Mrays/s, in %s\n",
                    summary.rendered, summary.replaced, summary.skipped, summary.seconds,
                    summary.seconds > 0.0 ? static_cast<double>(summary.rays.total()) / summary.seconds * 1e-6 : 0.0,
                    animate.outputFolder.c_str());
    }
    return 0;
}

}  // namespace tessera
