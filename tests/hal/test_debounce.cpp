// Debounce on recorded edge sequences: what a bouncing contact, a glitch and
// clean presses must produce.
#include <gtest/gtest.h>

#include <vector>

#include "marq/hal/debounce.h"

using marq::hal::debounceEdges;
using marq::hal::Debouncer;
using marq::hal::LevelSample;

namespace {

constexpr std::int64_t kMs = 1'000'000;

// A switch closing at t0: the contact bounces `bounces` times 0.3 ms apart
// and ends at `level`.
std::vector<LevelSample> bounce(std::int64_t t0, int bounces, bool level) {
    std::vector<LevelSample> edges;
    bool l = level;
    for (int i = 0; i < bounces; ++i) {
        edges.push_back({t0 + i * 300'000, l});
        l = !l;
    }
    edges.back().level = level;  // the last edge leaves it at the final level
    return edges;
}

}  // namespace

TEST(Debounce, BounceOfSeveralEdgesGivesOneChange) {
    auto edges = bounce(100 * kMs, 7, true);
    const auto changes = debounceEdges(edges, false, 20 * kMs, 1000 * kMs);
    ASSERT_EQ(changes.size(), 1u);
    EXPECT_TRUE(changes[0].level);
    EXPECT_EQ(changes[0].firstEdgeNs, 100 * kMs);
    EXPECT_EQ(changes[0].settledNs, edges.back().timestampNs + 20 * kMs);
}

TEST(Debounce, PressAndReleaseGiveTwoChanges) {
    auto edges = bounce(100 * kMs, 5, true);
    const auto release = bounce(400 * kMs, 4, false);
    edges.insert(edges.end(), release.begin(), release.end());
    const auto changes = debounceEdges(edges, false, 20 * kMs, 1000 * kMs);
    ASSERT_EQ(changes.size(), 2u);
    EXPECT_TRUE(changes[0].level);
    EXPECT_FALSE(changes[1].level);
    EXPECT_EQ(changes[1].firstEdgeNs, 400 * kMs);
}

TEST(Debounce, GlitchShorterThanThePeriodIsIgnored) {
    const std::vector<LevelSample> edges{{100 * kMs, true}, {105 * kMs, false}};
    EXPECT_TRUE(debounceEdges(edges, false, 20 * kMs, 1000 * kMs).empty());
}

TEST(Debounce, NothingSettlesBeforeThePeriodHasPassed) {
    const std::vector<LevelSample> edges{{100 * kMs, true}};
    EXPECT_TRUE(debounceEdges(edges, false, 20 * kMs, 119 * kMs).empty());
    EXPECT_EQ(debounceEdges(edges, false, 20 * kMs, 120 * kMs).size(), 1u);
}

TEST(Debounce, EdgesKeepExtendingTheBurst) {
    // Edges every 10 ms for 100 ms with a 20 ms period: one burst, one change.
    std::vector<LevelSample> edges;
    bool l = true;
    for (int i = 0; i <= 10; ++i, l = !l) edges.push_back({i * 10 * kMs, l});
    const auto changes = debounceEdges(edges, false, 20 * kMs, 1000 * kMs);
    ASSERT_EQ(changes.size(), 1u);
    EXPECT_TRUE(changes[0].level);  // 11 edges starting high: ends high
    EXPECT_EQ(changes[0].settledNs, 120 * kMs);
}

TEST(Debounce, ZeroPeriodPassesEveryLevelChange) {
    const std::vector<LevelSample> edges{
        {1 * kMs, true}, {2 * kMs, false}, {3 * kMs, false}, {4 * kMs, true}};
    const auto changes = debounceEdges(edges, false, 0, 10 * kMs);
    ASSERT_EQ(changes.size(), 3u);  // the repeated low is no change
    EXPECT_EQ(changes[0].settledNs, 1 * kMs);
    EXPECT_EQ(changes[2].settledNs, 4 * kMs);
}

TEST(Debounce, IncrementalDeadlineIsThePollTimeout) {
    Debouncer d(20 * kMs, false);
    EXPECT_FALSE(d.deadlineNs());
    d.edge({100 * kMs, true});
    d.edge({101 * kMs, false});
    d.edge({102 * kMs, true});
    ASSERT_TRUE(d.deadlineNs());
    EXPECT_EQ(*d.deadlineNs(), 122 * kMs);
    EXPECT_FALSE(d.settle(121 * kMs));
    const auto change = d.settle(122 * kMs);
    ASSERT_TRUE(change);
    EXPECT_TRUE(change->level);
    EXPECT_TRUE(d.stableLevel());
    EXPECT_FALSE(d.deadlineNs());
}

TEST(Debounce, OutOfOrderTimestampsDoNotShortenTheBurst) {
    Debouncer d(20 * kMs, false);
    d.edge({100 * kMs, true});
    d.edge({90 * kMs, true});  // taken as 100 ms
    EXPECT_FALSE(d.settle(115 * kMs));
    EXPECT_TRUE(d.settle(120 * kMs));
}

TEST(Debounce, ResetTakesTheReadLevel) {
    Debouncer d(20 * kMs, false);
    d.edge({100 * kMs, true});
    d.reset(true);
    EXPECT_FALSE(d.settle(200 * kMs));
    EXPECT_TRUE(d.stableLevel());
}
