#include "tessera/app/InterruptWatcher.hpp"

#include <pthread.h>
#include <unistd.h>

#include <cstring>

namespace tessera {

InterruptWatcher::InterruptWatcher(std::string lost) : lost_(std::move(lost)) {
    sigemptyset(&watched_);
    sigaddset(&watched_, SIGINT);
    sigaddset(&watched_, SIGTERM);
    const int error = pthread_sigmask(SIG_BLOCK, &watched_, &previousMask_);
    if (error != 0) {
        throw Error(ExitCode::failure, std::string("cannot block SIGINT: ") + std::strerror(error));
    }
    waiter_ = std::thread([this] { wait(); });
}

InterruptWatcher::~InterruptWatcher() {
    // Wake the waiting thread with a signal aimed at it alone; it sees stopping_ and returns
    // without acting on it.
    stopping_.store(true);
    pthread_kill(waiter_.native_handle(), SIGINT);
    waiter_.join();
    pthread_sigmask(SIG_SETMASK, &previousMask_, nullptr);
}

void InterruptWatcher::cooperate() {
    const std::lock_guard<std::mutex> lock(phase_);
    cooperating_ = true;
}

void InterruptWatcher::endOnSignal() {
    {
        const std::lock_guard<std::mutex> lock(phase_);
        cooperating_ = false;
    }
    if (flag_.requested()) {
        throw interrupted();
    }
}

const char* InterruptWatcher::signalName() const {
    return received_.load() == SIGTERM ? "SIGTERM" : "SIGINT";
}

Error InterruptWatcher::interrupted() const {
    return Error(ExitCode::interrupted, std::string("interrupted by ") + signalName() + "; " + lost_);
}

void InterruptWatcher::wait() {
    for (;;) {
        int signal = 0;
        // sigwait fails only for an invalid set (EINVAL), which watched_ is not; stop waiting if so.
        if (sigwait(&watched_, &signal) != 0 || stopping_.load()) {
            return;
        }
        int none = 0;
        received_.compare_exchange_strong(none, signal);
        const std::lock_guard<std::mutex> lock(phase_);
        if (cooperating_) {
            flag_.request();
            continue;
        }
        // The main thread is inside work that cannot be stopped and holds no partial output:
        // end here. write(2) and _exit(2) are all this needs; no lock of stdio is taken.
        const std::string message = "tessera: error: " + std::string(interrupted().what()) + "\n";
        const ssize_t written = ::write(STDERR_FILENO, message.data(), message.size());
        static_cast<void>(written);  // nothing more can be done about a failed report
        ::_exit(static_cast<int>(ExitCode::interrupted));
    }
}

}  // namespace tessera
