// The null data model (SCXML 1.0 appendix B.1): no data at all; the only
// expression is the In() predicate in cond.

#include <regex>

#include "marq/chart/data_model.h"

namespace marq::chart {
namespace {

[[noreturn]] void noExpressions(const Expr& expr) {
    throw ExecutionError(expr.where.text() + ": the null data model has no expressions ('" +
                         expr.text + "')");
}

class NullDataModel final : public DataModel {
public:
    explicit NullDataModel(DataModelHost& host) : host_(host) {}

    void setSystemVariables(const std::string&, const std::string&, const Json&) override {}
    void declare(const std::string&) override {}
    void declareExpr(const std::string&, const Expr& expr) override { noExpressions(expr); }
    void declareValue(const std::string&, const Json&) override {}
    void declareDocument(const std::string&, const std::string&) override {}
    void assignDocument(const Expr& location, const std::string&) override {
        noExpressions(location);
    }
    Json evaluate(const Expr& expr) override { noExpressions(expr); }
    std::string evaluateText(const Expr& expr) override { noExpressions(expr); }
    bool condition(const Expr& expr) override {
        static const std::regex kIn(R"re(^\s*In\(\s*['"]([^'"]+)['"]\s*\)\s*$)re");
        std::smatch match;
        if (!std::regex_match(expr.text, match, kIn)) noExpressions(expr);
        return host_.inState(match[1].str());
    }
    void assign(const Expr& location, const Expr&) override { noExpressions(location); }
    void assignValue(const Expr& location, const Json&) override { noExpressions(location); }
    void execute(const Expr& script) override { noExpressions(script); }
    void forEach(const Expr& array, const Expr&, const Expr&,
                 const std::function<void()>&) override {
        noExpressions(array);
    }
    void setEvent(const Event&) override {}
    Json variables() override { return Json::object(); }
    void restoreVariables(const Json&) override {}

private:
    DataModelHost& host_;
};

class NullEngine final : public DataModelEngine {
public:
    std::string_view name() const override { return "null"; }
    std::unique_ptr<DataModel> create(DataModelHost& host) override {
        return std::make_unique<NullDataModel>(host);
    }
    std::size_t heapBytes() const override { return 0; }
};

}  // namespace

std::unique_ptr<DataModelEngine> makeNullEngine() { return std::make_unique<NullEngine>(); }

}  // namespace marq::chart
