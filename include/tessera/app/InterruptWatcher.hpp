#pragma once

#include "tessera/core/Error.hpp"
#include "tessera/render/CancelFlag.hpp"

#include <signal.h>

#include <atomic>
#include <mutex>
#include <string>
#include <thread>

namespace tessera {

// What SIGINT (Ctrl-C) and SIGTERM do to a command, for as long as the watcher lives, with no
// signal handler and no global state: the constructor blocks both signals in the calling thread,
// so every thread started from it afterwards (OpenMP's included) inherits the blocked mask and the
// kernel can deliver them only to the one thread that waits for them with sigwait (POSIX.1-2008).
// That thread then does ordinary work; nothing runs in signal context. What it does depends on the
// phase the command is in (docs/reliability.md, "Ctrl-C"):
//  - ending (from the start): work that cannot be stopped midway is running (parsing, tinyobjloader,
//    the tree builds, texture decoding, image encoding). The watcher prints
//    "tessera: error: interrupted by SIGINT; <lost>" and ends the process at once with exit code
//    130 (_exit: no destructor runs, no buffer is flushed). Contract: in this phase the command has
//    no file of its own half-written; its outputs are written as PendingFiles in the other phase.
//  - cooperating (after cooperate()): the work checks the flag (the renderer before every pixel, a
//    PendingFile between pieces); the watcher requests a stop on it, and the command throws
//    interrupted() once the work has stopped, removing what it had not committed.
//
// Contract: construct it on the main thread before any other thread exists (before the first
// OpenMP region), or those threads would still take the signals' default action. The destructor
// stops the waiting thread and restores the previous signal mask.
class InterruptWatcher {
public:
    // `lost` ends the message: what a stop costs ("no image written").
    explicit InterruptWatcher(std::string lost);
    ~InterruptWatcher();
    InterruptWatcher(const InterruptWatcher&) = delete;
    InterruptWatcher& operator=(const InterruptWatcher&) = delete;

    // The flag a signal sets while cooperating, for the work to check.
    const CancelFlag& flag() const { return flag_; }
    // From now on a signal requests a stop on flag() instead of ending the process.
    void cooperate();
    // From now on a signal ends the process. Throws interrupted() if one requested a stop while the
    // command was cooperating, so that no request is lost between the phases.
    void endOnSignal();
    // The error of a requested stop: "interrupted by SIGINT; <lost>", exit code 130.
    // Contract: flag().requested().
    Error interrupted() const;

private:
    void wait();
    const char* signalName() const;

    CancelFlag flag_;
    std::string lost_;
    sigset_t watched_;
    sigset_t previousMask_;
    std::mutex phase_;         // held while the phase changes and while a signal is acted on
    bool cooperating_ = false;  // under phase_
    std::atomic<bool> stopping_{false};
    std::atomic<int> received_{0};
    std::thread waiter_;
};

}  // namespace tessera
