#pragma once

#include <cstdint>

namespace tessera {

// Where a render reports its progress: once per finished tile, from whichever render thread
// finished it. The renderer knows no terminal or file; the command line's ProgressReporter
// (app/Progress.hpp) draws the progress line from these calls.
// Contract: tileFinished is safe to call from several threads at once.
class RenderProgress {
public:
    virtual ~RenderProgress() = default;
    virtual void tileFinished(std::uint64_t raysInTile) = 0;
};

}  // namespace tessera
