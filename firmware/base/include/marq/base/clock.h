#pragma once
/// \file
/// Monotonic time in nanoseconds: the one time base for frames, stage timings
/// and pacing.

#include <cstdint>
#include <ctime>

namespace marq {

inline std::int64_t monotonicNs() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace marq
