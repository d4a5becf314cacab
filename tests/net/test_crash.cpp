#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <random>
#include <set>
#include <thread>

#include "marq/net/state_store.h"
#include "net_test_util.h"

namespace marq::net {
namespace {

// The child: applies numbered operations as fast as it can and, after each
// returns (so after its journal record is fdatasync'ed), writes the number to
// the pipe — its acknowledgement. It runs until it is killed.
[[noreturn]] void runChild(const std::filesystem::path& dir, int ackFd) {
    try {
        // Small snapshot interval: kills also land in snapshot writes.
        StateStore store(StoreOptions{dir, true, 7});
        for (std::uint32_t i = 0;; ++i) {
            const Result r = store.apply({OpKind::AddElement,
                                          "/Game",
                                          false,
                                          {},
                                          "<Item i=\"" + std::to_string(i) + "\"/>",
                                          {}});
            if (!r.ok()) ::_exit(3);
            if (::write(ackFd, &i, sizeof i) != static_cast<ssize_t>(sizeof i)) ::_exit(4);
        }
    } catch (...) {
        ::_exit(2);
    }
}

TEST(Crash, KilledAtRandomMomentsLosesNoAcknowledgedOperation) {
    const unsigned seed = std::random_device{}();
    std::mt19937 rng(seed);
    SCOPED_TRACE("seed " + std::to_string(seed));
    constexpr int kRounds = 20;
    std::size_t totalAcked = 0;
    for (int round = 0; round < kRounds; ++round) {
        const test::ScratchDir dir;
        {
            StateStore init(StoreOptions{dir.path(), true, 0});
            ASSERT_TRUE(init.apply({OpKind::AddElement, "/", false, {}, "<Game/>", {}}).ok());
        }
        int fds[2];
        ASSERT_EQ(::pipe(fds), 0);
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            ::close(fds[0]);
            runChild(dir.path(), fds[1]);
        }
        ::close(fds[1]);
        std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 60000));
        ::kill(child, SIGKILL);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        ASSERT_TRUE(WIFSIGNALED(status)) << "child exited by itself, status " << status;

        std::set<std::uint32_t> acked;
        std::uint32_t index = 0;
        ssize_t n = 0;
        while ((n = ::read(fds[0], &index, sizeof index)) == static_cast<ssize_t>(sizeof index)) {
            acked.insert(index);
        }
        ::close(fds[0]);

        StateStore recovered(StoreOptions{dir.path(), true, 0});
        const Result r = recovered.document().getAttribute("/Game/Item/@i");
        std::vector<std::uint32_t> found;
        for (const auto& v : r.values) found.push_back(static_cast<std::uint32_t>(std::stoul(v)));
        // Nothing corrupted: items 0..k-1 in order, each once.
        for (std::size_t i = 0; i < found.size(); ++i) ASSERT_EQ(found[i], i) << "round " << round;
        // Every acknowledged operation survived (one more may have been
        // journaled but not yet acknowledged when the kill came).
        const std::size_t expectAtLeast = acked.empty() ? 0 : *acked.rbegin() + 1;
        EXPECT_EQ(acked.size(), expectAtLeast);
        EXPECT_GE(found.size(), expectAtLeast) << "round " << round;
        EXPECT_LE(found.size(), expectAtLeast + 1) << "round " << round;
        totalAcked += acked.size();
        std::printf(
            "round %2d: %zu acknowledged, %zu recovered (snapshot %ju, %zu replayed, "
            "%ju torn bytes)\n",
            round, acked.size(), found.size(), recovered.recovery().snapshotSeq,
            recovered.recovery().replayed, recovered.recovery().discardedBytes);
    }
    EXPECT_GT(totalAcked, 0U);
}

}  // namespace
}  // namespace marq::net
