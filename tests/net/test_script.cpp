#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "marq/net/state_store.h"
#include "net_test_util.h"

namespace marq::net {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Thesis figure 5.4, verbatim apart from the quotes.
constexpr const char* kCheckGameWon = R"(
<ActionAnd name="checkGameWon">
   <ActionEqual value="3">
      <ActionExecute operation="getAttribute"
              xpath="/Game[@name='Dungeon']/Level/@id"/>
   </ActionEqual>
   <ActionEqual value="dead">
      <ActionExecute operation="getAttribute"
              xpath="/Game[@name='Dungeon']/Enemy[@name='Dragon']/@state"/>
   </ActionEqual>
</ActionAnd>)";

// Lock-then-act: take the key if free, then put it into the inventory.
constexpr const char* kTakeKey = R"(
<ActionAnd name="annTakesKey">
  <ActionExecute operation="updateAttribute" xpath="//Key[@id='gate']/@holder" value="ann">
    <Expect value="none"/>
  </ActionExecute>
  <ActionExecute operation="addElement" xpath="//Player[@name='ann']/Inventory">
    <Item kind="key"/>
  </ActionExecute>
</ActionAnd>)";

class ScriptTest : public ::testing::Test {
protected:
    void SetUp() override {
        ASSERT_TRUE(store.apply({OpKind::AddElement, "/", false, {}, test::kDungeonXml, {}}).ok());
    }
    Result update(const std::string& xpath, const std::string& value) {
        return store.apply({OpKind::UpdateAttribute, xpath, false, {}, value, {}});
    }
    StateStore store;
};

TEST_F(ScriptTest, CheckGameWonFromTheThesis) {
    ASSERT_TRUE(store.registerScript(kCheckGameWon).ok());
    const Result notYet = store.invokeScript("checkGameWon");
    EXPECT_EQ(notYet.status, Status::ConditionFailed);
    EXPECT_THAT(notYet.message, HasSubstr("checkGameWon evaluated to false"));

    ASSERT_TRUE(update("//Level/@id", "3").ok());
    EXPECT_EQ(store.invokeScript("checkGameWon").status, Status::ConditionFailed);
    ASSERT_TRUE(update("//Enemy[@name='Dragon']/@state", "dead").ok());
    const Result won = store.invokeScript("checkGameWon");
    EXPECT_TRUE(won.ok()) << won.message;
    EXPECT_THAT(won.values, ElementsAre("true"));
}

TEST_F(ScriptTest, OrAndExistsAndOnlyFirst) {
    ASSERT_TRUE(store
                    .registerScript(R"(<ActionOr name="anyoneHasTorch">
          <ActionExecute operation="getElementExists" xpath="//Player[@name='ann']//Item[@kind='torch']"/>
          <ActionEqual value="torch">
            <ActionExecute operation="getAttribute" xpath="//Item/@kind" only-first-xpathitem="true"/>
          </ActionEqual>
        </ActionOr>)")
                    .ok());
    EXPECT_TRUE(store.invokeScript("anyoneHasTorch").ok());
    ASSERT_TRUE(store.apply({OpKind::RemoveElement, "//Item", false, {}, {}, {}}).ok());
    EXPECT_EQ(store.invokeScript("anyoneHasTorch").status, Status::ConditionFailed);
}

TEST_F(ScriptTest, LockThenActShortCircuits) {
    ASSERT_TRUE(store.registerScript(kTakeKey).ok());
    const Result first = store.invokeScript("annTakesKey");
    ASSERT_TRUE(first.ok()) << first.message;
    EXPECT_EQ(first.affected, 2U);
    // The key is taken now: the lock fails, so the item is not added again.
    EXPECT_EQ(store.invokeScript("annTakesKey").status, Status::ConditionFailed);
    EXPECT_THAT(store.document().getAttribute("//Player[@name='ann']//Item/@kind").values,
                ElementsAre("key"));
}

TEST_F(ScriptTest, HardErrorRollsBackTheScript) {
    const std::string before = store.document().toXml();
    ASSERT_TRUE(store
                    .registerScript(R"(<ActionAnd name="broken">
          <ActionExecute operation="updateAttribute" xpath="//Level/@id" value="9"/>
          <ActionExecute operation="updateAttribute" xpath="//Level" value="9"/>
        </ActionAnd>)")
                    .ok());
    const Result r = store.invokeScript("broken");
    EXPECT_EQ(r.status, Status::ScriptError);
    EXPECT_THAT(r.message, HasSubstr("not an attribute"));
    EXPECT_EQ(store.document().toXml(), before);
}

TEST_F(ScriptTest, FalseScriptKeepsNoChanges) {
    const std::string before = store.document().toXml();
    ASSERT_TRUE(store
                    .registerScript(R"(<ActionAnd name="spawnIfWon">
          <ActionExecute operation="addElement" xpath="/Game" value="&lt;Chest/&gt;"/>
          <ActionEqual value="dead">
            <ActionExecute operation="getAttribute" xpath="//Enemy[@name='Dragon']/@state"/>
          </ActionEqual>
        </ActionAnd>)")
                    .ok());
    EXPECT_EQ(store.invokeScript("spawnIfWon").status, Status::ConditionFailed);
    EXPECT_EQ(store.document().toXml(), before);
    ASSERT_TRUE(update("//Enemy[@name='Dragon']/@state", "dead").ok());
    ASSERT_TRUE(store.invokeScript("spawnIfWon").ok());
    EXPECT_THAT(store.document().getElementExists("/Game/Chest").values, ElementsAre("true"));
}

TEST_F(ScriptTest, UnknownScriptIsAClearError) {
    const Result r = store.invokeScript("noSuchScript");
    EXPECT_EQ(r.status, Status::UnknownScript);
    EXPECT_THAT(r.message, HasSubstr("noSuchScript"));
}

TEST_F(ScriptTest, DialectErrorsAtRegistration) {
    EXPECT_EQ(store.registerScript("<ActionAnd name='x'><ActionExecute").status,
              Status::InvalidXml);
    const Result noName = store.registerScript("<ActionAnd><ActionOr/></ActionAnd>");
    EXPECT_EQ(noName.status, Status::InvalidArgument);
    EXPECT_THAT(noName.message, HasSubstr("'name'"));
    const Result unknown = store.registerScript("<ActionAnd name='x'><ActionXor/></ActionAnd>");
    EXPECT_THAT(unknown.message, HasSubstr("byte 21: <ActionXor>: unknown action"));
    const Result badOp = store.registerScript(
        "<ActionAnd name='x'><ActionExecute operation='dropTable' xpath='/'/></ActionAnd>");
    EXPECT_THAT(badOp.message, HasSubstr("unknown operation 'dropTable'"));
    const Result badXPath = store.registerScript(
        "<ActionAnd name='x'><ActionExecute operation='getElement' xpath='/a['/></ActionAnd>");
    EXPECT_EQ(badXPath.status, Status::InvalidXPath);
    const Result twoChildren = store.registerScript(
        "<ActionEqual name='x' value='1'><ActionExecute operation='getElement' xpath='/a'/>"
        "<ActionExecute operation='getElement' xpath='/a'/></ActionEqual>");
    EXPECT_THAT(twoChildren.message, HasSubstr("exactly one child"));
    EXPECT_EQ(store.invokeScript("x").status, Status::UnknownScript);
}

TEST_F(ScriptTest, ScriptInBatchAbortsTheBatchWhenFalse) {
    ASSERT_TRUE(store.registerScript(kCheckGameWon).ok());
    const std::string before = store.document().toXml();
    const std::vector<Operation> ops = {
        {OpKind::UpdateAttribute, "//Level/@id", false, {}, "3", {}},
        {OpKind::InvokeScript, {}, false, "checkGameWon", {}, {}},  // dragon alive: false
    };
    const BatchResult r = store.applyBatch(ops);
    EXPECT_EQ(r.status, Status::ConditionFailed);
    EXPECT_EQ(r.failedIndex, 1U);
    EXPECT_EQ(store.document().toXml(), before);
}

}  // namespace
}  // namespace marq::net
