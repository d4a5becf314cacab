// The thesis' vocabulary in the interpreter: the loader's checks with
// file:line, the calls a Vocabulary receives from scripts, conds and the
// device I/O processor, and CLIENT_ guards answered from the event.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "marq/chart/chart.h"
#include "marq/chart/runtime.h"
#include "marq/chart/vocabulary.h"

namespace marq::chart {
namespace {

std::string scxml(const std::string& body, const std::string& datamodel = "ecmascript") {
    return "<scxml xmlns=\"http://www.w3.org/2005/07/scxml\" version=\"1.0\" datamodel=\"" +
           datamodel + "\">\n" + body + "\n</scxml>";
}

std::vector<std::string> loadErrors(const std::string& body) {
    try {
        parseChart(scxml(body), "hotspot.scxml", ".");
    } catch (const LoadError& e) {
        std::vector<std::string> texts;
        for (const Diagnostic& d : e.diagnostics()) texts.push_back(d.text());
        return texts;
    }
    return {};
}

/// Records what the runtime hands over; guards answer from a table.
class Recorder final : public Vocabulary {
public:
    void command(const Call& call) override {
        calls.push_back(call.session + " " + call.word.name + " " + call.args.dump());
        if (call.word.name == "DB_CloseContext" && call.args.value("context", "") == "nowhere")
            throw ExecutionError(call.where.text() + ": no hotspot 'nowhere'");
    }
    bool guard(const Call& call) override {
        calls.push_back(call.session + " " + call.word.name + " " + call.args.dump());
        return call.word.name == "DB_InventoryFull" && full;
    }
    std::vector<std::string> calls;
    bool full = false;
};

Event event(const std::string& name, Json data = Json()) {
    Event e;
    e.name = name;
    e.data = std::move(data);
    return e;
}

TEST(ChartVocabulary, HasTheThesisTables) {
    int commands = 0, guards = 0;
    for (const Word& w : vocabulary()) (w.isCommand() ? commands : guards)++;
    EXPECT_EQ(commands, 15);  // Table 6.1
    EXPECT_EQ(guards, 10);    // Table 6.2
    ASSERT_NE(findWord("DB_ValueSet"), nullptr);
    EXPECT_EQ(findWord("DB_ValueSet")->params, (std::vector<std::string>{"name", "value"}));
    EXPECT_EQ(findWord("DB_Nothing"), nullptr);
}

TEST(ChartVocabulary, UnknownNamesAndCommandsInCondsAreLoadErrorsWithLines) {
    const std::vector<std::string> errors = loadErrors(R"X(<state id="a">
  <transition event="go" cond="DB_InventoryFul()" target="b"/>
  <transition event="go" cond="CLIENT_ShowDialog('x')" target="b"/>
  <onentry><script>CLIENT_ShowDialgo('Intro')</script></onentry>
  <onentry><send type="marq:device" event="DB_InventoryFull"/></onentry>
  <transition event="go" cond="DB_ValueIs('door', 'open') &amp;&amp; DB_Secret()" target="b"/>
</state>
<state id="b"/>)X");
    EXPECT_EQ(errors,
              (std::vector<std::string>{
                  "hotspot.scxml:3: unknown guard 'DB_InventoryFul' (did you mean "
                  "'DB_InventoryFull'?)",
                  "hotspot.scxml:4: 'CLIENT_ShowDialog' is a command, not a guard: commands go "
                  "in executable content",
                  "hotspot.scxml:5: unknown command or guard 'CLIENT_ShowDialgo' (did you mean "
                  "'CLIENT_ShowDialog'?)",
                  "hotspot.scxml:6: the device I/O processor takes commands; 'DB_InventoryFull' "
                  "is not one",
                  "hotspot.scxml:7: unknown guard 'DB_Secret'"}));
}

TEST(ChartVocabulary, NamesThatOnlyLookLikeWordsAreNotCalls) {
    // A property, a string and a variable are not calls of the vocabulary.
    EXPECT_TRUE(loadErrors(R"X(<datamodel><data id="DB_count" expr="0"/></datamodel>
<state id="a"><transition event="go" cond="x.DB_Other() || DB_count > 1" target="a"/></state>)X")
                    .empty());
}

TEST(ChartVocabulary, CommandsAndGuardsReachTheVocabularyWithNamedArguments) {
    Recorder recorder;
    Runtime rt;
    rt.setVocabulary(&recorder);
    const Chart chart = parseChart(scxml(R"X(<state id="ask">
  <onentry>
    <script>CLIENT_ShowDialog('Question', 'question.ogg'); CLIENT_ActivateTools('lens', 'key')</script>
    <send type="marq:device" event="CLIENT_StartAudio"><param name="audio" expr="'hint.ogg'"/></send>
  </onentry>
  <transition event="CLIENT_Action" cond="CLIENT_Action('store') &amp;&amp; DB_InventoryFull()" target="full"/>
  <transition event="CLIENT_Action" cond="CLIENT_Action('store')" target="stored">
    <script>DB_InventoryStore('iron')</script>
  </transition>
</state>
<state id="stored"/><state id="full"/>)X"),
                                   "hotspot.scxml", ".");
    const std::string s = rt.start(chart, "red/belt");
    rt.run();
    EXPECT_EQ(recorder.calls,
              (std::vector<std::string>{
                  R"(red/belt CLIENT_ShowDialog {"audio":"question.ogg","dialog":"Question"})",
                  R"(red/belt CLIENT_ActivateTools {"tools":["lens","key"]})",
                  R"(red/belt CLIENT_StartAudio {"audio":"hint.ogg"})"}));
    recorder.calls.clear();
    rt.send(s, event("CLIENT_Action", Json{{"action", "skip"}}));  // neither cond holds
    rt.run();
    EXPECT_TRUE(recorder.calls.empty());       // && stopped at CLIENT_Action('store')
    rt.send(s, event("CLIENT_Action.store"));  // the argument in the event's name
    rt.run();
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"stored"});
    EXPECT_EQ(recorder.calls,
              (std::vector<std::string>{R"(red/belt DB_InventoryFull {})",
                                        R"(red/belt DB_InventoryStore {"item":"iron"})"}));
    EXPECT_TRUE(rt.errors().empty()) << rt.errors().front();
}

TEST(ChartVocabulary, AFailingCommandIsErrorExecutionWithItsLine) {
    Recorder recorder;
    Runtime rt;
    rt.setVocabulary(&recorder);
    const std::string s = rt.start(parseChart(scxml(R"X(<state id="a">
  <onentry><script>DB_CloseContext('nowhere')</script></onentry>
  <transition event="error.execution" target="failed"/>
</state>
<state id="failed"/>)X"),
                                              "hotspot.scxml", "."));
    rt.run();
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"failed"});
    ASSERT_EQ(rt.errors().size(), 1u);
    EXPECT_NE(rt.errors()[0].find("hotspot.scxml:3: no hotspot 'nowhere'"), std::string::npos)
        << rt.errors()[0];
}

TEST(ChartVocabulary, WithoutAVocabularyCommandsAreErrors) {
    Runtime rt;
    const std::string s = rt.start(parseChart(
        scxml(R"X(<state id="a"><onentry><script>CLIENT_StartAudio('a.ogg')</script></onentry>
<transition event="error.execution" target="failed"/></state><state id="failed"/>)X"),
        "hotspot.scxml", "."));
    rt.run();
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"failed"});
}

TEST(ChartVocabulary, TheNullDataModelSendsCommandsToTheDevice) {
    Recorder recorder;
    Runtime rt;
    rt.setVocabulary(&recorder);
    const std::string s = rt.start(parseChart(scxml(R"X(<state id="a">
  <onentry><send type="marq:device" event="CLIENT_ActivatePhotoMode"/></onentry>
  <transition event="CLIENT_Action" target="b"/>
</state><state id="b"/>)X",
                                                    "null"),
                                              "hotspot.scxml", "."),
                                   "red/photo");
    rt.run();
    EXPECT_EQ(recorder.calls, std::vector<std::string>{"red/photo CLIENT_ActivatePhotoMode {}"});
    rt.send(s, event("CLIENT_Action.ok"));
    rt.run();
    EXPECT_EQ(rt.configuration(s), std::vector<std::string>{"b"});
}

TEST(ChartSnapshot, ASessionResumesWithItsStatesDataHistoryAndTimers) {
    const Chart chart = parseChart(scxml(R"X(<datamodel><data id="count" expr="0"/></datamodel>
<script>function twice(x) { return 2 * x; }</script>
<state id="play" initial="one">
  <history id="h" type="deep"><transition target="one"/></history>
  <state id="one"><transition event="next" target="two"/></state>
  <state id="two"/>
  <onentry><send event="tick" id="t" delay="5s"/></onentry>
  <transition event="tick" target="ticked"><assign location="count" expr="twice(count + 1)"/></transition>
  <transition event="pause" target="paused"/>
</state>
<state id="paused"><transition event="resume" target="h"/></state>
<state id="ticked"/>)X"),
                                   "hotspot.scxml", ".");
    Runtime before;
    before.advanceTo(1000);
    const std::string s = before.start(chart, "red/belt");
    before.run();
    before.send(s, event("next"));
    before.run();
    before.send(s, event("pause"));
    before.run();
    const Json saved = before.snapshot(s);

    Runtime after;  // a new process: same wall clock, nothing else
    after.advanceTo(2000);
    const std::string r = after.restore(chart, "red/belt", Json::parse(saved.dump()));
    EXPECT_EQ(after.configuration(r), std::vector<std::string>{"paused"});
    ASSERT_TRUE(after.nextDeadline().has_value());
    EXPECT_EQ(*after.nextDeadline(), 6000);  // the deadline set at 1000, kept
    after.send(r, event("resume"));
    after.run();
    EXPECT_EQ(after.configuration(r), (std::vector<std::string>{"play", "two"}));  // deep history
    after.advanceTo(6000);  // a new <send> on entering play again is due at 7000
    after.run();
    EXPECT_EQ(after.configuration(r), std::vector<std::string>{"ticked"});
    EXPECT_TRUE(after.errors().empty()) << after.errors().front();
    const Json end = after.snapshot(r);
    EXPECT_EQ(end["data"]["count"], 2);  // twice() was defined again by the top-level script
}

TEST(ChartSnapshot, AStateTheChartNoLongerHasIsRefused) {
    const Chart chart = parseChart(scxml(R"X(<state id="a"/>)X"), "hotspot.scxml", ".");
    Runtime rt;
    const Json saved{{"phase", "running"}, {"active", {"gone"}}};
    try {
        rt.restore(chart, "red/belt", saved);
        FAIL() << "restored";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'gone'"), std::string::npos) << e.what();
    }
    EXPECT_EQ(rt.sessionCount(), 0u);
}

TEST(ChartSnapshot, RestoringMutesTheCommandsOfTheTopLevelScript) {
    Recorder recorder;
    const Chart chart = parseChart(scxml(R"X(<script>CLIENT_StartAudio('welcome.ogg')</script>
<state id="a"/>)X"),
                                   "hotspot.scxml", ".");
    Runtime first;
    first.setVocabulary(&recorder);
    const std::string s = first.start(chart, "red/belt");
    first.run();
    Runtime second;
    second.setVocabulary(&recorder);
    second.restore(chart, "red/belt", first.snapshot(s));
    EXPECT_EQ(recorder.calls,
              std::vector<std::string>{R"(red/belt CLIENT_StartAudio {"audio":"welcome.ogg"})"});
}

}  // namespace
}  // namespace marq::chart
