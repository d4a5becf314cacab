// The interpreter on small charts: the parts the W3C suite exercises only
// through pass/fail, checked here by configuration, log and clock.

#include <gtest/gtest.h>
#include <malloc.h>

#include <chrono>
#include <string>

#include "marq/chart/chart.h"
#include "marq/chart/runtime.h"

namespace marq::chart {
namespace {

Chart chartOf(const std::string& body, const std::string& datamodel = "ecmascript") {
    return parseChart(
        "<scxml xmlns=\"http://www.w3.org/2005/07/scxml\" version=\"1.0\" "
        "datamodel=\"" +
            datamodel + "\">" + body + "</scxml>",
        "test.scxml", ".");
}

Event event(const std::string& name, Json data = Json()) {
    Event e;
    e.name = name;
    e.data = std::move(data);
    return e;
}

TEST(ChartRuntime, TakesExternalEventsWithDataAndGuards) {
    Runtime rt;
    const std::string s = rt.start(chartOf(R"SCXML(
      <datamodel><data id="score" expr="0"/></datamodel>
      <state id="question">
        <transition event="answer" cond="_event.data.choice === 2" target="right">
          <assign location="score" expr="score + 10"/>
        </transition>
        <transition event="answer" target="wrong"/>
      </state>
      <state id="right"><onentry><log label="score" expr="score"/></onentry></state>
      <state id="wrong"/>)SCXML"));
    rt.run();
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"question"});
    rt.send(s, event("answer", Json{{"choice", 2}}));
    rt.run();
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"right"});
    ASSERT_EQ(rt.log().size(), 1u);
    EXPECT_EQ(rt.log()[0].text, "10");
    EXPECT_FALSE(rt.finished(s));
}

TEST(ChartRuntime, DelaysRunOnTheRuntimeClockAndCanBeCancelled) {
    Runtime rt;
    const std::string s = rt.start(chartOf(R"SCXML(
      <state id="wait">
        <onentry>
          <send event="late" delay="1.5s"/>
          <send event="never" id="x" delay="1s"/>
          <cancel sendid="x"/>
        </onentry>
        <transition event="never" target="wrong"/>
        <transition event="late" target="done"/>
      </state>
      <final id="wrong"/>
      <final id="done"/>)SCXML"));
    rt.run();
    ASSERT_EQ(rt.nextDeadline(), std::optional<std::int64_t>(1500));
    rt.advanceTo(1499);
    rt.run();
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"wait"});
    rt.advanceTo(1500);
    rt.run();
    EXPECT_TRUE(rt.finished(s));
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"done"});
    EXPECT_FALSE(rt.nextDeadline());
}

TEST(ChartRuntime, ARealTimeClockTimesADelayFromItsSend) {
    // A real-time owner moves the clock once per turn; a <send> that runs
    // later in the turn counts its delay from when it runs, not from the
    // turn's start.
    const Chart chart = chartOf(R"SCXML(
      <state id="wait">
        <onentry><send event="late" delay="1s"/></onentry>
        <transition event="late" target="done"/>
      </state>
      <final id="done"/>)SCXML");
    std::int64_t wall = 5000;
    Runtime rt;
    rt.setClock([&wall] { return wall; });
    rt.advanceTo(5000);
    const std::string s = rt.start(chart);
    wall = 5300;  // the turn went on for 300 ms before this session's turn came
    rt.run();
    ASSERT_EQ(rt.nextDeadline(), std::optional<std::int64_t>(6300));
    rt.advanceTo(6299);
    rt.run();
    EXPECT_FALSE(rt.finished(s));
    rt.advanceTo(6300);
    rt.run();
    EXPECT_TRUE(rt.finished(s));

    Runtime earlier;  // a clock behind now() is not taken: never before now()
    earlier.setClock([] { return std::int64_t{0}; });
    earlier.advanceTo(5000);
    earlier.start(chart);
    earlier.run();
    EXPECT_EQ(earlier.nextDeadline(), std::optional<std::int64_t>(6000));
}

TEST(ChartRuntime, ParallelRegionsFinishWithDoneState) {
    Runtime rt;
    const std::string s = rt.start(chartOf(R"SCXML(
      <parallel id="both">
        <state id="a"><state id="a1"><transition event="x" target="af"/></state><final id="af"/></state>
        <state id="b"><state id="b1"><transition event="y" target="bf"/></state><final id="bf"/></state>
        <transition event="done.state.both" target="over"/>
      </parallel>
      <final id="over"/>)SCXML",
                                           "null"));
    rt.run();
    EXPECT_EQ(rt.configuration(s), (std::vector<std::string>{"both", "a", "a1", "b", "b1"}));
    rt.send(s, event("x"));
    rt.run();
    EXPECT_EQ(rt.configuration(s), (std::vector<std::string>{"both", "a", "af", "b", "b1"}));
    rt.send(s, event("y"));
    rt.run();
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"over"});
}

TEST(ChartRuntime, DeepHistoryReturnsToTheInnermostState) {
    Runtime rt;
    const std::string s = rt.start(chartOf(R"SCXML(
      <state id="game">
        <history id="h" type="deep"><transition target="intro"/></history>
        <state id="intro"><transition event="next" target="q2"/></state>
        <state id="quiz"><state id="q1"/><state id="q2"/></state>
        <transition event="pause" target="paused"/>
      </state>
      <state id="paused"><transition event="resume" target="h"/></state>)SCXML",
                                           "null"));
    for (const char* e : {"next", "pause", "resume"}) {
        rt.run();
        rt.send(s, event(e));
    }
    rt.run();
    EXPECT_EQ(rt.configuration(s), (std::vector<std::string>{"game", "quiz", "q2"}));
}

TEST(ChartRuntime, NullDataModelHasInAndRaisesErrorsForExpressions) {
    Runtime rt;
    const std::string s = rt.start(chartOf(R"SCXML(
      <parallel id="p">
        <state id="door"><transition event="check" cond="In('light')" target="door"/>
          <onentry><log label="entered" expr="1"/></onentry></state>
        <state id="light"/>
      </parallel>)SCXML",
                                           "null"));
    rt.run();
    ASSERT_EQ(rt.errors().size(), 1u);
    EXPECT_NE(rt.errors()[0].find("test.scxml:4: the null data model has no expressions"),
              std::string::npos)
        << rt.errors()[0];
    // In('light') holds: door is left and entered again, and logs again.
    rt.send(s, event("check"));
    rt.run();
    EXPECT_EQ(rt.errors().size(), 2u);
    EXPECT_EQ(rt.configuration(s), (std::vector<std::string>{"p", "door", "light"}));
}

TEST(ChartRuntime, StopsASessionWhoseMacrostepNeverSettles) {
    Runtime rt;
    const std::string loop = rt.start(chartOf(R"SCXML(
      <state id="a"><transition target="b"/></state>
      <state id="b"><transition target="a"/></state>)SCXML",
                                              "null"));
    const std::string fine = rt.start(chartOf(R"SCXML(<state id="idle"/>)SCXML", "null"));
    rt.run();
    EXPECT_TRUE(rt.finished(loop));
    ASSERT_EQ(rt.errors().size(), 1u);
    EXPECT_NE(rt.errors()[0].find("did not settle after 100000 microsteps"), std::string::npos)
        << rt.errors()[0];
    EXPECT_FALSE(rt.finished(fine));
    EXPECT_EQ(rt.configuration(fine), std::vector<std::string>{"idle"});
}

TEST(ChartRuntime, InvokedChildTalksToItsParent) {
    Runtime rt;
    const std::string s = rt.start(chartOf(R"SCXML(
      <state id="main">
        <invoke id="child">
          <content><scxml xmlns="http://www.w3.org/2005/07/scxml" version="1.0" datamodel="ecmascript">
            <state id="c"><onentry><send target="#_parent" event="hello"/></onentry>
              <transition event="bye" target="cf"/></state>
            <final id="cf"/></scxml></content>
        </invoke>
        <transition event="hello" target="main2"><send target="#_child" event="bye"/></transition>
      </state>
      <state id="main2">
        <invoke id="child2" src="nothing-here.scxml"/>
        <transition event="done.invoke.child" target="wrong"/>
        <transition event="error.execution" target="over"/>
      </state>
      <final id="over"/><final id="wrong"/>)SCXML"));
    rt.run();
    EXPECT_TRUE(rt.finished(s));
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"over"});
    EXPECT_EQ(rt.sessionCount(), 1u);
}

// The bench of docs/chart.md: 2,000 bare ECMAScript sessions (a game's 50
// teams x 40 hotspots) in one runtime, with what they cost.
TEST(ChartRuntime, TwoThousandBareSessionsStartInLittleTimeAndMemory) {
    const Chart bare = chartOf(R"SCXML(<state id="idle"/>)SCXML");
    Runtime rt;
    rt.start(bare);
    rt.run();  // the engine's own heap, built-ins included, is not an instance's
    const std::size_t heapBefore = rt.dataModelHeapBytes();
    const std::size_t mallocBefore = mallinfo2().uordblks;
    const auto t0 = std::chrono::steady_clock::now();
    constexpr int kSessions = 2000;
    std::vector<std::string> ids;
    for (int i = 0; i < kSessions; ++i) ids.push_back(rt.start(bare, "team.hotspot"));
    rt.run();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double heapPer = static_cast<double>(rt.dataModelHeapBytes() - heapBefore) / kSessions;
    const double allPer = static_cast<double>(mallinfo2().uordblks - mallocBefore) / kSessions;
    std::printf(
        "%d bare sessions: started in %.1f ms; %.0f bytes each in the ECMAScript heap, "
        "%.0f bytes each in all\n",
        kSessions, ms, heapPer, allPer);
    for (const std::string& id : ids)
        ASSERT_EQ(rt.configuration(id), std::vector<std::string>{"idle"});
    EXPECT_LT(heapPer, 2048.0);
    EXPECT_LT(allPer, 8192.0);
}

}  // namespace
}  // namespace marq::chart
