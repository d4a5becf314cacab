// One example chart per command and guard (services/game/hotspots/
// vocabulary/, the examples of docs/hotspots.md), each played on the game
// server against a local shared state: what the device would be told, and
// what the state holds afterwards.

#include <gtest/gtest.h>

#include "game_fixture.h"

namespace marq::game {
namespace {

using net::OpKind;
using testing::change;
using testing::OneHotspot;
using testing::operation;
using testing::values;
using Strings = std::vector<std::string>;

std::string chart(const std::string& word) { return "vocabulary/" + word + ".scxml"; }

const std::string kInstance = instanceXPath("red", "belt");

// ---- commands (Table 6.1) ---------------------------------------------------

TEST(VocabularyCommand, ClientShowDialog) {
    OneHotspot h(chart("CLIENT_ShowDialog"));
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_ShowDialog {"audio":"intro.ogg","dialog":"Intro"})"});
    h.post("CLIENT_Action", {{"action", "cancel"}});
    EXPECT_EQ(h.configuration(), Strings{"intro"});
    h.post("CLIENT_Action.ok");
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyCommand, ClientStartAudioThroughTheDeviceProcessor) {
    OneHotspot h(chart("CLIENT_StartAudio"));
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_StartAudio {"audio":"right.ogg"})"});
    h.post("CLIENT_AudioFinished", {{"audio", "right.ogg"}});
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyCommand, ClientStartModule) {
    OneHotspot h(chart("CLIENT_StartModule"));
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_StartModule {"module":"loom"})"});
}

TEST(VocabularyCommand, ClientStopModule) {
    OneHotspot h(chart("CLIENT_StopModule"));
    h.post("CLIENT_Action", {{"action", "woven"}});
    EXPECT_EQ(h.commands(), (Strings{R"(CLIENT_StartModule {"module":"loom"})",
                                     R"(CLIENT_StopModule {"module":"loom"})"}));
}

TEST(VocabularyCommand, ClientModuleCommand) {
    OneHotspot h(chart("CLIENT_ModuleCommand"));
    EXPECT_EQ(
        h.commands(),
        (Strings{
            R"(CLIENT_StartModule {"module":"loom"})",
            R"(CLIENT_ModuleCommand {"command":"pattern","params":{"colour":"red","rows":4}})"}));
}

TEST(VocabularyCommand, ClientStartTimer) {
    OneHotspot h(chart("CLIENT_StartTimer"));
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_StartTimer {"duration":30,"timer":"hurry"})"});
}

TEST(VocabularyCommand, ClientActivatePhotoMode) {
    OneHotspot h(chart("CLIENT_ActivatePhotoMode"));
    EXPECT_EQ(h.commands(), Strings{"CLIENT_ActivatePhotoMode {}"});
}

TEST(VocabularyCommand, ClientDeactivatePhotoMode) {
    OneHotspot h(chart("CLIENT_DeactivatePhotoMode"));
    h.post("CLIENT_Action.photo");
    EXPECT_EQ(h.commands(),
              (Strings{"CLIENT_ActivatePhotoMode {}", "CLIENT_DeactivatePhotoMode {}"}));
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyCommand, ClientShowActionAR) {
    OneHotspot h(chart("CLIENT_ShowActionAR"));
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_ShowActionAR {"action":"IronAR"})"});
}

TEST(VocabularyCommand, ClientActivateTools) {
    OneHotspot h(chart("CLIENT_ActivateTools"));
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_ActivateTools {"tools":["lens","key"]})"});
}

TEST(VocabularyCommand, ClientDeactivateTools) {
    OneHotspot h(chart("CLIENT_DeactivateTools"));
    h.post("CLIENT_Action.done");
    EXPECT_EQ(h.commands(), (Strings{R"(CLIENT_ActivateTools {"tools":["lens","key"]})",
                                     R"(CLIENT_DeactivateTools {"tools":["lens","key"]})"}));
}

TEST(VocabularyCommand, ClientLeaveContext) {
    OneHotspot h(chart("CLIENT_LeaveContext"));
    EXPECT_TRUE(h.commands().empty());
    h.post("CLIENT_Action.cancel");
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_LeaveContext {"context":"belt"})"});
}

TEST(VocabularyCommand, DbInventoryStore) {
    OneHotspot h(chart("DB_InventoryStore"));
    EXPECT_TRUE(values(h.state, inventoryXPath("red") + "/Item/@id").empty());
    h.post("CLIENT_Action.take");
    EXPECT_EQ(values(h.state, inventoryXPath("red") + "/Item/@id"), Strings{"iron"});
}

TEST(VocabularyCommand, DbCloseContext) {
    OneHotspot h(chart("DB_CloseContext"));
    EXPECT_EQ(values(h.state, kInstance + "/@state"), Strings{"open"});
    h.post("CLIENT_Action.solved");
    EXPECT_EQ(values(h.state, kInstance + "/@state"), Strings{"closed"});
}

TEST(VocabularyCommand, DbValueSet) {
    OneHotspot h(chart("DB_ValueSet"));
    h.post("CLIENT_Action.pull");
    EXPECT_EQ(values(h.state, valueXPath("bridge") + "/@value"), Strings{"down"});
}

// ---- guards (Table 6.2) -----------------------------------------------------

TEST(VocabularyGuard, ClientAction) {
    OneHotspot h(chart("CLIENT_Action"));
    h.post("CLIENT_Action", {{"action", "a"}});
    EXPECT_EQ(h.configuration(), Strings{"wrong"});
    h.post("CLIENT_Action.again");
    EXPECT_EQ(h.configuration(), Strings{"question"});
    h.post("CLIENT_Action", {{"action", "b"}});
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyGuard, ClientAudioFinished) {
    OneHotspot h(chart("CLIENT_AudioFinished"));
    h.post("CLIENT_AudioFinished", {{"audio", "other.ogg"}});
    EXPECT_EQ(h.configuration(), Strings{"story"});
    h.post("CLIENT_AudioFinished.story.ogg");
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyGuard, ClientTimerFinished) {
    OneHotspot h(chart("CLIENT_TimerFinished"));
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_StartTimer {"duration":60,"timer":"riddle"})"});
    h.post("CLIENT_TimerFinished", {{"timer", "other"}});
    EXPECT_EQ(h.configuration(), Strings{"riddle"});
    h.post("CLIENT_TimerFinished", {{"timer", "riddle"}});
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyGuard, DbInventoryFull) {
    OneHotspot h(chart("DB_InventoryFull"), 1);
    change(h.state, operation(OpKind::AddElement, inventoryXPath("red"), "<Item id=\"lens\"/>"));
    h.post("CLIENT_Action.take");
    EXPECT_EQ(h.configuration(), Strings{"full"});
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_ShowDialog {"dialog":"InventoryFull"})"});
    change(h.state, operation(OpKind::RemoveElement, inventoryXPath("red") + "/Item"));
    h.post("CLIENT_Action.back");
    h.post("CLIENT_Action.take");
    EXPECT_TRUE(h.finished());
    EXPECT_EQ(values(h.state, inventoryXPath("red") + "/Item/@id"), Strings{"iron"});
}

TEST(VocabularyGuard, DbInventoryNotFull) {
    OneHotspot h(chart("DB_InventoryNotFull"), 1);
    change(h.state, operation(OpKind::AddElement, inventoryXPath("red"), "<Item id=\"lens\"/>"));
    h.post("CLIENT_Action.take");
    EXPECT_EQ(h.configuration(), Strings{"offer"});
    change(h.state, operation(OpKind::RemoveElement, inventoryXPath("red") + "/Item"));
    h.post("CLIENT_Action.take");
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyGuard, DbInventoryIs) {
    OneHotspot h(chart("DB_InventoryIs"));
    h.post("CLIENT_Action.open");
    EXPECT_EQ(h.configuration(), Strings{"chest"});
    EXPECT_EQ(h.commands(), Strings{R"(CLIENT_ShowDialog {"dialog":"Locked"})"});
    change(h.state, operation(OpKind::AddElement, inventoryXPath("red"), "<Item id=\"key\"/>"));
    h.post("CLIENT_Action.open");
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyGuard, DbMarkerVisible) {
    OneHotspot h(chart("DB_MarkerVisible"));
    h.post("CLIENT_Action.look");
    EXPECT_EQ(h.configuration(), Strings{"look"});
    change(h.state, operation(OpKind::AddElement, playTeamXPath("red") + "/Markers",
                              "<Marker id=\"12\" visible=\"true\"/>"));
    h.post("CLIENT_Action.look");
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyGuard, DbMarkerNotVisible) {
    OneHotspot h(chart("DB_MarkerNotVisible"));
    change(h.state, operation(OpKind::AddElement, playTeamXPath("red") + "/Markers",
                              "<Marker id=\"12\" visible=\"true\"/>"));
    h.post("CLIENT_Action.look");
    EXPECT_EQ(h.configuration(), Strings{"watch"});
    change(h.state,
           operation(OpKind::UpdateAttribute, markerXPath("red", "12") + "/@visible", "false"));
    h.post("CLIENT_Action.look");
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyGuard, DbValueIs) {
    OneHotspot h(chart("DB_ValueIs"));
    h.post("CLIENT_Action.cross");
    EXPECT_EQ(h.configuration(), Strings{"bridge"});
    change(h.state, operation(OpKind::AddElement, "/Game/Values",
                              "<Value name=\"bridge\" value=\"down\"/>"));
    h.post("CLIENT_Action.cross");
    EXPECT_TRUE(h.finished());
}

TEST(VocabularyGuard, DbPlayerRegistered) {
    OneHotspot h(chart("DB_PlayerRegistered"));
    h.post("CLIENT_Action.hello");
    EXPECT_EQ(h.configuration(), Strings{"free"});
    change(h.state, operation(OpKind::UpdateAttribute, kInstance + "/@player", "red-1"));
    h.post("CLIENT_Action.hello");
    EXPECT_EQ(h.configuration(), Strings{"welcome"});
    EXPECT_EQ(h.commands(),
              Strings{R"(CLIENT_ShowDialog {"audio":"welcome.ogg","dialog":"Welcome"})"});
}

TEST(VocabularyExamples, OneChartPerWordAndEachLoads) {
    for (const chart::Word& w : chart::vocabulary()) {
        SCOPED_TRACE(w.name);
        EXPECT_NO_THROW(chart::loadChart(std::string(MARQ_HOTSPOT_DIR) + "/" + chart(w.name)));
    }
}

}  // namespace
}  // namespace marq::game
