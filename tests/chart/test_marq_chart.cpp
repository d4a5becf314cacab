// marq chart as users run it: check's exit codes and file:line errors, run's
// text and JSON, events with data, the virtual clock.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "support/run_program.h"

namespace {

using marq::testing::runProgram;

const std::string kMarq = MARQ_BINARY;
const std::string kData = MARQ_CHART_DATA_DIR;
const std::string kW3c = MARQ_SCXML_W3C_DIR;

TEST(MarqChart, CheckAcceptsAQtCreatorChart) {
    const auto r = runProgram({kMarq, "chart", "check", kData + "/qt_creator.scxml"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.out, kData + "/qt_creator.scxml: ok (3 states, datamodel null)\n");
}

TEST(MarqChart, CheckRefusesABrokenChartWithFileAndLine) {
    for (const char* command : {"check", "run"}) {
        const auto r = runProgram({kMarq, "chart", command, kData + "/broken.scxml"});
        EXPECT_EQ(r.exitCode, 2) << command;
        EXPECT_EQ(r.err, kData + "/broken.scxml:3: unknown attribute 'colour' on <state>\n" +
                             kData + "/broken.scxml:6: unknown element <lgo>\n" + kData +
                             "/broken.scxml:9: duplicate state id 'a'\n" + kData +
                             "/broken.scxml:4: unknown target state 'nowhere'\n")
            << command;
    }
}

TEST(MarqChart, RunTakesEventsInOrderAndPrintsTheConfiguration) {
    const auto r = runProgram({kMarq, "chart", "run", kData + "/qt_creator.scxml", "--event",
                               "open", "--event", "lock:{\"by\": \"staff\"}"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.out, "Door: finished at 0 ms: Locked\n");
    const auto waiting =
        runProgram({kMarq, "chart", "run", kData + "/qt_creator.scxml", "--event", "open"});
    EXPECT_EQ(waiting.out, "Door: waiting at 0 ms: Open\n");
    const auto bad = runProgram(
        {kMarq, "chart", "run", kData + "/qt_creator.scxml", "--event", "open:{not json"});
    EXPECT_EQ(bad.exitCode, 2);
}

TEST(MarqChart, RunsAConformanceTestOnTheVirtualClockAsJson) {
    // test187: a child's delayed send must die with the child; the parent
    // waits 1 s of chart time for it.
    const auto r = runProgram({kMarq, "chart", "run", kW3c + "/mandatory/test187.scxml", "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto out = nlohmann::json::parse(r.out);
    EXPECT_EQ(out["final"], nlohmann::json::array({"pass"}));
    EXPECT_EQ(out["log"], nlohmann::json::parse(R"([{"label": "Outcome", "text": "pass"}])"));
    EXPECT_EQ(out["errors"], nlohmann::json::array());
    const auto text = runProgram({kMarq, "chart", "run", kW3c + "/mandatory/test187.scxml"});
    EXPECT_EQ(text.out, "log: Outcome: pass\ntest187: finished at 1000 ms: pass\n");
}

}  // namespace
