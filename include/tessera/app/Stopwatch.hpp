#pragma once

#include <chrono>

namespace tessera {

// The wall-clock seconds since it was made, for the times the commands report.
// steady_clock: it never jumps when the system clock is set.
class Stopwatch {
public:
    double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

private:
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start_ = Clock::now();
};

}  // namespace tessera
