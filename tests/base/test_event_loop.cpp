// The event loop's three wake-ups (stop eventfd, timerfd tick, a watched
// descriptor) and its timeout, measured against the monotonic clock.

#include <gtest/gtest.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <csignal>
#include <thread>

#include "marq/base/clock.h"
#include "marq/base/event_loop.h"

using namespace std::chrono_literals;

namespace {

std::int64_t msSince(std::int64_t startNs) { return (marq::monotonicNs() - startNs) / 1'000'000; }

}  // namespace

TEST(EventLoop, TimesOutWhenNothingHappens) {
    marq::EventLoop loop;
    const std::int64_t start = marq::monotonicNs();
    const marq::Wakeup w = loop.wait(30ms);
    EXPECT_TRUE(w.timedOut);
    EXPECT_FALSE(w.stop);
    EXPECT_EQ(w.ticks, 0U);
    EXPECT_GE(msSince(start), 29);
}

TEST(EventLoop, StopFromAnotherThreadWakesAWaitWithoutLimit) {
    marq::EventLoop loop;
    EXPECT_FALSE(loop.stopRequested());
    std::thread stopper([&] {
        std::this_thread::sleep_for(20ms);
        loop.requestStop();
    });
    const std::int64_t start = marq::monotonicNs();
    const marq::Wakeup w = loop.wait(marq::EventLoop::kForever);
    stopper.join();
    EXPECT_TRUE(w.stop);
    EXPECT_LT(msSince(start), 2000);
    // A stop stays: every later wait returns at once.
    EXPECT_TRUE(loop.stopRequested());
    EXPECT_TRUE(loop.wait(marq::EventLoop::kForever).stop);
}

TEST(EventLoop, SignalWritesTheStopEventfd) {
    marq::EventLoop loop;
    loop.stopOnSignals();
    ASSERT_EQ(::raise(SIGTERM), 0);  // the process survives: the handler only writes
    const marq::Wakeup w = loop.wait(1000ms);
    EXPECT_TRUE(w.stop);
    EXPECT_FALSE(w.timedOut);
    std::signal(SIGTERM, SIG_DFL);
}

TEST(EventLoop, TimerTicksAndCountsMissedPeriods) {
    marq::EventLoop loop;
    loop.setTick(10ms);
    const marq::Wakeup first = loop.wait(1000ms);
    EXPECT_FALSE(first.timedOut);
    EXPECT_GE(first.ticks, 1U);
    std::this_thread::sleep_for(55ms);  // busy elsewhere: five periods pass
    const marq::Wakeup late = loop.wait(1000ms);
    EXPECT_GE(late.ticks, 4U);
    EXPECT_LE(late.ticks, 7U);
    loop.setTick(0ms);
    EXPECT_TRUE(loop.wait(30ms).timedOut);
}

TEST(EventLoop, WatchedDescriptorReadiness) {
    marq::EventLoop loop;
    const marq::UniqueFd a(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
    const marq::UniqueFd b(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
    const std::size_t slotA = loop.watch(a.get());
    const std::size_t slotB = loop.watch(b.get());
    EXPECT_TRUE(loop.wait(0ms).timedOut);

    const std::uint64_t one = 1;
    ASSERT_EQ(::write(b.get(), &one, sizeof one), 8);
    const marq::Wakeup w = loop.wait(1000ms);
    EXPECT_FALSE(w.timedOut);
    EXPECT_FALSE(w.stop);
    EXPECT_FALSE(loop.readable(slotA));
    EXPECT_TRUE(loop.readable(slotB));

    // An emptied slot is no longer polled, though its old descriptor is ready.
    loop.rewatch(slotB, -1);
    EXPECT_TRUE(loop.wait(0ms).timedOut);
    EXPECT_FALSE(loop.readable(slotB));
    loop.rewatch(slotA, b.get());
    loop.wait(1000ms);
    EXPECT_TRUE(loop.readable(slotA));
}
