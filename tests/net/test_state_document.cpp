#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "marq/net/state_document.h"
#include "net_test_util.h"

namespace marq::net {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

class StateDocumentTest : public ::testing::Test {
protected:
    void SetUp() override { ASSERT_TRUE(doc.load(test::kDungeonXml).ok()); }
    StateDocument doc;
};

TEST_F(StateDocumentTest, GetAttributeFollowsTheThesisExample) {
    const Result r = doc.getAttribute("/Game[@name='Dungeon']/Enemy[@name='Dragon']/@state");
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_THAT(r.values, ElementsAre("alive"));
    EXPECT_EQ(r.affected, 0U);
}

TEST_F(StateDocumentTest, AllMatchesOrOnlyTheFirst) {
    EXPECT_THAT(doc.getAttribute("/Game/Player/@name").values, ElementsAre("ann", "bob"));
    EXPECT_THAT(doc.getAttribute("/Game/Player/@name", true).values, ElementsAre("ann"));
    ASSERT_TRUE(doc.updateAttribute("/Game/Enemy/@state", "asleep", {}, true).ok());
    EXPECT_THAT(doc.getAttribute("/Game/Enemy/@state").values, ElementsAre("asleep", "alive"));
    const Result all = doc.updateAttribute("/Game/Enemy/@state", "dead");
    EXPECT_EQ(all.affected, 2U);
    EXPECT_THAT(doc.getAttribute("/Game/Enemy/@state").values, ElementsAre("dead", "dead"));
}

TEST_F(StateDocumentTest, GetElementReturnsTheSubtree) {
    const Result r = doc.getElement("//Player[@name='bob']/Inventory");
    ASSERT_TRUE(r.ok());
    EXPECT_THAT(r.values, ElementsAre("<Inventory><Item kind=\"torch\"/></Inventory>"));
}

TEST_F(StateDocumentTest, GetElementExistsIsNeverNoMatch) {
    EXPECT_THAT(doc.getElementExists("//Key[@id='gate']").values, ElementsAre("true"));
    const Result missing = doc.getElementExists("//Key[@id='vault']");
    EXPECT_TRUE(missing.ok());
    EXPECT_THAT(missing.values, ElementsAre("false"));
}

TEST_F(StateDocumentTest, AddElementUnderEveryTarget) {
    const Result r = doc.addElement("/Game/Player/Inventory", "<Item kind=\"map\"/>");
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.affected, 2U);
    EXPECT_THAT(doc.getAttribute("//Player[@name='ann']/Inventory/Item/@kind").values,
                ElementsAre("map"));
    EXPECT_THAT(doc.getAttribute("//Player[@name='bob']/Inventory/Item/@kind").values,
                ElementsAre("torch", "map"));
}

TEST_F(StateDocumentTest, AddElementsTakesSeveralAddElementOne) {
    ASSERT_TRUE(doc.addElements("/Game", "<Player name=\"cy\"/><Player name=\"di\"/>").ok());
    EXPECT_EQ(doc.getAttribute("/Game/Player/@name").values.size(), 4U);
    const Result r = doc.addElement("/Game", "<A/><B/>");
    EXPECT_EQ(r.status, Status::InvalidXml);
    EXPECT_THAT(r.message, HasSubstr("addElements"));
}

TEST_F(StateDocumentTest, MalformedFragmentNamesOffsetAndProblem) {
    const std::string before = doc.toXml();
    const Result r = doc.addElement("/Game", "<Item kind=\"x\"><Sub></Item>");
    EXPECT_EQ(r.status, Status::InvalidXml);
    EXPECT_THAT(r.message, HasSubstr("byte 22"));
    EXPECT_THAT(r.message, HasSubstr("mismatch"));
    EXPECT_EQ(doc.toXml(), before);
    EXPECT_EQ(doc.addElement("/Game", "just text").status, Status::InvalidXml);
    EXPECT_EQ(doc.addElement("/Game", "").status, Status::InvalidXml);
}

TEST_F(StateDocumentTest, InvalidXPathNamesOffsetAndProblem) {
    const Result r = doc.getAttribute("/Game/Enemy[@name='Dragon'/@state");
    EXPECT_EQ(r.status, Status::InvalidXPath);
    EXPECT_THAT(r.message, HasSubstr("offset"));
    EXPECT_THAT(r.message, HasSubstr("/Game/Enemy[@name='Dragon'/@state"));
    const Result number = doc.getElement("count(/Game/Player)");
    EXPECT_EQ(number.status, Status::InvalidXPath);
    EXPECT_THAT(number.message, HasSubstr("node set"));
}

TEST_F(StateDocumentTest, NoMatchIsReported) {
    const Result r = doc.updateAttribute("/Game/Enemy[@name='Troll']/@state", "dead");
    EXPECT_EQ(r.status, Status::NoMatch);
    EXPECT_THAT(r.message, HasSubstr("Troll"));
}

TEST_F(StateDocumentTest, ConditionalUpdateIsTheLock) {
    const std::string holder = "//Key[@id='gate']/@holder";
    const Result ann = doc.updateAttribute(holder, "ann", {"none"});
    ASSERT_TRUE(ann.ok()) << ann.message;
    const Result bob = doc.updateAttribute(holder, "bob", {"none"});
    EXPECT_EQ(bob.status, Status::ConditionFailed);
    EXPECT_THAT(bob.message, HasSubstr("\"ann\""));
    EXPECT_THAT(doc.getAttribute(holder).values, ElementsAre("ann"));
    // Release: only the holder (or an admin value) may unlock.
    EXPECT_TRUE(doc.updateAttribute(holder, "none", {"ann", "admin"}).ok());
}

TEST_F(StateDocumentTest, ConditionalUpdateOnManyIsAllOrNothing) {
    ASSERT_TRUE(doc.updateAttribute("//Enemy[@name='Goblin']/@state", "dead").ok());
    const Result r = doc.updateAttribute("//Enemy/@state", "asleep", {"alive"});
    EXPECT_EQ(r.status, Status::ConditionFailed);
    EXPECT_THAT(doc.getAttribute("//Enemy/@state").values, ElementsAre("alive", "dead"));
}

TEST_F(StateDocumentTest, AttributesAddRemove) {
    ASSERT_TRUE(doc.addAttribute("//Player", "team", "red").ok());
    EXPECT_THAT(doc.getAttribute("//Player/@team").values, ElementsAre("red", "red"));
    EXPECT_EQ(doc.addAttribute("//Player[@name='ann']", "team", "blue").status,
              Status::AttributeExists);
    EXPECT_EQ(doc.addAttribute("//Player", "bad name", "x").status, Status::InvalidArgument);
    EXPECT_EQ(doc.addAttribute("//Player", "ok", std::string("a\0b", 3)).status,
              Status::InvalidArgument);
    ASSERT_TRUE(doc.removeAttribute("//Player/@team", true).ok());
    EXPECT_THAT(doc.getAttribute("//Player/@team").values, ElementsAre("red"));
    EXPECT_EQ(doc.removeAttribute("//Player/@team").affected, 1U);
    EXPECT_EQ(doc.getAttribute("//Player/@team").status, Status::NoMatch);
}

TEST_F(StateDocumentTest, WrongNodeTypes) {
    EXPECT_EQ(doc.getAttribute("//Player").status, Status::WrongNodeType);
    EXPECT_EQ(doc.updateAttribute("//Player", "x").status, Status::WrongNodeType);
    EXPECT_EQ(doc.removeElement("//Player/@name").status, Status::WrongNodeType);
    EXPECT_EQ(doc.addElement("//Player/@name", "<X/>").status, Status::WrongNodeType);
    EXPECT_EQ(doc.removeElement("/").status, Status::WrongNodeType);
}

TEST_F(StateDocumentTest, RemoveNestedMatchesSafely) {
    ASSERT_TRUE(
        doc.addElement("//Player[@name='ann']/Inventory", "<Bag><Bag><Bag/></Bag></Bag>").ok());
    const Result r = doc.removeElement("//Bag");
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.affected, 3U);
    EXPECT_THAT(doc.getElement("//Player[@name='ann']/Inventory").values,
                ElementsAre("<Inventory/>"));
}

TEST_F(StateDocumentTest, EmptyDocumentTakesOneRoot) {
    StateDocument empty;
    EXPECT_EQ(empty.toXml(), "");
    ASSERT_TRUE(empty.addElement("/", "<World/>").ok());
    EXPECT_EQ(empty.addElement("/", "<Other/>").status, Status::InvalidArgument);
    EXPECT_EQ(empty.toXml(), "<World/>");
}

TEST_F(StateDocumentTest, XmlRoundTripKeepsEscapes) {
    ASSERT_TRUE(doc.updateAttribute("//Player[@name='ann']/@x", "a<b & \"c\"\nd\te").ok());
    StateDocument copy;
    ASSERT_TRUE(copy.load(doc.toXml()).ok());
    EXPECT_EQ(copy.toXml(), doc.toXml());
    EXPECT_THAT(copy.getAttribute("//Player[@name='ann']/@x").values,
                ElementsAre("a<b & \"c\"\nd\te"));
}

TEST_F(StateDocumentTest, CopyIsDeep) {
    StateDocument copy = doc;
    ASSERT_TRUE(copy.removeElement("//Player").ok());
    EXPECT_EQ(doc.getAttribute("//Player/@name").values.size(), 2U);
}

TEST_F(StateDocumentTest, LoadRejectsBadXmlAndKeepsState) {
    const std::string before = doc.toXml();
    const Result r = doc.load("<Game><Level></Game>");
    EXPECT_EQ(r.status, Status::InvalidXml);
    EXPECT_THAT(r.message, HasSubstr("byte"));
    EXPECT_EQ(doc.toXml(), before);
}

}  // namespace
}  // namespace marq::net
