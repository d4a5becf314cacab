// The systemd watchdog: WATCHDOG=1 goes out only while the loop runs and
// calls ServiceNotifier::watchdog(), so a stalled loop stops the pings and
// systemd (WatchdogSec=) restarts the service. A datagram socket stands in
// for systemd's $NOTIFY_SOCKET.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "marq/base/clock.h"
#include "marq/hal/service_notifier.h"
#include "support/notify_socket.h"
#include "support/run_program.h"

namespace {

constexpr std::int64_t kMs = 1'000'000;

using Message = marq::testing::NotifyMessage;
using marq::testing::NotifySocket;

int count(const std::vector<Message>& m, const std::string& text, std::int64_t from,
          std::int64_t to) {
    int n = 0;
    for (const auto& x : m)
        if (x.text == text && x.atNs >= from && x.atNs < to) ++n;
    return n;
}

}  // namespace

TEST(Watchdog, PingsStopWhileTheLoopStalls) {
    const NotifySocket sock("watchdog-inproc.sock");
    ASSERT_TRUE(sock.bound());
    ::setenv("NOTIFY_SOCKET", sock.path().c_str(), 1);
    ::setenv("WATCHDOG_USEC", "200000", 1);  // WatchdogSec=200ms
    ::unsetenv("WATCHDOG_PID");
    marq::hal::ServiceNotifier notifier;  // sd_notify() reads NOTIFY_SOCKET at each call
    ::unsetenv("WATCHDOG_USEC");
    if (!notifier.watchdogEnabled()) GTEST_SKIP() << "built without libsystemd";

    std::vector<Message> got;
    auto loop = [&](std::int64_t durationNs) {  // a frame loop at ~200 Hz
        const std::int64_t end = marq::monotonicNs() + durationNs;
        while (marq::monotonicNs() < end) {
            notifier.watchdog();
            sock.drain(got);
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    };
    const std::int64_t t0 = marq::monotonicNs();
    loop(1000 * kMs);
    const std::int64_t stallStart = marq::monotonicNs();
    sock.collect(700 * kMs, got);  // the loop is stuck: nobody calls watchdog()
    const std::int64_t stallEnd = marq::monotonicNs();
    loop(300 * kMs);
    const std::int64_t t1 = marq::monotonicNs();
    ::unsetenv("NOTIFY_SOCKET");

    for (const auto& m : got) EXPECT_EQ(m.text, "WATCHDOG=1");
    std::printf("WATCHDOG=1: %d in 1 s of loop, %d in the 0.7 s stall, %d in 0.3 s after\n",
                count(got, "WATCHDOG=1", t0, stallStart),
                count(got, "WATCHDOG=1", stallStart, stallEnd),
                count(got, "WATCHDOG=1", stallEnd, t1));
    // Half the interval between pings: about 10 in a second of running loop.
    EXPECT_GE(count(got, "WATCHDOG=1", t0, stallStart), 5);
    EXPECT_LE(count(got, "WATCHDOG=1", t0, stallStart), 11);
    EXPECT_EQ(count(got, "WATCHDOG=1", stallStart, stallEnd), 0);
    // The first iteration after the stall pings at once.
    EXPECT_GE(count(got, "WATCHDOG=1", stallEnd, stallEnd + 50 * kMs), 1);
    EXPECT_GE(count(got, "WATCHDOG=1", stallEnd, t1), 2);
}

// marqd itself: pings from its frame loop while frames flow, none while the
// process is stopped (SIGSTOP stands in for a stalled loop; see docs/hal.md),
// pings again after SIGCONT, STOPPING=1 on SIGTERM.
TEST(Watchdog, MarqdPingsFromItsFrameLoop) {
    const NotifySocket sock("watchdog-marqd.sock");
    ASSERT_TRUE(sock.bound());
    const auto dir = std::filesystem::path(::testing::TempDir()) / "watchdog-marqd";
    std::filesystem::create_directories(dir);
    const std::filesystem::path generated = MARQ_GENERATED_DIR;
    const auto config = dir / "marqd.yaml";
    std::ofstream(config) << "source:\n  path: " << (generated / "small.y4m").string()
                          << "\n  pacing: realtime\n  loop: true\n"
                          << "camera:\n  calibration: " << (generated / "small.calib.yaml").string()
                          << "\ntracker:\n  marker_size: 0.08\n";
    const pid_t pid = marq::testing::startProgram(
        {MARQD_BINARY, "--config", config.string()},
        {{"NOTIFY_SOCKET", sock.path()}, {"WATCHDOG_USEC", "200000"}}, "watchdog-marqd");

    std::vector<Message> got;
    const std::int64_t readyBy = marq::monotonicNs() + 30'000 * kMs;
    while (count(got, "READY=1", 0, INT64_MAX) == 0 && marq::monotonicNs() < readyBy)
        sock.collect(10 * kMs, got);
    ASSERT_EQ(count(got, "READY=1", 0, INT64_MAX), 1) << "marqd never became ready";

    const std::int64_t runStart = marq::monotonicNs();
    sock.collect(1000 * kMs, got);
    ::kill(pid, SIGSTOP);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // what was in flight arrives
    sock.drain(got);
    const std::int64_t stallStart = marq::monotonicNs();
    sock.collect(700 * kMs, got);
    const std::int64_t stallEnd = marq::monotonicNs();
    ::kill(pid, SIGCONT);
    sock.collect(600 * kMs, got);
    ::kill(pid, SIGTERM);
    const auto result = marq::testing::waitProgram(pid, "watchdog-marqd");
    sock.drain(got);

    EXPECT_EQ(result.exitCode, 0) << result.err;
    std::printf("marqd WATCHDOG=1: %d in 1 s running, %d in 0.7 s stopped, %d after SIGCONT\n",
                count(got, "WATCHDOG=1", runStart, stallStart),
                count(got, "WATCHDOG=1", stallStart, stallEnd),
                count(got, "WATCHDOG=1", stallEnd, INT64_MAX));
    EXPECT_GE(count(got, "WATCHDOG=1", runStart, stallStart), 3);
    EXPECT_EQ(count(got, "WATCHDOG=1", stallStart, stallEnd), 0);
    EXPECT_GE(count(got, "WATCHDOG=1", stallEnd, INT64_MAX), 1);
    EXPECT_EQ(count(got, "STOPPING=1", stallEnd, INT64_MAX), 1);
}
