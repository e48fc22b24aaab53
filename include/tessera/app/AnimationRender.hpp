#pragma once

#include "tessera/app/Stopwatch.hpp"
#include "tessera/io/FrameSet.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Effects.hpp"
#include "tessera/render/Renderer.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace tessera {

class InterruptWatcher;
class RenderProgress;

// Poses an animated scene at frame `frame` for a still render (`tessera render --frame K`): the
// scene's objects and lights and `description.camera` take their values at that frame. Throws a
// usage error naming `flag` when the scene has no animation or the frame is outside 1 to frames.
void poseAtFrame(SceneDescription& description, int frame, const std::string& flag);

// Renders frame `frame` (poses the scene and renders it, exactly as `tessera render --frame` does
// with the same settings, so the images are bit-identical). `stillCamera` is the file's camera.
// Contract: the scene is animated and 1 <= frame <= frames.
RenderResult renderAnimationFrame(SceneDescription& description, const CameraSettings& stillCamera, int frame,
                                  const EffectRequests& commandLineEffects, RenderProgress* progress = nullptr);

struct AnimateOptions {
    std::string outputFolder;      // created if missing
    std::vector<int> frames;       // the frames asked for (--frames and --shard), increasing
    bool force = false;            // render frames that are on disk already
    bool quiet = false;            // no per-frame lines; one final progress line
    EffectRequests commandLineEffects;
    // What a signal does while a frame is written (InterruptWatcher.hpp); null where signals keep
    // their default action (the ranks of an MPI job).
    InterruptWatcher* interrupts = nullptr;
};

struct AnimateSummary {
    int rendered = 0;
    int skipped = 0;     // complete on disk
    int replaced = 0;    // rendered again because the file on disk was damaged or of another size
    double seconds = 0.0;
    RayCounters rays;
};

// The frames of `options.frames` that need rendering: all with `force`, otherwise those whose file
// is not complete on disk. Says on `log` which damaged files it found.
std::vector<int> framesToRender(const SceneDescription& description, const AnimateOptions& options,
                                AnimateSummary& summary, std::FILE* log);

// Renders one frame and writes it to outputFolder/frame_NNNN.png with the atomic write of stills
// (never a partial file). Returns its render result (the image is not kept: empty). A signal while
// the frame is rendered or encoded ends the process (`options.interrupts`); one while it is written
// stops the write, or, once the frame is in place, throws the interrupted error after it.
RenderResult renderFrameToFile(SceneDescription& description, const CameraSettings& stillCamera, int frame,
                               const AnimateOptions& options);

// `tessera animate`: checks the output folder, skips the frames already on disk (unless `force`),
// renders the others in order with a line per frame on `out` and an overall progress line with an
// ETA on `err`.
AnimateSummary renderAnimation(SceneDescription& description, const AnimateOptions& options, std::FILE* out,
                               std::FILE* err);

// Creates the output folder if needed and checks that frames can be written there; throws a usage
// error otherwise.
void prepareOutputFolder(const std::string& folder);

// Prints the per-frame lines and the overall progress line of an animation: frames done of those
// to render, elapsed time, and an ETA from the mean time of the frames rendered so far. On a
// terminal the overall line is redrawn in place under the frame lines; otherwise (and when quiet)
// it is written once, at the end.
class AnimationProgress {
public:
    AnimationProgress(int framesToRender, bool quiet, std::FILE* out, std::FILE* err);
    void frameFinished(int frame, double seconds, std::uint64_t rays, const std::string& path);
    void finish();

private:
    void printOverall(bool final);

    int total_;
    int done_ = 0;
    bool quiet_;
    bool redraw_;
    std::FILE* out_;
    std::FILE* err_;
    Stopwatch elapsed_;
};

}  // namespace tessera
