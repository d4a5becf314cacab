#pragma once
// The loaded form of a chart (private to the chart room): states in document
// order, transitions, executable content. Built by loader.cpp, read by
// runtime.cpp.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "marq/chart/data_model.h"

namespace marq::chart::detail {

struct Param {
    std::string name;
    Expr expr;
    Expr location;
    SourceLocation where;
};

/// <content>: an expression, or inline text or markup.
struct Content {
    bool present = false;
    Expr expr;
    std::string text;  ///< inline text or serialised markup
    bool markup = false;
};

struct Action;
using Block = std::vector<Action>;

struct Branch {
    Expr cond;  ///< empty for <else>
    Block body;
};

struct Action {
    enum class Kind : std::uint8_t { Raise, Send, Cancel, Log, Assign, If, Foreach, Script };
    Kind kind = Kind::Raise;
    SourceLocation where;
    std::string event;  // raise, send
    Expr eventexpr;
    std::string target;
    Expr targetexpr;
    std::string type;
    Expr typeexpr;
    std::string id;
    Expr idlocation;
    std::string delay;
    Expr delayexpr;
    std::vector<Expr> namelist;
    std::vector<Param> params;
    Content content;     // send, assign (inline value)
    std::string sendid;  // cancel
    Expr sendidexpr;
    std::string label;  // log
    Expr expr;          // log, assign, script
    Expr location;      // assign
    std::vector<Branch> branches;
    Expr array, item, index;  // foreach
    Block body;
};

struct Model;

struct Invoke {
    std::string type;
    Expr typeexpr;
    std::string src;
    Expr srcexpr;
    std::string id;
    Expr idlocation;
    std::vector<Expr> namelist;
    bool autoforward = false;
    std::vector<Param> params;
    Content content;
    std::shared_ptr<const Model> inlineChart;  ///< <content><scxml>, parsed at load
    Block finalize;
    SourceLocation where;
};

struct Data {
    std::string id;
    Expr expr;
    Content inlineValue;
    bool hasSrc = false;
    bool srcMissing = false;  ///< the src file could not be read (error.execution)
    std::string srcText;
    SourceLocation where;
};

struct Transition {
    int source = -1;
    std::vector<std::string> events;  ///< descriptors; empty: eventless
    Expr cond;
    std::vector<int> targets;  ///< empty: targetless
    bool internal = false;
    Block body;
    SourceLocation where;
};

enum class StateKind : std::uint8_t { Root, State, Parallel, Final, History };

struct State {
    std::string id;
    StateKind kind = StateKind::State;
    bool deepHistory = false;
    int parent = -1;
    int depth = 0;
    std::vector<int> children;  ///< state, parallel and final children
    std::vector<int> history;   ///< history children
    int initial = -1;           ///< transition: initial attr, <initial>, history default
    std::vector<int> transitions;
    std::vector<Block> onentry, onexit;
    std::vector<Data> data;
    std::vector<Invoke> invokes;
    bool hasDoneData = false;
    Content doneContent;
    std::vector<Param> doneParams;
    SourceLocation where;
};

struct Model {
    std::string file;
    std::filesystem::path folder;
    std::string name;
    std::string dataModel = "null";
    bool lateBinding = false;
    std::vector<State> states;  ///< [0] is <scxml>; document order
    std::vector<Transition> transitions;
    Block script;                    ///< top-level <script>
    std::map<std::string, int> ids;  ///< state id -> index
    bool isCompound(int s) const {
        return states[s].kind == StateKind::Root ||
               (states[s].kind == StateKind::State && !states[s].children.empty());
    }
    bool isAtomic(int s) const {
        return states[s].kind == StateKind::Final ||
               (states[s].kind == StateKind::State && states[s].children.empty());
    }
};

/// Builds a model from SCXML text (loader.cpp); throws LoadError.
std::shared_ptr<const Model> parseModel(std::string_view xml, const std::string& file,
                                        const std::filesystem::path& folder);

}  // namespace marq::chart::detail
