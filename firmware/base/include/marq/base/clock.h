#pragma once
/// \file
/// Monotonic time in nanoseconds: the one time base for frames, stage timings
/// and pacing.

#include <cerrno>
#include <cstdint>
#include <ctime>

namespace marq {

inline std::int64_t monotonicNs() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Sleeps until monotonicNs() reaches `targetNs`. An absolute deadline: a
/// signal that interrupts the sleep does not stretch it.
inline void sleepUntilMonotonicNs(std::int64_t targetNs) {
    timespec target{};
    target.tv_sec = static_cast<time_t>(targetNs / 1'000'000'000);
    target.tv_nsec = static_cast<long>(targetNs % 1'000'000'000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr) == EINTR) {
    }
}

}  // namespace marq
