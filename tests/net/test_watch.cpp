#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "marq/net/state_store.h"
#include "net_test_util.h"

namespace marq::net {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;
using ::testing::SizeIs;

class WatchTest : public ::testing::Test {
protected:
    void SetUp() override {
        ASSERT_TRUE(store.apply({OpKind::AddElement, "/", false, {}, test::kDungeonXml, {}}).ok());
    }
    Result move(const std::string& player, const std::string& x, std::string_view group) {
        return store.apply(
            {OpKind::UpdateAttribute, "//Player[@name='" + player + "']/@x", false, {}, x, {}},
            group);
    }
    StateStore store;
};

TEST_F(WatchTest, FiresOncePerChangeInItsGroup) {
    WatchId ann = 0;
    ASSERT_TRUE(store.addWatch("room1", "//Player[@name='ann']", ann).ok());
    EXPECT_THAT(store.takeNotifications(), IsEmpty());

    ASSERT_TRUE(move("ann", "2", "room1").ok());
    const std::vector<Notification> first = store.takeNotifications();
    ASSERT_THAT(first, SizeIs(1));
    EXPECT_EQ(first[0].watch, ann);
    EXPECT_EQ(first[0].group, "room1");
    EXPECT_THAT(first[0].values,
                ElementsAre("<Player name=\"ann\" x=\"2\" y=\"0\"><Inventory/></Player>"));

    ASSERT_TRUE(move("ann", "3", "room1").ok());
    ASSERT_TRUE(move("ann", "4", "room1").ok());
    EXPECT_THAT(store.takeNotifications(), SizeIs(2));  // one per change

    // A change elsewhere in the document: the watch is evaluated, does not fire.
    ASSERT_TRUE(move("bob", "9", "room1").ok());
    EXPECT_THAT(store.takeNotifications(), IsEmpty());
    // Writing the same value again changes nothing.
    ASSERT_TRUE(move("ann", "4", "room1").ok());
    EXPECT_THAT(store.takeNotifications(), IsEmpty());
}

TEST_F(WatchTest, OnlyInsideItsGroup) {
    WatchId inRoom1 = 0;
    WatchId inRoom2 = 0;
    ASSERT_TRUE(store.addWatch("room1", "//Enemy[@name='Dragon']/@state", inRoom1).ok());
    ASSERT_TRUE(store.addWatch("room2", "//Enemy[@name='Dragon']/@state", inRoom2).ok());

    ASSERT_TRUE(
        store
            .apply(
                {OpKind::UpdateAttribute, "//Enemy[@name='Dragon']/@state", false, {}, "dead", {}},
                "room2")
            .ok());
    const std::vector<Notification> fired = store.takeNotifications();
    ASSERT_THAT(fired, SizeIs(1));
    EXPECT_EQ(fired[0].watch, inRoom2);
    EXPECT_THAT(fired[0].values, ElementsAre("dead"));

    // room1 learns about it with the next change made in room1, once.
    ASSERT_TRUE(move("ann", "7", "room1").ok());
    const std::vector<Notification> later = store.takeNotifications();
    ASSERT_THAT(later, SizeIs(1));
    EXPECT_EQ(later[0].watch, inRoom1);
    ASSERT_TRUE(move("ann", "8", "room1").ok());
    EXPECT_THAT(store.takeNotifications(), IsEmpty());
}

TEST_F(WatchTest, FailedOrReadOnlyOperationsFireNothing) {
    WatchId id = 0;
    ASSERT_TRUE(store.addWatch("g", "//Key", id).ok());
    EXPECT_EQ(
        store.apply({OpKind::UpdateAttribute, "//Key/@holder", false, {}, "bob", {"ann"}}, "g")
            .status,
        Status::ConditionFailed);
    EXPECT_TRUE(store.apply({OpKind::GetElement, "//Key", false, {}, {}, {}}, "g").ok());
    EXPECT_THAT(store.takeNotifications(), IsEmpty());
}

TEST_F(WatchTest, BatchFiresOnceAndRemovalReportsEmpty) {
    WatchId id = 0;
    ASSERT_TRUE(store.addWatch("g", "//Enemy[@name='Goblin']", id).ok());
    const std::vector<Operation> ops = {
        {OpKind::UpdateAttribute, "//Enemy[@name='Goblin']/@hp", false, {}, "0", {}},
        {OpKind::RemoveElement, "//Enemy[@name='Goblin']", false, {}, {}, {}},
    };
    ASSERT_TRUE(store.applyBatch(ops, "g").ok());
    const std::vector<Notification> fired = store.takeNotifications();
    ASSERT_THAT(fired, SizeIs(1));
    EXPECT_THAT(fired[0].values, IsEmpty());
}

TEST_F(WatchTest, RemovedWatchIsSilentAndBadXPathRejected) {
    WatchId id = 0;
    ASSERT_TRUE(store.addWatch("g", "//Key", id).ok());
    EXPECT_TRUE(store.removeWatch(id));
    EXPECT_FALSE(store.removeWatch(id));
    ASSERT_TRUE(
        store.apply({OpKind::UpdateAttribute, "//Key/@holder", false, {}, "x", {}}, "g").ok());
    EXPECT_THAT(store.takeNotifications(), IsEmpty());
    EXPECT_EQ(store.addWatch("g", "//Key[", id).status, Status::InvalidXPath);
}

}  // namespace
}  // namespace marq::net
