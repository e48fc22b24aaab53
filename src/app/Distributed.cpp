#include "tessera/app/Distributed.hpp"

#include "tessera/app/Progress.hpp"
#include "tessera/io/FrameSet.hpp"
#include "tessera/render/Tiles.hpp"

#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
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
    std::uint64_t rays[4] = {0, 0, 0, 0};  // primary, shadow, reflection, refraction
    std::uint64_t nanPixels = 0;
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
}

RayCounters unpackRays(const WorkReport& report) {
    RayCounters rays;
    rays.primary = report.rays[0];
    rays.shadow = report.rays[1];
    rays.reflection = report.rays[2];
    rays.refraction = report.rays[3];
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

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

void meetReady(const ProcessGroup& group) {
    const int code = group.session()->meetAtStart(0);
    if (code != 0) {
        throw JobFailedElsewhere{code};
    }
}

bool MpiSession::launchedByLauncher() {
    for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"}) {
        if (std::getenv(variable) != nullptr) {
            return true;
        }
    }
    return false;
}

MpiSession::MpiSession(int& argc, char**& argv) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
    MPI_Finalize();
}

int MpiSession::meetAtStart(int exitCode) {
    std::vector<int> codes(static_cast<std::size_t>(size_), 0);
    MPI_Allgather(&exitCode, 1, MPI_INT, codes.data(), 1, MPI_INT, MPI_COMM_WORLD);
    started_ = true;
    rootStartCode_ = codes[0];
    return *std::max_element(codes.begin(), codes.end());
}

void MpiSession::abortJob(int exitCode) {
    MPI_Abort(MPI_COMM_WORLD, exitCode);
    std::exit(exitCode);  // MPI_Abort does not return; this is for the compiler
}

AnimateSummary renderAnimationOverMpi(SceneDescription& description, const AnimateOptions& options,
                                      const ProcessGroup& group, std::FILE* out, std::FILE* err) {
    AnimateSummary summary;
    const int frameCount = description.animation.frameCount;
    if (group.isRoot()) {
        prepareOutputFolder(options.outputFolder);  // the folder's problems are usage errors, before the start
    }
    meetReady(group);
    if (!group.isRoot()) {
        const CameraSettings stillCamera = description.camera;
        WorkReport report;
        report.first = -1;
        for (;;) {
            sendReport(report, {});
            const Assignment assignment = receiveAssignment();
            if (assignment.count == 0) {
                return summary;
            }
            const auto start = Clock::now();
            const int frame = static_cast<int>(assignment.first);
            const RenderResult result = renderFrameToFile(description, stillCamera, frame, options);
            report = WorkReport{};
            report.first = frame;
            report.count = 1;
            report.seconds = secondsSince(start);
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
                     group.size() - 1);
    }
    AnimationProgress progress(static_cast<int>(frames.size()), options.quiet, out, err);
    const auto start = Clock::now();
    std::size_t next = 0;
    handOutWork(
        group.size() - 1,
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
    summary.seconds = secondsSince(start);
    return summary;
}

RenderResult renderOverMpi(const Renderer& renderer, const ProcessGroup& group, RenderProgress* progress) {
    const RenderSettings& settings = renderer.settings();
    const TileGrid grid(settings.width, settings.height, settings.tileSize);
    meetReady(group);
    RenderResult result;
    result.image = Image(settings.width, settings.height);

    if (!group.isRoot()) {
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
        }
    }

    // Batches of tiles: a few per render thread of the worker that asks, so that its threads have
    // tiles to share, yet small enough that the last batches leave no rank idle for long (at least
    // 4 batches per worker).
    const int tiles = grid.count();
    const int workers = group.size() - 1;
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
        });
    return result;
}

}  // namespace tessera
