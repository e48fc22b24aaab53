#include "tessera/app/Progress.hpp"

#include <unistd.h>

namespace tessera {

ProgressReporter::ProgressReporter(int totalTiles, bool quiet, std::FILE* stream)
    : stream_(stream),
      totalTiles_(totalTiles),
      redraw_(!quiet && ::isatty(::fileno(stream)) != 0),
      start_(Clock::now()),
      lastPrint_(start_) {}

void ProgressReporter::tileFinished(std::uint64_t raysInTile) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++finishedTiles_;
    rays_ += raysInTile;
    if (redraw_ && Clock::now() - lastPrint_ >= std::chrono::milliseconds(100)) {
        print(false);
    }
}

void ProgressReporter::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    print(true);
}

void ProgressReporter::abandon() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (redraw_) {
        std::fputc('\n', stream_);
        std::fflush(stream_);
    }
}

void ProgressReporter::print(bool final) {
    const auto now = Clock::now();
    lastPrint_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double fraction = totalTiles_ > 0 ? static_cast<double>(finishedTiles_) / totalTiles_ : 1.0;
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    const double mrays = elapsed > 0.0 ? static_cast<double>(rays_) / elapsed * 1e-6 : 0.0;
    std::fprintf(stream_, "%srendering %5.1f%%  %6.1f s elapsed  ETA %6.1f s  %7.2f Mrays/s%s",
                 redraw_ ? "\r" : "", 100.0 * fraction, elapsed, eta, mrays, final ? "\n" : "");
    std::fflush(stream_);
}

}  // namespace tessera
