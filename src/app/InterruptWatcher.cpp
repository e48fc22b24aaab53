#include "tessera/app/InterruptWatcher.hpp"

#include "tessera/core/Error.hpp"

#include <pthread.h>

#include <cstring>

namespace tessera {

InterruptWatcher::InterruptWatcher(CancelFlag& flag) : flag_(flag) {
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
    // without touching the flag.
    stopping_.store(true);
    pthread_kill(waiter_.native_handle(), SIGINT);
    waiter_.join();
    pthread_sigmask(SIG_SETMASK, &previousMask_, nullptr);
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
        flag_.request();
    }
}

}  // namespace tessera
