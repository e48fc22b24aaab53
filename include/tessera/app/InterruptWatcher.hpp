#pragma once

#include "tessera/render/CancelFlag.hpp"

#include <signal.h>

#include <atomic>
#include <thread>

namespace tessera {

// Turns SIGINT (Ctrl-C) and SIGTERM into a request on a CancelFlag for as long as it lives, with no
// signal handler and no global state: the constructor blocks both signals in the calling thread,
// so every thread started from it afterwards (OpenMP's included) inherits the blocked mask and the
// kernel can deliver them only to the one thread that waits for them with sigwait (POSIX.1-2008).
// That thread then does ordinary work (it sets the flag); nothing runs in signal context.
//
// Contract: construct it on the main thread before any other thread exists (before the first
// OpenMP region), or those threads would still take the signals' default action. The destructor
// stops the waiting thread and restores the previous signal mask.
class InterruptWatcher {
public:
    explicit InterruptWatcher(CancelFlag& flag);
    ~InterruptWatcher();
    InterruptWatcher(const InterruptWatcher&) = delete;
    InterruptWatcher& operator=(const InterruptWatcher&) = delete;

    // The signal that requested the stop (SIGINT or SIGTERM); 0 while none has arrived.
    int signalReceived() const { return received_.load(); }

private:
    void wait();

    CancelFlag& flag_;
    sigset_t watched_;
    sigset_t previousMask_;
    std::atomic<bool> stopping_{false};
    std::atomic<int> received_{0};
    std::thread waiter_;
};

}  // namespace tessera
