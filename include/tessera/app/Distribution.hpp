#pragma once

#include "tessera/app/AnimationRender.hpp"
#include "tessera/render/Renderer.hpp"

#include <cstdio>
#include <memory>

namespace tessera {

class CancelFlag;
class RenderProgress;

// The processes that work together on one `tessera render` or `tessera animate`: this process
// alone, or the ranks of an MPI job started by mpirun or srun (docs/distributed.md). In a job,
// rank 0 hands out the work and writes what is shared; ranks 1 to size-1 do the work. The commands
// see only this interface; which implementation exists is decided by joinDistribution.
class Distribution {
public:
    virtual ~Distribution() = default;

    virtual int rank() const = 0;
    virtual int size() const = 0;
    // Rank 0, which checks and writes the outputs; a process alone is its own rank 0.
    bool isRoot() const { return rank() == 0; }
    // More than one process: rank 0 hands out the work, the others do it.
    bool distributed() const { return size() > 1; }

    // Where the ranks meet once each has loaded the scene and checked its request, before the
    // work starts. Throws JobFailedElsewhere when another rank failed before it. A process alone
    // has no one to meet.
    virtual void meetReady() = 0;

    // The image of `renderer`, bit-identical to renderer.render(). In a job the ranks render
    // batches of tiles and rank 0 assembles them and gets the image with the rays of all ranks;
    // the other ranks get an empty result. `progress` is shown on rank 0 (null elsewhere);
    // `cancel` stops a process alone (ranks of a job take the signals' default action).
    virtual RenderResult renderImage(const Renderer& renderer, RenderProgress* progress, const CancelFlag* cancel) = 0;

    // `tessera animate`'s frames into options.outputFolder (renderAnimation for a process alone;
    // in a job rank 0 hands the frames out one at a time). Returns the summary on rank 0, an
    // empty one on the other ranks.
    virtual AnimateSummary renderAnimation(SceneDescription& description, const AnimateOptions& options,
                                           std::FILE* out, std::FILE* err) = 0;

    // Prints `message` as this process's error and returns the exit code it must end with. In a
    // job, an error before the ranks meet is agreed on, so that every rank exits with the same
    // code and it is printed once; an error after that ends the whole job (MPI_Abort), since other
    // ranks may be waiting for this one.
    virtual int reportError(const char* message, int exitCode) = 0;
};

// Thrown on a rank that was ready when another rank of the job was not: it exits with `code` and
// prints nothing (the failing rank prints why).
struct JobFailedElsewhere {
    int code;
};

// This process alone: no MPI, and no one to wait for.
class SingleProcess : public Distribution {
public:
    int rank() const override { return 0; }
    int size() const override { return 1; }
    void meetReady() override {}
    RenderResult renderImage(const Renderer& renderer, RenderProgress* progress, const CancelFlag* cancel) override;
    AnimateSummary renderAnimation(SceneDescription& description, const AnimateOptions& options, std::FILE* out,
                                   std::FILE* err) override;
    int reportError(const char* message, int exitCode) override;
};

// The processes of this run: the ranks of the MPI job when a launcher (mpirun, mpiexec, srun)
// started this process and tessera is built with MPI, otherwise this process alone (a plain
// `tessera` run does not start MPI at all). Contract: called once, first in main, before any other
// thread exists; the result lives until the process ends (MPI_Finalize when it is destroyed).
std::unique_ptr<Distribution> joinDistribution(int& argc, char**& argv);

}  // namespace tessera
