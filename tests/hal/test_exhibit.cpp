// The exhibit controller's logic on a real, persisted state store: switches
// take exhibits out of the game and back, commands drive the mode outputs,
// and a restarted controller carries on from its last known state.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "exhibit_config.h"
#include "exhibit_controller.h"
#include "local_game_state.h"
#include "marq/base/error.h"

using namespace marq::exhibit;

namespace {

std::vector<ExhibitSpec> twoExhibits() {
    ExhibitSpec morse{
        "morse", "Morse station", "exhibit1_switch", "exhibit1_mode", {"free", "input"}};
    ExhibitSpec enigma{"enigma", "Enigma", "exhibit2_switch", "exhibit2_mode", {"free"}};
    return {morse, enigma};
}

std::filesystem::path freshDir(const std::string& name) {
    const auto dir = std::filesystem::path(::testing::TempDir()) / ("exhibit-" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

const OutputCommand* outputFor(const std::vector<OutputCommand>& outs, const std::string& id) {
    for (const auto& o : outs)
        if (o.exhibit == id) return &o;
    return nullptr;
}

}  // namespace

TEST(ExhibitController, SwitchesDecideWhoIsInTheGame) {
    LocalGameState state(freshDir("switches"));
    ExhibitController c(twoExhibits(), state);
    c.start({{"morse", true}, {"enigma", false}});
    EXPECT_TRUE(c.inGame("morse"));
    EXPECT_FALSE(c.inGame("enigma"));
    EXPECT_EQ(c.hotspotState("morse"), "free");
    EXPECT_EQ(c.hotspotState("enigma"), "closed");
    EXPECT_EQ(c.mode("morse"), "normal");

    auto outs = c.pendingOutputs();
    ASSERT_EQ(outs.size(), 2u);  // the first call hands out every output
    EXPECT_FALSE(outputFor(outs, "morse")->active);
    EXPECT_EQ(outputFor(outs, "enigma")->line, "exhibit2_mode");
    EXPECT_TRUE(c.pendingOutputs().empty());

    c.switchChanged("morse", false, "switch exhibit1_switch (7 edges in 2.1 ms)");
    EXPECT_FALSE(c.inGame("morse"));
    EXPECT_EQ(c.hotspotState("morse"), "closed");
    const std::string xml = state.xml();
    EXPECT_EQ(xml.find("<Exhibit id=\"morse\""), std::string::npos) << xml;
    EXPECT_NE(xml.find("stateBy=\"switch exhibit1_switch (7 edges in 2.1 ms)\""), std::string::npos)
        << xml;
    EXPECT_EQ(c.summary(), "morse off, enigma off");

    c.switchChanged("enigma", true, "switch exhibit2_switch");
    EXPECT_TRUE(c.inGame("enigma"));
    EXPECT_EQ(c.hotspotState("enigma"), "free");
    EXPECT_EQ(c.summary(), "morse off, enigma on (normal)");
}

TEST(ExhibitController, ModeCommandsDriveTheOutputs) {
    LocalGameState state(freshDir("modes"));
    ExhibitController c(twoExhibits(), state);
    c.start({{"morse", true}, {"enigma", false}});
    c.pendingOutputs();

    ASSERT_TRUE(c.command("morse", "input", "team red arrived").ok());
    auto outs = c.pendingOutputs();
    ASSERT_EQ(outs.size(), 1u);
    EXPECT_EQ(outs[0].line, "exhibit1_mode");
    EXPECT_TRUE(outs[0].active);
    EXPECT_EQ(outs[0].cause, "mode input (team red arrived)");

    ASSERT_TRUE(c.command("morse", "normal", "team red left").ok());
    outs = c.pendingOutputs();
    ASSERT_EQ(outs.size(), 1u);
    EXPECT_FALSE(outs[0].active);

    const auto off = c.command("enigma", "free", "game");
    EXPECT_EQ(off.status, marq::net::Status::NoMatch);
    EXPECT_NE(off.message.find("switched off"), std::string::npos);
    EXPECT_EQ(c.command("telegraph", "free", "game").status, marq::net::Status::InvalidArgument);

    // Switching an exhibit off in free mode drops its output.
    ASSERT_TRUE(c.command("morse", "free", "game").ok());
    EXPECT_TRUE(c.pendingOutputs().at(0).active);
    c.switchChanged("morse", false, "switch exhibit1_switch");
    outs = c.pendingOutputs();
    ASSERT_EQ(outs.size(), 1u);
    EXPECT_FALSE(outs[0].active);
    EXPECT_EQ(outs[0].cause, "exhibit off (switch exhibit1_switch)");
}

TEST(ExhibitController, TheDrivenLevelsAreKeptOnTheHotspots) {
    LocalGameState state(freshDir("recorded"));
    ExhibitController c(twoExhibits(), state);
    c.start({{"morse", true}, {"enigma", true}});
    c.recordOutputs(c.pendingOutputs());
    const auto output = [&](const std::string& id) {
        marq::net::Operation get;
        get.kind = marq::net::OpKind::GetAttribute;
        get.xpath = hotspotXPath(id) + "/@output";
        const auto r = state.query(get);
        return r.ok() && !r.values.empty() ? r.values.front() : "<none>";
    };
    EXPECT_EQ(output("morse"), "inactive");
    EXPECT_EQ(output("enigma"), "inactive");
    ASSERT_TRUE(c.command("enigma", "free", "game").ok());
    c.recordOutputs(c.pendingOutputs());
    EXPECT_EQ(output("enigma"), "active");
    EXPECT_EQ(output("morse"), "inactive");
    // Switched off, the hotspot stays and says the output dropped.
    c.switchChanged("enigma", false, "switch exhibit2_switch");
    c.recordOutputs(c.pendingOutputs());
    EXPECT_EQ(output("enigma"), "inactive");
    EXPECT_NE(state.xml().find("<Hotspot id=\"enigma\" state=\"closed\""), std::string::npos);
}

TEST(ExhibitController, RestartsFromTheLastKnownState) {
    const auto dir = freshDir("restart");
    {
        LocalGameState state(dir);
        ExhibitController c(twoExhibits(), state);
        c.start({{"morse", true}, {"enigma", true}});
        ASSERT_TRUE(c.command("morse", "free", "game").ok());
        ASSERT_TRUE(c.command("enigma", "free", "game").ok());
    }
    // Offline restart: the morse switch was turned off while it was down.
    LocalGameState state(dir);
    EXPECT_GT(state.recovery().replayed, 0u);
    ExhibitController c(twoExhibits(), state);
    c.start({{"morse", false}, {"enigma", true}});
    EXPECT_FALSE(c.inGame("morse"));
    EXPECT_NE(state.xml().find("changed while marq-exhibitd was not running"), std::string::npos);
    EXPECT_EQ(c.mode("enigma"), "free");  // the commanded mode survived
    const auto outs = c.pendingOutputs();
    ASSERT_EQ(outs.size(), 2u);
    EXPECT_FALSE(outputFor(outs, "morse")->active);
    EXPECT_TRUE(outputFor(outs, "enigma")->active);
}

TEST(ExhibitController, RejectsBadExhibitIds) {
    LocalGameState state({});
    EXPECT_THROW(ExhibitController({{"a'b", "", "s", "m", {"free"}}}, state), marq::Error);
    EXPECT_THROW(
        ExhibitController({{"a", "", "s", "m", {"free"}}, {"a", "", "t", "n", {"free"}}}, state),
        marq::Error);
}

TEST(ExhibitConfig, LoadsAndChecksLinesAgainstTheBoard) {
    const auto dir = freshDir("config");
    const auto board =
        std::filesystem::path(MARQ_TEST_DATA_DIR) / "../../bsp/boards/emulated-qemu.yaml";
    const auto write = [&](const std::string& name, const std::string& text) {
        const auto p = dir / name;
        std::ofstream(p) << text;
        return p;
    };
    const auto good = write("good.yaml", "board: " + board.string() +
                                             "\nstate_directory: /tmp/x\nexhibits:\n  morse:\n"
                                             "    switch: exhibit1_switch\n"
                                             "    mode_output: exhibit1_mode\n");
    const ExhibitConfig c = loadExhibitConfig(good);
    ASSERT_EQ(c.exhibits.size(), 1u);
    EXPECT_EQ(c.exhibits[0].modeLine, "exhibit1_mode");
    EXPECT_EQ(c.exhibits[0].activeModes, std::vector<std::string>{"free"});

    const auto error = [&](const std::string& name, const std::string& text) -> std::string {
        try {
            loadExhibitConfig(
                write(name, "board: " + board.string() + "\nstate_directory: /tmp/x\n" + text));
        } catch (const marq::Error& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(error("missing.yaml", "exhibits:\n  morse:\n    switch: exhibit9_switch\n")
                  .find("missing.yaml:5: board emulated-qemu has no line 'exhibit9_switch'"),
              std::string::npos);
    EXPECT_NE(error("direction.yaml", "exhibits:\n  morse:\n    switch: exhibit1_mode\n")
                  .find("direction.yaml:5: board line 'exhibit1_mode' is an output"),
              std::string::npos);
    EXPECT_NE(
        error("twice.yaml",
              "exhibits:\n  a:\n    switch: exhibit1_switch\n  b:\n    switch: exhibit1_switch\n")
            .find("is used twice"),
        std::string::npos);
    EXPECT_NE(error("idtwice.yaml",
                    "exhibits:\n  a:\n    switch: exhibit1_switch\n  a:\n    switch: "
                    "exhibit2_switch\n")
                  .find("idtwice.yaml:6: exhibit 'a' appears twice"),
              std::string::npos);
    EXPECT_NE(error("modes.yaml",
                    "exhibits:\n  a:\n    switch: exhibit1_switch\n    active_modes: free\n")
                  .find("modes.yaml:6: 'active_modes' must be a list of strings"),
              std::string::npos);
    EXPECT_NE(error("unknown.yaml", "exhibits:\n  a:\n    switch: exhibit1_switch\n    lamp: x\n")
                  .find("unknown.yaml:6: unknown key 'lamp' in exhibit 'a'"),
              std::string::npos);
}
