#pragma once

#include <atomic>

namespace tessera {

// A request to stop work early, made by one thread and seen by others. The render owns one and
// hands it to whoever may cancel it (InterruptWatcher, on Ctrl-C); its threads read it before every
// block of pixels and inside a block's sample loops (a row of sample grids, a batch of adaptive
// samples), so a request takes effect within one of those per thread.
// Relaxed ordering is enough: the flag guards no other data, and the threads only need to see the
// request eventually (in practice within nanoseconds).
class CancelFlag {
public:
    void request() { requested_.store(true, std::memory_order_relaxed); }
    bool requested() const { return requested_.load(std::memory_order_relaxed); }

private:
    std::atomic<bool> requested_{false};
};

}  // namespace tessera
