// Waiting for a buffer to come back when consumers hold them all: the wait
// sleeps in poll() (one call per wait, not a spin), ends as soon as a
// consumer lets go on another thread, and leaves an event loop a
// descriptor that says so.

#include <gtest/gtest.h>
#include <poll.h>

#include <array>
#include <chrono>
#include <thread>

#include "marq/base/clock.h"
#include "marq/capture/buffer_return.h"
#include "marq/capture/frame_pool.h"

namespace {

using marq::monotonicNs;
using marq::capture::BufferReturn;
using marq::capture::FramePool;
using marq::capture::FrameRef;

constexpr std::size_t kSlots = 3;

struct HeldPool {
    BufferReturn returns;
    FramePool pool{kSlots, [this](std::size_t) { returns.notify(); }};
    std::array<FrameRef, kSlots> held;
    HeldPool() {
        for (std::size_t i = 0; i < kSlots; ++i) held[i] = pool.publish(i);
    }
};

bool readable(int fd) {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, 0) == 1;
}

TEST(BufferReturn, AFreeSlotNeedsNoWait) {
    HeldPool h;
    h.held[1].reset();
    EXPECT_TRUE(h.returns.waitForFree(h.pool, 1000));
    EXPECT_EQ(h.returns.polls(), 0u);
}

TEST(BufferReturn, EveryBufferHeldSleepsThroughTheTimeoutInOnePoll) {
    HeldPool h;
    const std::int64_t start = monotonicNs();
    EXPECT_FALSE(h.returns.waitForFree(h.pool, 200));
    const std::int64_t waitedMs = (monotonicNs() - start) / 1'000'000;
    EXPECT_GE(waitedMs, 195);
    EXPECT_LT(waitedMs, 1000);
    // A spin would have polled thousands of times in 200 ms.
    EXPECT_EQ(h.returns.polls(), 1u);
    EXPECT_FALSE(readable(h.returns.fd()));
}

TEST(BufferReturn, AReleaseOnAnotherThreadEndsTheWaitAtOnce) {
    HeldPool h;
    std::thread consumer([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        h.held[2].reset();
    });
    const std::int64_t start = monotonicNs();
    EXPECT_TRUE(h.returns.waitForFree(h.pool, 5000));
    const std::int64_t waitedMs = (monotonicNs() - start) / 1'000'000;
    consumer.join();
    EXPECT_GE(waitedMs, 45);
    EXPECT_LT(waitedMs, 2000);
    EXPECT_LE(h.returns.polls(), 2u);
}

TEST(BufferReturn, ATimedOutWaitLeavesTheDescriptorToWatch) {
    HeldPool h;
    EXPECT_FALSE(h.returns.waitForFree(h.pool, 0));
    EXPECT_FALSE(readable(h.returns.fd()));
    h.held[0].reset();
    EXPECT_TRUE(readable(h.returns.fd()));
    EXPECT_TRUE(h.returns.waitForFree(h.pool, 0));
    EXPECT_FALSE(readable(h.returns.fd()));
}

TEST(BufferReturn, ReleasesWhileNobodyWaitsCostNoWakeUp) {
    HeldPool h;
    h.held[0].reset();
    h.held[1].reset();
    EXPECT_FALSE(readable(h.returns.fd()));
}

}  // namespace
