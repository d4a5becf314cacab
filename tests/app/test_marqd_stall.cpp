// debug.stall_after_frames, the watchdog test aid: marqd pings the
// watchdog while frames flow and stops pinging (and making frames) once it
// stalls, exactly what systemd's WatchdogSec= acts on. A datagram socket
// stands in for systemd's $NOTIFY_SOCKET.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "marq/base/clock.h"
#include "support/notify_socket.h"
#include "support/run_program.h"

namespace {

constexpr std::int64_t kMs = 1'000'000;

using Message = marq::testing::NotifyMessage;
using marq::testing::NotifySocket;

int count(const std::vector<Message>& m, const std::string& text) {
    int n = 0;
    for (const auto& x : m) n += x.text == text ? 1 : 0;
    return n;
}

TEST(MarqdStall, StallAfterFramesStopsTheWatchdogPingsUntilStopped) {
    const NotifySocket sock("marqd-stall.sock");
    ASSERT_TRUE(sock.bound());
    const auto dir = std::filesystem::path(::testing::TempDir()) / "marqd-stall";
    std::filesystem::create_directories(dir);
    const std::filesystem::path generated = MARQ_GENERATED_DIR;
    const auto config = dir / "marqd.yaml";
    std::ofstream(config) << "source:\n  path: " << (generated / "small.y4m").string()
                          << "\n  pacing: realtime\n  loop: true\n"
                          << "compositor:\n  enabled: false\n"
                          << "debug:\n  stall_after_frames: 30\n";
    // A log of an earlier run must not look like this run's stall.
    std::filesystem::remove(std::filesystem::path(::testing::TempDir()) / "marqd-stall.err");
    const pid_t pid = marq::testing::startProgram(
        {MARQD_BINARY, "--config", config.string()},
        {{"NOTIFY_SOCKET", sock.path()}, {"WATCHDOG_USEC", "200000"}}, "marqd-stall");

    // 30 frames at 30 fps: about a second of pings, then silence.
    const std::string errFile = ::testing::TempDir() + "/marqd-stall.err";
    std::vector<Message> running;
    const std::int64_t deadline = marq::monotonicNs() + 30'000 * kMs;
    while (marq::testing::slurp(errFile).find("stalling after") == std::string::npos &&
           marq::monotonicNs() < deadline)
        sock.collect(10 * kMs, running);
    ASSERT_EQ(count(running, "READY=1"), 1) << "marqd never became ready";
    ASSERT_NE(marq::testing::slurp(errFile).find("stalling after"), std::string::npos)
        << "marqd never stalled";
    sock.collect(50 * kMs, running);  // what was in flight arrives
    std::vector<Message> stalled;
    sock.collect(1000 * kMs, stalled);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "a stall is not an exit";
    ::kill(pid, SIGTERM);
    const auto result = marq::testing::waitProgram(pid, "marqd-stall");

    std::printf("WATCHDOG=1: %d before the stall, %d in the 1 s after it\n",
                count(running, "WATCHDOG=1"), count(stalled, "WATCHDOG=1"));
    EXPECT_GE(count(running, "WATCHDOG=1"), 2);
    EXPECT_EQ(count(stalled, "WATCHDOG=1"), 0) << "pings go on while stalled";
    EXPECT_EQ(result.exitCode, 0) << result.err;
    EXPECT_NE(result.err.find("debug.stall_after_frames: stalling after 30 frames"),
              std::string::npos)
        << result.err;
}

}  // namespace
