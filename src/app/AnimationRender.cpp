#include "tessera/app/AnimationRender.hpp"

#include "tessera/app/InterruptWatcher.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/io/AtomicFile.hpp"
#include "tessera/io/FrameSet.hpp"
#include "tessera/io/ImageFile.hpp"

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <vector>

namespace tessera {

namespace fs = std::filesystem;

namespace {

std::string framePath(const std::string& folder, int frame, int frameCount) {
    return (fs::path(folder) / frameFileName(frame, frameCount)).string();
}

}  // namespace

void poseAtFrame(SceneDescription& description, int frame, const std::string& flag) {
    const Animation& animation = description.animation;
    if (!animation.animated()) {
        throw usageError(flag + ": the scene has no \"animation\" block");
    }
    if (frame < 1 || frame > animation.frameCount) {
        throw usageError(flag + ": frame " + std::to_string(frame) + " is outside the animation's frames 1 to " +
                         std::to_string(animation.frameCount));
    }
    animation.pose(frame, description.scene, description.camera, description.camera);
}

RenderResult renderAnimationFrame(SceneDescription& description, const CameraSettings& stillCamera, int frame,
                                  const EffectRequests& commandLineEffects, RenderProgress* progress) {
    CameraSettings camera;
    description.animation.pose(frame, description.scene, stillCamera, camera);
    // The same construction as `tessera render`: the effects are analyzed for the posed scene (a
    // light may fade to 0), with the file's requests under the command line's.
    const Renderer renderer(description.scene, camera, description.render,
                            analyzeEffects(description.scene, description.render,
                                           combineRequests(description.effects, commandLineEffects)));
    return renderer.render(progress);
}

void prepareOutputFolder(const std::string& folder) {
    std::error_code ec;
    if (fs::exists(folder, ec) && !fs::is_directory(folder, ec)) {
        throw usageError("-o: " + quotedText(folder) + " is a file, not a folder for the frames");
    }
    fs::create_directories(folder, ec);
    if (ec) {
        throw usageError("-o: cannot create the folder " + quotedText(folder) + ": " + ec.message());
    }
    checkFileWritable((fs::path(folder) / "frame.png").string(), ExitCode::usage);
}

std::vector<int> framesToRender(const SceneDescription& description, const AnimateOptions& options,
                                AnimateSummary& summary, std::FILE* log) {
    if (options.force) {
        return options.frames;
    }
    std::vector<int> frames;
    for (const int frame : options.frames) {
        const std::string path = framePath(options.outputFolder, frame, description.animation.frameCount);
        switch (inspectFrameFile(path, description.render.width, description.render.height)) {
            case FrameFileState::complete: ++summary.skipped; break;
            case FrameFileState::missing: frames.push_back(frame); break;
            case FrameFileState::unreadable:
                std::fprintf(log, "tessera: %s does not decode (truncated?); rendering it again\n", path.c_str());
                ++summary.replaced;
                frames.push_back(frame);
                break;
            case FrameFileState::wrongSize:
                std::fprintf(log, "tessera: %s is not %d x %d; rendering it again\n", path.c_str(),
                             description.render.width, description.render.height);
                ++summary.replaced;
                frames.push_back(frame);
                break;
        }
    }
    return frames;
}

RenderResult renderFrameToFile(SceneDescription& description, const CameraSettings& stillCamera, int frame,
                               const AnimateOptions& options) {
    RenderResult result = renderAnimationFrame(description, stillCamera, frame, options.commandLineEffects);
    const std::string path = framePath(options.outputFolder, frame, description.animation.frameCount);
    const std::vector<std::uint8_t> bytes = encodeImage(result.image, ImageFormat::png, PixelEncoding::srgb);
    result.image = Image();
    if (options.interrupts == nullptr) {
        writeFileAtomically(bytes.data(), bytes.size(), path);
        return result;
    }
    options.interrupts->cooperate();
    try {
        PendingFile(bytes.data(), bytes.size(), path, &options.interrupts->flag()).commit();
    } catch (const Error& error) {
        if (error.code() == ExitCode::interrupted) {
            throw options.interrupts->interrupted();
        }
        throw;
    }
    options.interrupts->endOnSignal();
    return result;
}

AnimateSummary renderAnimation(SceneDescription& description, const AnimateOptions& options, std::FILE* out,
                               std::FILE* err) {
    prepareOutputFolder(options.outputFolder);
    AnimateSummary summary;
    const std::vector<int> frames = framesToRender(description, options, summary, err);
    if (!options.quiet && summary.skipped > 0) {
        std::fprintf(out, "%d of the %zu frames asked for are on disk already; --force renders them again\n",
                     summary.skipped, options.frames.size());
    }
    const CameraSettings stillCamera = description.camera;
    AnimationProgress progress(static_cast<int>(frames.size()), options.quiet, out, err);
    const Stopwatch elapsed;
    for (const int frame : frames) {
        const Stopwatch frameTime;
        const RenderResult result = renderFrameToFile(description, stillCamera, frame, options);
        const double seconds = frameTime.seconds();
        summary.rays += result.rays;
        ++summary.rendered;
        progress.frameFinished(frame, seconds, result.rays.total(),
                               framePath(options.outputFolder, frame, description.animation.frameCount));
    }
    progress.finish();
    summary.seconds = elapsed.seconds();
    return summary;
}

AnimationProgress::AnimationProgress(int framesToRender, bool quiet, std::FILE* out, std::FILE* err)
    : total_(framesToRender),
      quiet_(quiet),
      redraw_(!quiet && ::isatty(::fileno(err)) != 0),
      out_(out),
      err_(err) {}

void AnimationProgress::frameFinished(int frame, double seconds, std::uint64_t rays, const std::string& path) {
    ++done_;
    if (!quiet_) {
        if (redraw_) {
            std::fputs("\r\033[K", err_);  // clear the overall line; the frame line takes its place
            std::fflush(err_);
        }
        const double mrays = seconds > 0.0 ? static_cast<double>(rays) / seconds * 1e-6 : 0.0;
        std::fprintf(out_, "frame %d  %.3f s  %.2f Mrays/s  wrote %s\n", frame, seconds, mrays, path.c_str());
        std::fflush(out_);
    }
    if (redraw_ || (!quiet_ && done_ < total_)) {
        printOverall(false);
    }
}

void AnimationProgress::finish() {
    printOverall(true);
}

void AnimationProgress::printOverall(bool final) {
    const double elapsed = elapsed_.seconds();
    const double eta = done_ > 0 ? elapsed / done_ * (total_ - done_) : 0.0;
    std::fprintf(err_, "%sanimation %d/%d frames  %7.1f s elapsed  ETA %7.1f s%s", redraw_ ? "\r\033[K" : "", done_,
                 total_, elapsed, eta, redraw_ && !final ? "" : "\n");
    std::fflush(err_);
}

}  // namespace tessera
