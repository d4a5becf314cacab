#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>

#include "marq/net/batch.h"
#include "net_test_util.h"

namespace marq::net {
namespace {

using ::testing::ElementsAre;

Operation update(std::string xpath, std::string value, std::vector<std::string> expected = {}) {
    return {OpKind::UpdateAttribute, std::move(xpath),   false, {},
            std::move(value),        std::move(expected)};
}

class BatchTest : public ::testing::Test {
protected:
    void SetUp() override { ASSERT_TRUE(doc.load(test::kDungeonXml).ok()); }
    StateDocument doc;
};

TEST_F(BatchTest, AllSucceedInOrder) {
    const std::vector<Operation> ops = {
        update("//Key/@holder", "ann", {"none"}),
        {OpKind::AddElement,
         "//Player[@name='ann']/Inventory",
         false,
         {},
         "<Item kind=\"key\"/>",
         {}},
        {OpKind::GetAttribute, "//Player[@name='ann']/Inventory/Item/@kind", false, {}, {}, {}},
    };
    const BatchResult r = executeBatch(doc, ops);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.failedIndex, 3U);
    ASSERT_EQ(r.results.size(), 3U);
    EXPECT_THAT(r.results[2].values, ElementsAre("key"));  // sees the earlier change
}

TEST_F(BatchTest, FailureRollsBackEverything) {
    const std::string before = doc.toXml();
    const std::vector<Operation> ops = {
        update("//Key/@holder", "ann", {"none"}),
        {OpKind::RemoveElement, "//Enemy[@name='Goblin']", false, {}, {}, {}},
        update("//Enemy[@name='Dragon']/@state", "dead", {"asleep"}),  // fails: it is alive
        update("//Level/@id", "3"),
    };
    const BatchResult r = executeBatch(doc, ops);
    EXPECT_EQ(r.status, Status::ConditionFailed);
    EXPECT_EQ(r.failedIndex, 2U);
    EXPECT_EQ(r.results.size(), 3U);  // the fourth never ran
    EXPECT_EQ(doc.toXml(), before);
}

TEST_F(BatchTest, LockContentionSecondBatchChangesNothing) {
    const std::vector<Operation> take = {
        update("//Key/@holder", "ann", {"none"}),
        {OpKind::AddAttribute, "//Player[@name='ann']", false, "hasKey", "yes", {}}};
    ASSERT_TRUE(executeBatch(doc, take).ok());
    const std::vector<Operation> steal = {
        update("//Key/@holder", "bob", {"none"}),
        {OpKind::AddAttribute, "//Player[@name='bob']", false, "hasKey", "yes", {}}};
    EXPECT_EQ(executeBatch(doc, steal).status, Status::ConditionFailed);
    EXPECT_EQ(doc.getAttribute("//Player[@name='bob']/@hasKey").status, Status::NoMatch);
}

TEST_F(BatchTest, EmptyBatchIsOk) {
    const BatchResult r = executeBatch(doc, {});
    EXPECT_TRUE(r.ok());
    EXPECT_TRUE(r.results.empty());
}

// The measurement behind "copy, not undo log" in docs/state.md: the cost of
// the rollback copy for a game-sized and a large document.
TEST(BatchCost, CopyOfDocument) {
    for (const int players : {100, 2000}) {
        StateDocument big;
        ASSERT_TRUE(big.load("<Game/>").ok());
        std::string fragment;
        for (int i = 0; i < players; ++i) {
            fragment += "<Player name=\"p" + std::to_string(i) +
                        "\" x=\"1.5\" y=\"2.5\" hp=\"100\"><Inventory><Item kind=\"torch\"/>"
                        "<Item kind=\"map\"/></Inventory></Player>";
        }
        ASSERT_TRUE(big.addElements("/Game", fragment).ok());
        const auto start = std::chrono::steady_clock::now();
        constexpr int kRounds = 50;
        StateDocument copy;
        for (int i = 0; i < kRounds; ++i) copy = big;  // what a rollback-able batch pays
        const auto us = std::chrono::duration_cast<std::chrono::microseconds>(
                            std::chrono::steady_clock::now() - start)
                            .count();
        std::printf("copy of %d players (%zu bytes of XML): %.1f us\n", players, big.toXml().size(),
                    static_cast<double>(us) / kRounds);
    }
}

}  // namespace
}  // namespace marq::net
