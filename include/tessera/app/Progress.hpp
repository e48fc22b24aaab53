#pragma once

#include "tessera/render/RenderProgress.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>

namespace tessera {

// Reports render progress on a stream (stderr): percent of tiles, elapsed time, ETA and Mrays/s.
// On a terminal the line is redrawn in place at most every 100 ms; otherwise, or when `quiet`, only
// one final line is written. Safe to call from render threads.
class ProgressReporter final : public RenderProgress {
public:
    ProgressReporter(int totalTiles, bool quiet, std::FILE* stream = stderr);

    void tileFinished(std::uint64_t raysInTile) override;
    void finish();
    // Ends a line that is being redrawn, without a final report (the render was cancelled), so that
    // a message after it starts on a line of its own.
    void abandon();

private:
    void print(bool final);

    using Clock = std::chrono::steady_clock;
    std::FILE* stream_;
    int totalTiles_;
    int finishedTiles_ = 0;
    std::uint64_t rays_ = 0;
    bool redraw_;
    Clock::time_point start_;
    Clock::time_point lastPrint_;
    std::mutex mutex_;
};

}  // namespace tessera
