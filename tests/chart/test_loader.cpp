// Loading SCXML charts: validation with file:line, foreign namespaces.

#include <gtest/gtest.h>

#include <string>

#include "marq/chart/chart.h"

namespace marq::chart {
namespace {

const std::string kData = MARQ_CHART_DATA_DIR;

std::vector<std::string> diagnosticsOf(const std::string& xml) {
    try {
        parseChart(xml, "chart.scxml", ".");
    } catch (const LoadError& e) {
        std::vector<std::string> texts;
        for (const Diagnostic& d : e.diagnostics()) texts.push_back(d.text());
        return texts;
    }
    return {};
}

TEST(ChartLoader, LoadsStatesInDocumentOrder) {
    const Chart c = parseChart(R"(<scxml xmlns="http://www.w3.org/2005/07/scxml" version="1.0"
        datamodel="ecmascript" name="quiz">
      <state id="intro"><state id="a"/><state id="b"/></state>
      <parallel id="p"><state id="x"/><state id="y"/></parallel>
      <final id="done"/>
    </scxml>)",
                               "quiz.scxml", ".");
    EXPECT_EQ(c.name(), "quiz");
    EXPECT_EQ(c.dataModel(), "ecmascript");
    EXPECT_EQ(c.stateIds(), (std::vector<std::string>{"intro", "a", "b", "p", "x", "y", "done"}));
}

TEST(ChartLoader, RefusesABrokenChartWithEveryProblemAndItsLine) {
    try {
        loadChart(kData + "/broken.scxml");
        FAIL() << "the broken chart loaded";
    } catch (const LoadError& e) {
        const std::string file = kData + "/broken.scxml";
        std::vector<std::string> texts;
        for (const Diagnostic& d : e.diagnostics()) texts.push_back(d.text());
        EXPECT_EQ(texts, (std::vector<std::string>{
                             file + ":3: unknown attribute 'colour' on <state>",
                             file + ":6: unknown element <lgo>",
                             file + ":9: duplicate state id 'a'",
                             file + ":4: unknown target state 'nowhere'",
                         }));
    }
}

TEST(ChartLoader, IgnoresForeignNamespacesAsQtCreatorWritesThem) {
    const Chart c = loadChart(kData + "/qt_creator.scxml");
    EXPECT_EQ(c.name(), "Door");
    EXPECT_EQ(c.dataModel(), "null");
    EXPECT_EQ(c.stateIds(), (std::vector<std::string>{"Closed", "Open", "Locked"}));
}

TEST(ChartLoader, RefusesSyntaxErrorsWithTheirLine) {
    EXPECT_EQ(diagnosticsOf("<scxml xmlns=\"http://www.w3.org/2005/07/scxml\">\n<state id=\"a\">\n"
                            "</scxml>"),
              (std::vector<std::string>{"chart.scxml:3: not well-formed XML: Start-end tags "
                                        "mismatch"}));
}

TEST(ChartLoader, RefusesMisplacedAndConflictingContent) {
    EXPECT_EQ(diagnosticsOf(R"(<scxml xmlns="http://www.w3.org/2005/07/scxml">
<state id="a">
<raise event="x"/>
<onentry><send event="a" eventexpr="'b'"/><assign expr="1"/></onentry>
</state>
<final id="f"><transition target="a"/></final>
</scxml>)"),
              (std::vector<std::string>{
                  "chart.scxml:3: <raise> is not allowed in <state>",
                  "chart.scxml:4: <send> may have 'event' or 'eventexpr', not both",
                  "chart.scxml:4: <assign> needs a 'location'",
                  "chart.scxml:6: <transition> is not allowed in <final>",
              }));
}

TEST(ChartLoader, RefusesAnInitialStateOutsideItsParent) {
    EXPECT_EQ(diagnosticsOf(R"(<scxml xmlns="http://www.w3.org/2005/07/scxml">
<state id="a" initial="b"><state id="a1"/></state>
<state id="b"/>
</scxml>)"),
              (std::vector<std::string>{"chart.scxml:2: initial state 'b' is not inside 'a'"}));
}

TEST(ChartLoader, RefusesAnotherRootOrDataModel) {
    EXPECT_EQ(diagnosticsOf(R"(<chart xmlns="http://www.w3.org/2005/07/scxml"/>)"),
              (std::vector<std::string>{"chart.scxml:1: the root element must be <scxml> in "
                                        "namespace http://www.w3.org/2005/07/scxml"}));
    EXPECT_EQ(diagnosticsOf(R"(<scxml xmlns="http://www.w3.org/2005/07/scxml" datamodel="xpath">
<final id="f"/></scxml>)"),
              (std::vector<std::string>{
                  "chart.scxml:1: unknown datamodel 'xpath' (ecmascript or null)"}));
}

TEST(ChartLoader, RefusesNestingDeeperThanTwoHundred) {
    std::string xml = "<scxml xmlns=\"http://www.w3.org/2005/07/scxml\">";
    for (int i = 0; i < 300; ++i) xml += "<state id=\"s" + std::to_string(i) + "\">";
    for (int i = 0; i < 300; ++i) xml += "</state>";
    xml += "</scxml>";
    EXPECT_EQ(diagnosticsOf(xml),
              (std::vector<std::string>{"chart.scxml:1: elements nest deeper than 200"}));
}

TEST(ChartLoader, RefusesAScriptItCannotRead) {
    EXPECT_EQ(
        diagnosticsOf(R"(<scxml xmlns="http://www.w3.org/2005/07/scxml" datamodel="ecmascript">
<script src="/dev/zero"/><final id="f"/></scxml>)"),
        (std::vector<std::string>{"chart.scxml:2: cannot read script '/dev/zero'"}));
}

}  // namespace
}  // namespace marq::chart
