#pragma once
/// \file
/// Private: real-time pacing of the file-backed sources without blocking
/// past a timeout. A frame is due at the first next()'s time plus its
/// stream timestamp; until then next() says NotYet and a timerfd, armed for
/// the frame's time, is the source's waitFd().

#include <poll.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>

#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/unique_fd.h"
#include "marq/capture/frame_source.h"

namespace marq::capture::detail {

class PacingClock {
public:
    explicit PacingClock(Pacing pacing) {
        if (pacing != Pacing::RealTime) return;
        timer_ = UniqueFd(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK));
        if (timer_.get() < 0) throw Error::fromErrno("pacing: timerfd_create", errno);
        arm(1);  // the first frame is due at once: a caller waiting on fd() asks for it
    }

    /// -1 without pacing (always due).
    int fd() const { return timer_.get(); }

    /// True when the frame at stream time `timestampNs` is due, waiting up
    /// to `timeout` for it; the clock starts at the first call.
    bool due(std::int64_t timestampNs, std::chrono::milliseconds timeout) {
        if (timer_.get() < 0) return true;
        const std::int64_t now = monotonicNs();
        if (!started_) {
            startNs_ = now;
            started_ = true;
        }
        const std::int64_t target = startNs_ + timestampNs;
        if (now >= target) return delivered();
        arm(target);
        pollfd p{timer_.get(), POLLIN, 0};
        const int ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
        if (ready < 0 && errno != EINTR) throw Error::fromErrno("pacing: poll", errno);
        return monotonicNs() >= target && delivered();
    }

private:
    /// The frame goes out: the timer fires at once, so a caller waiting on
    /// fd() comes back and learns the next frame's time from next().
    bool delivered() {
        drain();
        arm(1);  // an absolute time in the past: expired immediately
        return true;
    }

    void arm(std::int64_t absoluteNs) {
        drain();
        itimerspec spec{};
        spec.it_value.tv_sec = static_cast<time_t>(absoluteNs / 1'000'000'000);
        spec.it_value.tv_nsec = static_cast<long>(absoluteNs % 1'000'000'000);
        if (::timerfd_settime(timer_.get(), TFD_TIMER_ABSTIME, &spec, nullptr) != 0)
            throw Error::fromErrno("pacing: timerfd_settime", errno);
    }

    void drain() {
        std::uint64_t expirations = 0;
        [[maybe_unused]] const ssize_t n = ::read(timer_.get(), &expirations, sizeof expirations);
    }

    UniqueFd timer_;
    bool started_ = false;
    std::int64_t startNs_ = 0;
};

}  // namespace marq::capture::detail
