// Many instances in one ECMAScript heap: none can see another's data, and a
// bare instance costs little (docs/chart.md, "One heap for all instances").

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "marq/chart/data_model.h"

namespace marq::chart {
namespace {

class NoStates : public DataModelHost {
public:
    bool inState(std::string_view id) const override { return id == "here"; }
};

Expr expr(const std::string& text) { return {text, {"test.scxml", 1}}; }

TEST(ChartIsolation, InstancesInOneHeapCannotSeeEachOthersData) {
    auto engine = makeEcmaScriptEngine();
    NoStates host;
    auto a = engine->create(host);
    auto b = engine->create(host);
    a->declareValue("secret", Json("a's"));
    // Every way a script can leave a name behind: var, a function, a bare
    // assignment, `this`, and changing a built-in.
    a->execute(
        expr("var v = 1; function f() { return 2; } bare = 3; this.viaThis = 4;"
             "Math.leak = 5; Object.prototype.leak = 6; JSON.stringify = null;"));
    EXPECT_EQ(a->evaluate(expr("[secret, v, f(), bare, viaThis]")), (Json{"a's", 1, 2, 3, 4}));
    EXPECT_EQ(b->evaluate(expr("[typeof secret, typeof v, typeof f, typeof bare, typeof viaThis,"
                               " typeof Math.leak, typeof ({}).leak, typeof JSON.stringify]")),
              (Json{"undefined", "undefined", "undefined", "undefined", "undefined", "undefined",
                    "undefined", "function"}));
    EXPECT_THROW(b->evaluate(expr("secret")), ExecutionError);
    // b's own variable of the same name stays its own.
    b->declareValue("secret", Json("b's"));
    EXPECT_EQ(a->evaluate(expr("secret")), Json("a's"));
    EXPECT_EQ(b->evaluate(expr("secret")), Json("b's"));
    EXPECT_TRUE(a->condition(expr("In('here') && !In('there')")));
}

TEST(ChartIsolation, XmlValuesAreDocumentsOfTheirOwn) {
    auto engine = makeEcmaScriptEngine();
    NoStates host;
    auto a = engine->create(host);
    auto b = engine->create(host);
    a->declareDocument("books", "<books><book title='t1'/><book title='t2'>text</book></books>");
    b->declareDocument("books", "<books/>");
    a->execute(expr("Object.getPrototypeOf(books.documentElement).getAttribute = null;"));
    EXPECT_EQ(a->evaluate(expr("books.getElementsByTagName('book')[1].getAttribute('title') +"
                               " books.documentElement.textContent")),
              Json("t2text"));
    EXPECT_EQ(b->evaluate(expr("books.getElementsByTagName('book').length")), Json(0));
    EXPECT_EQ(a->evaluate(expr("books.getElementsByTagName('book')[0].getAttribute('title')")),
              Json("t1"));
    // A document serialises to its markup (what <content expr> sends).
    EXPECT_EQ(b->evaluate(expr("books")), Json("<books/>"));
    EXPECT_THROW(a->declareDocument("bad", "<open>"), ExecutionError);
}

TEST(ChartIsolation, SystemVariablesCannotBeAssigned) {
    auto engine = makeEcmaScriptEngine();
    NoStates host;
    auto a = engine->create(host);
    a->setSystemVariables("7", "quiz", Json::object());
    EXPECT_THROW(a->assign(expr("_sessionid"), expr("'8'")), ExecutionError);
    EXPECT_THROW(a->assign(expr("undeclared"), expr("1")), ExecutionError);
    EXPECT_EQ(a->evaluate(expr("_sessionid + _name")), Json("7quiz"));
}

TEST(ChartIsolation, ErrorsNameTheExpressionsLine) {
    auto engine = makeEcmaScriptEngine();
    NoStates host;
    auto a = engine->create(host);
    try {
        a->evaluate({"undefined.field", {"quiz.scxml", 42}});
        FAIL() << "no error";
    } catch (const ExecutionError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("quiz.scxml:42: TypeError", 0), 0u) << e.what();
    }
}

TEST(ChartIsolation, TwoThousandBareInstancesFitInTwoMebibytes) {
    auto engine = makeEcmaScriptEngine();
    NoStates host;
    const std::size_t before = engine->heapBytes();
    std::vector<std::unique_ptr<DataModel>> instances;
    constexpr int kInstances = 2000;
    for (int i = 0; i < kInstances; ++i) {
        instances.push_back(engine->create(host));
        instances.back()->setSystemVariables(std::to_string(i), "hotspot", Json::object());
    }
    const double perInstance =
        static_cast<double>(engine->heapBytes() - before) / static_cast<double>(kInstances);
    std::printf("ECMAScript heap: %.0f bytes per bare instance (%d instances)\n", perInstance,
                kInstances);
    // 110 KiB with a heap each; the shared heap's bar is 1 KiB.
    EXPECT_LT(perInstance, 1024.0);
    instances.clear();
}

}  // namespace
}  // namespace marq::chart
