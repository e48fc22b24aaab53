// The MPI implementation of Distribution and the joinDistribution that picks it: compiled only in
// builds with MPI (CMake compiles WithoutMpi.cpp otherwise), the one unit that includes <mpi.h>.
#include "tessera/app/Distribution.hpp"

#include "tessera/app/Stopwatch.hpp"
#include "tessera/io/FrameSet.hpp"
#include "tessera/render/RenderProgress.hpp"
#include "tessera/render/Tiles.hpp"

#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace tessera {

namespace {

// Message tags: a worker's report (ready, or finished work) to rank 0, and rank 0's next assignment.
constexpr int reportTag = 1;
constexpr int assignmentTag = 2;

// What a worker tells rank 0 after each piece of work (all zero in its first, "ready", report).
// Sent as bytes: the ranks of one job run the same build of tessera, so they agree on the layout.
struct WorkReport {
    std::int64_t first = 0;  // the frame (animate) or first tile (render) done; -1: none yet
    std::int64_t count = 0;  // tiles done (render)
    double seconds = 0.0;
    std::uint64_t rays[5] = {0, 0, 0, 0, 0};  // primary, shadow, reflection, refraction, area shadow
    std::uint64_t nanPixels = 0;
    std::uint64_t samples[2] = {0, 0};  // pixels and their samples (render)
    std::int64_t fewestMost[2] = {0, 0};  // the fewest and the most samples of one of those pixels
    std::int64_t threads = 1;  // the worker's render threads, to size its batches of tiles
};

// Rank 0's answer: work [first, first + count), or count 0 for "no more: stop".
struct Assignment {
    std::int64_t first = 0;
    std::int64_t count = 0;
};

void packRays(const RayCounters& rays, WorkReport& report) {
    report.rays[0] = rays.primary;
    report.rays[1] = rays.shadow;
    report.rays[2] = rays.reflection;
    report.rays[3] = rays.refraction;
    report.rays[4] = rays.areaShadow;
}

void packSamples(const SampleTally& tally, WorkReport& report) {
    report.samples[0] = tally.pixels;
    report.samples[1] = tally.samples;
    report.fewestMost[0] = tally.fewest;
    report.fewestMost[1] = tally.most;
}

SampleTally unpackSamples(const WorkReport& report) {
    SampleTally tally;
    tally.pixels = report.samples[0];
    tally.samples = report.samples[1];
    tally.fewest = static_cast<int>(report.fewestMost[0]);
    tally.most = static_cast<int>(report.fewestMost[1]);
    return tally;
}

RayCounters unpackRays(const WorkReport& report) {
    RayCounters rays;
    rays.primary = report.rays[0];
    rays.shadow = report.rays[1];
    rays.reflection = report.rays[2];
    rays.refraction = report.rays[3];
    rays.areaShadow = report.rays[4];
    return rays;
}

// Waits for the next message with `tag` from any rank and returns its size in bytes. Polls with a
// 1 ms sleep rather than blocking in MPI_Recv: Open MPI's blocking receive spins, and rank 0, which
// only hands out work, would take a whole core from the render threads of a rank beside it.
int waitForMessage(int tag, MPI_Status& status) {
    for (;;) {
        int arrived = 0;
        MPI_Iprobe(MPI_ANY_SOURCE, tag, MPI_COMM_WORLD, &arrived, &status);
        if (arrived != 0) {
            int bytes = 0;
            MPI_Get_count(&status, MPI_BYTE, &bytes);
            return bytes;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
}

void sendAssignment(const Assignment& assignment, int rank) {
    MPI_Send(&assignment, sizeof assignment, MPI_BYTE, rank, assignmentTag, MPI_COMM_WORLD);
}

Assignment receiveAssignment() {
    Assignment assignment;
    MPI_Recv(&assignment, sizeof assignment, MPI_BYTE, 0, assignmentTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return assignment;
}

// Rank 0's loop: gives each report's sender the next piece of `next()` until there is none, then
// stops every worker. `received(report, payload, bytes)` handles each report of finished work.
template <class Next, class Received>
void handOutWork(int workers, Next&& next, Received&& received) {
    std::vector<unsigned char> buffer;
    int running = workers;
    while (running > 0) {
        MPI_Status status;
        const int bytes = waitForMessage(reportTag, status);
        buffer.resize(static_cast<std::size_t>(std::max(bytes, 1)));
        MPI_Recv(buffer.data(), bytes, MPI_BYTE, status.MPI_SOURCE, reportTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        WorkReport report;
        std::memcpy(&report, buffer.data(), sizeof report);
        if (report.first >= 0) {
            received(report, buffer.data() + sizeof report, static_cast<std::size_t>(bytes) - sizeof report);
        }
        const Assignment assignment = next(report);
        sendAssignment(assignment, status.MPI_SOURCE);
        if (assignment.count == 0) {
            --running;
        }
    }
}

void sendReport(const WorkReport& report, const std::vector<unsigned char>& payload) {
    std::vector<unsigned char> message(sizeof report + payload.size());
    std::memcpy(message.data(), &report, sizeof report);
    std::copy(payload.begin(), payload.end(), message.begin() + sizeof report);
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, reportTag, MPI_COMM_WORLD);
}

int workerThreads(int requested) {
    return requested > 0 ? requested : omp_get_max_threads();
}

// `mpirun -np K tessera animate`: rank 0 checks the output folder and the frames on disk, then
// hands the frames to render out one at a time to ranks 1 to K-1 as they come free; each renders
// its frame with OpenMP and writes it itself (the folder must be one that every rank sees, e.g. on
// a shared file system), so a rank that dies loses only its current frame and a rerun resumes.
// Rank 0 prints the per-frame and progress lines and returns the summary; the other ranks return
// an empty summary.
AnimateSummary renderAnimationOverMpi(SceneDescription& description, const AnimateOptions& options,
                                      Distribution& job, std::FILE* out, std::FILE* err) {
    AnimateSummary summary;
    const int frameCount = description.animation.frameCount;
    if (job.isRoot()) {
        prepareOutputFolder(options.outputFolder);  // the folder's problems are usage errors, before the start
    }
    job.meetReady();
    if (!job.isRoot()) {
        const CameraSettings stillCamera = description.camera;
        WorkReport report;
        report.first = -1;
        for (;;) {
            sendReport(report, {});
            const Assignment assignment = receiveAssignment();
            if (assignment.count == 0) {
                return summary;
            }
            const Stopwatch frameTime;
            const int frame = static_cast<int>(assignment.first);
            const RenderResult result = renderFrameToFile(description, stillCamera, frame, options);
            report = WorkReport{};
            report.first = frame;
            report.count = 1;
            report.seconds = frameTime.seconds();
            report.nanPixels = result.nanPixels;
            packRays(result.rays, report);
        }
    }

    const std::vector<int> frames = framesToRender(description, options, summary, err);
    if (!options.quiet && summary.skipped > 0) {
        std::fprintf(out, "%d of the %zu frames asked for are on disk already; --force renders them again\n",
                     summary.skipped, options.frames.size());
    }
    if (!options.quiet) {
        std::fprintf(out, "%d frames over %d MPI ranks (rank 0 hands them out)\n", static_cast<int>(frames.size()),
                     job.size() - 1);
    }
    AnimationProgress progress(static_cast<int>(frames.size()), options.quiet, out, err);
    const Stopwatch elapsed;
    std::size_t next = 0;
    handOutWork(
        job.size() - 1,
        [&](const WorkReport&) {
            return next < frames.size() ? Assignment{frames[next++], 1} : Assignment{0, 0};
        },
        [&](const WorkReport& report, const unsigned char*, std::size_t) {
            const RayCounters rays = unpackRays(report);
            summary.rays += rays;
            ++summary.rendered;
            const int frame = static_cast<int>(report.first);
            progress.frameFinished(frame, report.seconds, rays.total(),
                                   (std::filesystem::path(options.outputFolder) / frameFileName(frame, frameCount)).string());
        });
    progress.finish();
    summary.seconds = elapsed.seconds();
    return summary;
}

// `mpirun -np K tessera render`: rank 0 hands out batches of tiles to ranks 1 to K-1 as they come
// free, receives their pixels and assembles the image, which it returns with the rays of all
// ranks; the other ranks return an empty result. Bit-identical to renderer.render().
RenderResult renderOverMpi(const Renderer& renderer, Distribution& job, RenderProgress* progress) {
    const RenderSettings& settings = renderer.settings();
    const TileGrid grid(settings.width, settings.height, settings.tileSize);
    job.meetReady();
    RenderResult result;
    result.image = Image(settings.width, settings.height);

    if (!job.isRoot()) {
        WorkReport report;
        report.first = -1;
        report.threads = workerThreads(settings.threads);
        std::vector<unsigned char> pixels;
        for (;;) {
            sendReport(report, pixels);
            const Assignment assignment = receiveAssignment();
            if (assignment.count == 0) {
                return RenderResult{};
            }
            RenderResult batch;
            batch.image = std::move(result.image);
            renderer.renderTiles(static_cast<int>(assignment.first), static_cast<int>(assignment.count), batch);
            // The batch's pixels, tile by tile, row by row: what rank 0 unpacks in the same order.
            pixels.clear();
            for (std::int64_t index = assignment.first; index < assignment.first + assignment.count; ++index) {
                const Tile tile = grid.tile(static_cast<int>(index));
                for (int y = tile.y0; y < tile.y1; ++y) {
                    const auto* row = reinterpret_cast<const unsigned char*>(&batch.image.at(tile.x0, y));
                    pixels.insert(pixels.end(), row, row + sizeof(glm::vec3) * static_cast<std::size_t>(tile.x1 - tile.x0));
                }
            }
            result.image = std::move(batch.image);
            const std::int64_t threads = report.threads;
            report = WorkReport{};
            report.first = assignment.first;
            report.count = assignment.count;
            report.threads = threads;
            report.nanPixels = batch.nanPixels;
            packRays(batch.rays, report);
            packSamples(batch.samples, report);
        }
    }

    // Batches of tiles: a few per render thread of the worker that asks, so that its threads have
    // tiles to share, yet small enough that the last batches leave no rank idle for long (at least
    // 4 batches per worker).
    const int tiles = grid.count();
    const int workers = job.size() - 1;
    int next = 0;
    handOutWork(
        workers,
        [&](const WorkReport& report) {
            const auto perWorker = static_cast<std::int64_t>(std::max(1, tiles / (4 * workers)));
            const std::int64_t batch = std::max<std::int64_t>(1, std::min<std::int64_t>(4 * report.threads, perWorker));
            if (next >= tiles) {
                return Assignment{0, 0};
            }
            const Assignment assignment{next, std::min<std::int64_t>(batch, tiles - next)};
            next += static_cast<int>(assignment.count);
            return assignment;
        },
        [&](const WorkReport& report, const unsigned char* payload, std::size_t) {
            std::size_t offset = 0;
            for (std::int64_t index = report.first; index < report.first + report.count; ++index) {
                const Tile tile = grid.tile(static_cast<int>(index));
                for (int y = tile.y0; y < tile.y1; ++y) {
                    const std::size_t bytes = sizeof(glm::vec3) * static_cast<std::size_t>(tile.x1 - tile.x0);
                    std::memcpy(&result.image.at(tile.x0, y), payload + offset, bytes);
                    offset += bytes;
                }
                if (progress != nullptr) {
                    progress->tileFinished(index == report.first ? unpackRays(report).total() : 0);
                }
            }
            result.rays += unpackRays(report);
            result.nanPixels += report.nanPixels;
            result.samples += unpackSamples(report);
        });
    return result;
}

// MPI for the lifetime of the object: MPI_Init_thread (MPI_THREAD_FUNNELED: only the main thread
// calls MPI; OpenMP threads render) and MPI_Finalize. Not copyable; one per process.
class MpiSession {
public:
    // Whether a launcher started this process as a rank of a job: mpirun/mpiexec (Open MPI, MPICH,
    // Hydra) or srun (PMI, PMIx) set these variables. A plain `tessera` run does not start MPI at all.
    static bool launchedByLauncher() {
        for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"}) {
            if (std::getenv(variable) != nullptr) {
                return true;
            }
        }
        return false;
    }

    MpiSession(int& argc, char**& argv) {
        int provided = 0;
        MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
    ~MpiSession() { MPI_Finalize(); }
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;

    int rank() const { return rank_; }
    int size() const { return size_; }

private:
    int rank_ = 0;
    int size_ = 1;
};

// `mpirun -np 1`: MPI is started, but the one rank works as a process alone.
class OneRankJob final : public SingleProcess {
public:
    explicit OneRankJob(std::unique_ptr<MpiSession> session) : session_(std::move(session)) {}

private:
    std::unique_ptr<MpiSession> session_;
};

// The ranks of a job of two or more.
class MpiJob final : public Distribution {
public:
    explicit MpiJob(std::unique_ptr<MpiSession> session) : session_(std::move(session)) {}

    int rank() const override { return session_->rank(); }
    int size() const override { return session_->size(); }

    void meetReady() override {
        const int code = meetAtStart(0);
        if (code != 0) {
            throw JobFailedElsewhere{code};
        }
    }

    RenderResult renderImage(const Renderer& renderer, RenderProgress* progress, const CancelFlag*) override {
        return renderOverMpi(renderer, *this, progress);
    }

    AnimateSummary renderAnimation(SceneDescription& description, const AnimateOptions& options, std::FILE* out,
                                   std::FILE* err) override {
        return renderAnimationOverMpi(description, options, *this, out, err);
    }

    int reportError(const char* message, int exitCode) override {
        if (!started_) {
            const int jobCode = meetAtStart(exitCode);
            // Rank 0 always prints its error; another rank only when rank 0 had none, so that an
            // error every rank meets is printed once.
            if (isRoot() || rootStartCode_ == 0) {
                const std::string rank = isRoot() ? "" : "rank " + std::to_string(this->rank()) + ": ";
                std::fprintf(stderr, "tessera: %serror: %s\n", rank.c_str(), message);
            }
            return jobCode;
        }
        std::fprintf(stderr, "tessera: rank %d: error: %s\n", rank(), message);
        std::fflush(stderr);
        MPI_Abort(MPI_COMM_WORLD, exitCode);  // every rank ends; frames written so far stay on disk
        return exitCode;                      // MPI_Abort does not return
    }

private:
    // Every rank loads the scene and checks its settings on its own before the distributed work
    // starts; there they meet (a collective call), each with its exit code: 0 when it is ready, or
    // that of its error. Returns the largest, so that every rank of a job in which one failed
    // exits with that code, and none waits for a rank that is gone.
    int meetAtStart(int exitCode) {
        std::vector<int> codes(static_cast<std::size_t>(size()), 0);
        MPI_Allgather(&exitCode, 1, MPI_INT, codes.data(), 1, MPI_INT, MPI_COMM_WORLD);
        started_ = true;
        rootStartCode_ = codes[0];
        return *std::max_element(codes.begin(), codes.end());
    }

    std::unique_ptr<MpiSession> session_;
    bool started_ = false;  // the ranks have met: an error now ends the job
    int rootStartCode_ = 0;
};

}  // namespace

std::unique_ptr<Distribution> joinDistribution(int& argc, char**& argv) {
    if (!MpiSession::launchedByLauncher()) {
        return std::make_unique<SingleProcess>();
    }
    auto session = std::make_unique<MpiSession>(argc, argv);
    if (session->size() == 1) {
        return std::make_unique<OneRankJob>(std::move(session));
    }
    return std::make_unique<MpiJob>(std::move(session));
}

}  // namespace tessera
