#pragma once

// Distributed rendering over MPI (docs/distributed.md). ProcessGroup is always available (one
// process alone without MPI); the rest exists only in builds with TESSERA_MPI.

#include <cstdio>

namespace tessera {

class MpiSession;

// The processes that work on one command: an MPI job's ranks, or this process alone.
class ProcessGroup {
public:
    ProcessGroup() = default;  // this process alone
    ProcessGroup(int rank, int size, MpiSession* session) : rank_(rank), size_(size), session_(session) {}

    int rank() const { return rank_; }
    int size() const { return size_; }
    bool isRoot() const { return rank_ == 0; }
    // More than one process: rank 0 hands out the work, the others do it.
    bool distributed() const { return size_ > 1; }
    MpiSession* session() const { return session_; }  // null for a process alone

private:
    int rank_ = 0;
    int size_ = 1;
    MpiSession* session_ = nullptr;
};

}  // namespace tessera

#ifdef TESSERA_HAVE_MPI

#include "tessera/app/AnimationRender.hpp"
#include "tessera/render/Renderer.hpp"

namespace tessera {

class RenderProgress;

// MPI for the lifetime of the object: MPI_Init_thread (MPI_THREAD_FUNNELED: only the main thread
// calls MPI; OpenMP threads render) and MPI_Finalize. Not copyable; one per process.
class MpiSession {
public:
    // Whether a launcher started this process as a rank of a job: mpirun/mpiexec (Open MPI, MPICH,
    // Hydra) or srun (PMI, PMIx) set these variables. A plain `tessera` run does not start MPI at all.
    static bool launchedByLauncher();

    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;

    ProcessGroup group() { return {rank_, size_, this}; }

    // Every rank loads the scene and checks its settings on its own before the distributed work
    // starts; there they meet (a collective call), each with its exit code: 0 when it is ready, or
    // that of its error. Returns the largest, so that every rank of a job in which one failed
    // exits with that code, and none waits for a rank that is gone. After it, started() is true.
    int meetAtStart(int exitCode);
    bool started() const { return started_; }
    // Whether this rank should print its error from before the start: rank 0 always, and another
    // rank only when rank 0 had no error (so that an error every rank meets is printed once).
    bool reportsStartError() const { return rank_ == 0 || rootStartCode_ == 0; }

    // Ends every rank of the job with `exitCode` (MPI_Abort), for an error after the start, so that
    // no rank waits for one that failed. Frames written so far stay on disk.
    [[noreturn]] static void abortJob(int exitCode);

private:
    int rank_ = 0;
    int size_ = 1;
    bool started_ = false;
    int rootStartCode_ = 0;
};

// Thrown on a rank that was ready at the start when another rank was not: it exits with `code`
// and prints nothing (the failing rank prints why).
struct JobFailedElsewhere {
    int code;
};

// Where the ranks of a distributed command meet once each has loaded the scene and checked its
// settings (MpiSession::meetAtStart(0)); throws JobFailedElsewhere when another rank failed.
void meetReady(const ProcessGroup& group);

// `mpirun -np K tessera animate`: rank 0 (contract: group.distributed()) checks the output folder
// and the frames on disk, then hands the frames to render out one at a time to ranks 1 to K-1 as
// they come free; each renders its frame with OpenMP and writes it itself (the folder must be one
// that every rank sees, e.g. on a shared file system), so a rank that dies loses only its current
// frame and a rerun resumes. Rank 0 prints the per-frame and progress lines and returns the
// summary; the other ranks return an empty summary.
AnimateSummary renderAnimationOverMpi(SceneDescription& description, const AnimateOptions& options,
                                      const ProcessGroup& group, std::FILE* out, std::FILE* err);

// `mpirun -np K tessera render`: rank 0 hands out batches of tiles to ranks 1 to K-1 as they come
// free, receives their pixels and assembles the image, which it returns with the rays of all
// ranks; the other ranks return an empty result. Bit-identical to renderer.render().
RenderResult renderOverMpi(const Renderer& renderer, const ProcessGroup& group, RenderProgress* progress);

}  // namespace tessera

#endif
