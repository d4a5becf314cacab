// Loading SCXML: pugixml's tree to detail::Model, with validation. Every
// problem is collected (not just the first) so `marq chart check` lists them
// all with file:line.

#include <algorithm>
#include <fstream>
#include <map>
#include <pugixml.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "marq/base/spelling.h"
#include "marq/chart/chart.h"
#include "marq/chart/vocabulary.h"
#include "model.h"

namespace marq::chart {

std::string SourceLocation::text() const {
    return line > 0 ? file + ":" + std::to_string(line) : file;
}

std::string Diagnostic::text() const { return where.text() + ": " + message; }

namespace {

std::string joinDiagnostics(const std::vector<Diagnostic>& diagnostics) {
    std::string out;
    for (const Diagnostic& d : diagnostics) {
        if (!out.empty()) out += '\n';
        out += d.text();
    }
    return out;
}

}  // namespace

LoadError::LoadError(std::vector<Diagnostic> diagnostics)
    : Error(joinDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

namespace detail {
namespace {

constexpr const char* kScxmlNamespace = "http://www.w3.org/2005/07/scxml";

/// The namespaces in scope at an element: prefixes and the default.
struct Namespaces {
    std::string defaultUri = kScxmlNamespace;
    std::map<std::string, std::string> prefixes;
};

Namespaces namespacesAt(const pugi::xml_node& node, const Namespaces& outer) {
    Namespaces ns = outer;
    for (const pugi::xml_attribute& a : node.attributes()) {
        const std::string name = a.name();
        if (name == "xmlns") ns.defaultUri = a.value();
        if (name.rfind("xmlns:", 0) == 0) ns.prefixes[name.substr(6)] = a.value();
    }
    return ns;
}

std::vector<std::string> splitWords(const std::string& text) {
    std::vector<std::string> words;
    std::istringstream in(text);
    for (std::string w; in >> w;) words.push_back(w);
    return words;
}

/// Files a chart names are small (scripts, data); 4 MiB keeps a chart that
/// names /dev/zero or a disk image from filling the memory.
constexpr std::uintmax_t kMaxSourceBytes = 4u << 20;

/// Elements nest at most this deep: the loader recurses once a level, and
/// real charts stay under 20.
constexpr int kMaxDepth = 200;

bool readFile(const std::filesystem::path& path, std::string& text) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec) ||
        std::filesystem::file_size(path, ec) > kMaxSourceBytes || ec)
        return false;
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream all;
    all << in.rdbuf();
    text = all.str();
    return true;
}

std::filesystem::path resolveSource(const std::filesystem::path& folder, std::string src) {
    if (src.rfind("file:", 0) == 0) src = src.substr(5);
    const std::filesystem::path p(src);
    return p.is_absolute() ? p : folder / p;
}

/// The attributes each SCXML element may carry.
const std::map<std::string, std::set<std::string>>& knownAttributes() {
    static const std::map<std::string, std::set<std::string>> kAttributes = {
        {"scxml", {"initial", "name", "version", "datamodel", "binding", "exmode"}},
        {"state", {"id", "initial"}},
        {"parallel", {"id"}},
        {"transition", {"event", "cond", "target", "type"}},
        {"initial", {}},
        {"final", {"id"}},
        {"onentry", {}},
        {"onexit", {}},
        {"history", {"id", "type"}},
        {"raise", {"event"}},
        {"if", {"cond"}},
        {"elseif", {"cond"}},
        {"else", {}},
        {"foreach", {"array", "item", "index"}},
        {"log", {"label", "expr"}},
        {"datamodel", {}},
        {"data", {"id", "src", "expr"}},
        {"assign", {"location", "expr"}},
        {"donedata", {}},
        {"content", {"expr"}},
        {"param", {"name", "expr", "location"}},
        {"script", {"src"}},
        {"send",
         {"event", "eventexpr", "target", "targetexpr", "type", "typeexpr", "id", "idlocation",
          "delay", "delayexpr", "namelist"}},
        {"cancel", {"sendid", "sendidexpr"}},
        {"invoke",
         {"type", "typeexpr", "src", "srcexpr", "id", "idlocation", "namelist", "autoforward"}},
        {"finalize", {}},
    };
    return kAttributes;
}

class Loader {
public:
    Loader(const std::string& file, std::filesystem::path folder,
           const std::vector<std::size_t>& lineStarts, std::vector<Diagnostic>& errors)
        : file_(file), folder_(std::move(folder)), lineStarts_(lineStarts), errors_(errors) {}

    std::shared_ptr<Model> build(const pugi::xml_node& root, const Namespaces& outer) {
        auto model = std::make_shared<Model>();
        m_ = model.get();
        m_->file = file_;
        m_->folder = folder_;
        const Namespaces ns = namespacesAt(root, outer);
        if (elementName(root, ns) != "scxml") {
            error(root,
                  "the root element must be <scxml> in namespace " + std::string(kScxmlNamespace));
            return model;
        }
        checkAttributes(root, "scxml");
        m_->name = root.attribute("name").value();
        if (m_->name.empty()) m_->name = std::filesystem::path(file_).stem().string();
        const std::string dm = root.attribute("datamodel").value();
        if (!dm.empty() && dm != "ecmascript" && dm != "null")
            error(root, "unknown datamodel '" + dm + "' (ecmascript or null)");
        if (!dm.empty()) m_->dataModel = dm;
        const std::string binding = root.attribute("binding").value();
        if (!binding.empty() && binding != "early" && binding != "late")
            error(root, "binding must be 'early' or 'late', not '" + binding + "'");
        m_->lateBinding = binding == "late";
        State top;
        top.kind = StateKind::Root;
        top.id = "";
        top.where = where(root);
        m_->states.push_back(std::move(top));
        buildChildren(0, root, ns, "scxml");
        resolve();
        m_->ids = ids_;
        return model;
    }

private:
    struct PendingTargets {
        int transition;
        std::string targets;
        SourceLocation where;
        int mustDescendFrom;  ///< initial attribute: its state; else -1
    };

    /// Counts one level of nesting while it lives; past kMaxDepth the
    /// element is refused (once) and not descended into.
    class DepthGuard {
    public:
        DepthGuard(Loader& loader, const pugi::xml_node& node) : loader_(loader) {
            if (++loader_.depth_ > kMaxDepth && !loader_.tooDeepReported_) {
                loader_.tooDeepReported_ = true;
                loader_.error(node, "elements nest deeper than " + std::to_string(kMaxDepth));
            }
        }
        ~DepthGuard() { --loader_.depth_; }
        DepthGuard(const DepthGuard&) = delete;
        DepthGuard& operator=(const DepthGuard&) = delete;
        bool tooDeep() const { return loader_.depth_ > kMaxDepth; }

    private:
        Loader& loader_;
    };

    int lineOf(const pugi::xml_node& node) const {
        const std::ptrdiff_t offset = node.offset_debug();
        if (offset < 0) return 0;
        const auto it = std::upper_bound(lineStarts_.begin(), lineStarts_.end(),
                                         static_cast<std::size_t>(offset));
        return static_cast<int>(it - lineStarts_.begin());
    }
    SourceLocation where(const pugi::xml_node& node) const { return {file_, lineOf(node)}; }
    void error(const pugi::xml_node& node, const std::string& message) {
        errors_.push_back({where(node), message});
    }

    /// The SCXML name of an element, or "" when it is in another namespace.
    static std::string elementName(const pugi::xml_node& node, const Namespaces& ns) {
        const std::string name = node.name();
        const auto colon = name.find(':');
        if (colon == std::string::npos) return ns.defaultUri == kScxmlNamespace ? name : "";
        const auto p = ns.prefixes.find(name.substr(0, colon));
        if (p == ns.prefixes.end() || p->second != kScxmlNamespace) return "";
        return name.substr(colon + 1);
    }

    void checkAttributes(const pugi::xml_node& node, const std::string& element) {
        const auto known = knownAttributes().find(element);
        for (const pugi::xml_attribute& a : node.attributes()) {
            const std::string name = a.name();
            if (name == "xmlns" || name.find(':') != std::string::npos) continue;  // foreign
            if (known == knownAttributes().end() || !known->second.count(name))
                error(node, "unknown attribute '" + name + "' on <" + element + ">");
        }
    }

    /// Both of two exclusive attributes given.
    void exclusive(const pugi::xml_node& node, const char* a, const char* b) {
        if (node.attribute(a) && node.attribute(b))
            error(node, std::string("<") + node.name() + "> may have '" + a + "' or '" + b +
                            "', not both");
    }

    Expr exprOf(const pugi::xml_node& node, const char* attribute) {
        const pugi::xml_attribute a = node.attribute(attribute);
        if (!a) return {};
        checkVocabulary(node, a.value(), std::string_view(attribute) == "cond");
        return {a.value(), where(node)};
    }

    /// Every call to a CLIENT_ or DB_ name must be a word of the vocabulary
    /// (vocabulary.h), and a cond may only call guards.
    void checkVocabulary(const pugi::xml_node& node, const std::string& code, bool isCond) {
        static const std::regex kCall(
            R"((?:^|[^A-Za-z0-9_$.])((?:CLIENT|DB)_[A-Za-z0-9_$]*)\s*\()");
        for (auto it = std::sregex_iterator(code.begin(), code.end(), kCall);
             it != std::sregex_iterator(); ++it) {
            const std::string name = (*it)[1].str();
            const Word* word = findWord(name);
            if (!word) {
                error(node, std::string("unknown ") + (isCond ? "guard" : "command or guard") +
                                " '" + name + "'" +
                                suggestion(name, isCond ? Words::Guards : Words::All));
            } else if (isCond && word->isCommand()) {
                error(node, "'" + name +
                                "' is a command, not a guard: commands go in executable content");
            }
        }
    }

    enum class Words : std::uint8_t { All, Guards, Commands };
    static std::string suggestion(const std::string& name, Words among) {
        std::vector<std::string> names;
        for (const Word& w : vocabulary())
            if (among == Words::All || (among == Words::Commands) == w.isCommand())
                names.push_back(w.name);
        const auto close = closestSpelling(name, names);
        return close ? " (did you mean '" + *close + "'?)" : "";
    }

    static std::string textOf(const pugi::xml_node& node) {
        std::string text;
        for (const pugi::xml_node& c : node.children())
            if (c.type() == pugi::node_pcdata || c.type() == pugi::node_cdata) text += c.value();
        return text;
    }

    static bool hasElementChildren(const pugi::xml_node& node) {
        for (const pugi::xml_node& c : node.children())
            if (c.type() == pugi::node_element) return true;
        return false;
    }

    Content inlineContent(const pugi::xml_node& node) {
        Content c;
        c.present = true;
        if (hasElementChildren(node)) {
            std::ostringstream out;
            for (const pugi::xml_node& child : node.children())
                child.print(out, "", pugi::format_raw);
            c.text = out.str();
            c.markup = true;
        } else {
            c.text = textOf(node);
        }
        return c;
    }

    Content contentOf(const pugi::xml_node& node) {
        checkAttributes(node, "content");
        Content c;
        if (node.attribute("expr")) {
            if (hasElementChildren(node) || !textOf(node).empty())
                error(node, "<content> may have 'expr' or a body, not both");
            c.present = true;
            c.expr = exprOf(node, "expr");
            return c;
        }
        return inlineContent(node);
    }

    Param paramOf(const pugi::xml_node& node) {
        checkAttributes(node, "param");
        exclusive(node, "expr", "location");
        Param p;
        p.name = node.attribute("name").value();
        if (p.name.empty()) error(node, "<param> needs a 'name'");
        p.expr = exprOf(node, "expr");
        p.location = exprOf(node, "location");
        p.where = where(node);
        return p;
    }

    std::vector<Expr> namelistOf(const pugi::xml_node& node) {
        std::vector<Expr> names;
        for (const std::string& n : splitWords(node.attribute("namelist").value()))
            names.push_back({n, where(node)});
        return names;
    }

    int addState(int parent, StateKind kind, const pugi::xml_node& node) {
        State s;
        s.kind = kind;
        s.parent = parent;
        s.depth = m_->states[parent].depth + 1;
        s.where = where(node);
        s.id = node.attribute("id").value();
        const int index = static_cast<int>(m_->states.size());
        if (s.id.empty()) s.id = "__state" + std::to_string(index);
        if (!ids_.emplace(s.id, index).second) error(node, "duplicate state id '" + s.id + "'");
        m_->states.push_back(std::move(s));
        if (kind == StateKind::History)
            m_->states[parent].history.push_back(index);
        else
            m_->states[parent].children.push_back(index);
        return index;
    }

    int addTransition(int source, const pugi::xml_node& node, const Namespaces& ns,
                      int mustDescendFrom) {
        checkAttributes(node, "transition");
        Transition t;
        t.source = source;
        t.where = where(node);
        t.events = splitWords(node.attribute("event").value());
        if (node.attribute("event") && t.events.empty())
            error(node, "<transition> has an empty 'event'");
        t.cond = exprOf(node, "cond");
        const std::string type = node.attribute("type").value();
        if (!type.empty() && type != "internal" && type != "external")
            error(node, "transition type must be 'internal' or 'external', not '" + type + "'");
        t.internal = type == "internal";
        t.body = blockOf(node, ns, "transition");
        const int index = static_cast<int>(m_->transitions.size());
        m_->transitions.push_back(std::move(t));
        if (node.attribute("target"))
            pending_.push_back(
                {index, node.attribute("target").value(), where(node), mustDescendFrom});
        return index;
    }

    void buildChildren(int state, const pugi::xml_node& node, const Namespaces& outer,
                       const std::string& element) {
        static const std::map<std::string, std::set<std::string>> kChildren = {
            {"scxml", {"state", "parallel", "final", "datamodel", "script"}},
            {"state",
             {"onentry", "onexit", "transition", "initial", "state", "parallel", "final", "history",
              "datamodel", "invoke"}},
            {"parallel",
             {"onentry", "onexit", "transition", "state", "parallel", "history", "datamodel",
              "invoke"}},
            {"final", {"onentry", "onexit", "donedata"}},
            {"history", {"transition"}},
        };
        const std::set<std::string>& allowed = kChildren.at(element);
        const DepthGuard depth(*this, node);
        if (depth.tooDeep()) return;
        pugi::xml_node initialChild;
        for (const pugi::xml_node& child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            const Namespaces ns = namespacesAt(child, outer);
            const std::string name = elementName(child, ns);
            if (name.empty()) continue;  // another namespace: an editor's layout data
            if (!allowed.count(name)) {
                const bool known = knownAttributes().count(name) > 0;
                error(child, known ? "<" + name + "> is not allowed in <" + element + ">"
                                   : "unknown element <" + name + ">");
                continue;
            }
            if (name == "state" || name == "parallel" || name == "final" || name == "history") {
                checkAttributes(child, name);
                const StateKind kind = name == "state"      ? StateKind::State
                                       : name == "parallel" ? StateKind::Parallel
                                       : name == "final"    ? StateKind::Final
                                                            : StateKind::History;
                const int s = addState(state, kind, child);
                if (kind == StateKind::History) {
                    buildHistory(s, child, ns);
                } else {
                    buildChildren(s, child, ns, name);
                }
            } else if (name == "transition") {
                const int t = addTransition(state, child, ns, -1);
                m_->states[state].transitions.push_back(t);
                if (element == "history") m_->states[state].initial = t;
            } else if (name == "onentry" || name == "onexit") {
                checkAttributes(child, name);
                Block b = blockOf(child, ns, name);
                (name == "onentry" ? m_->states[state].onentry : m_->states[state].onexit)
                    .push_back(std::move(b));
            } else if (name == "initial") {
                checkAttributes(child, name);
                if (initialChild) error(child, "more than one <initial>");
                initialChild = child;
                buildInitial(state, child, ns);
            } else if (name == "datamodel") {
                checkAttributes(child, name);
                buildDataModel(state, child, ns);
            } else if (name == "invoke") {
                m_->states[state].invokes.push_back(invokeOf(child, ns));
            } else if (name == "donedata") {
                buildDoneData(state, child, ns);
            } else if (name == "script") {
                m_->script.push_back(actionOf(child, ns, "script"));
            }
        }
        State& s = m_->states[state];
        if (node.attribute("initial") && initialChild)
            error(node, "<" + element + "> has both an 'initial' attribute and <initial>");
        if (node.attribute("initial") && (element == "state" || element == "scxml")) {
            Transition t;
            t.source = state;
            t.where = where(node);
            const int index = static_cast<int>(m_->transitions.size());
            m_->transitions.push_back(std::move(t));
            m_->states[state].initial = index;
            pending_.push_back({index, node.attribute("initial").value(), where(node), state});
        } else if (s.initial < 0 && !s.children.empty() &&
                   (element == "state" || element == "scxml")) {
            Transition t;  // the first child in document order
            t.source = state;
            t.targets.push_back(s.children.front());
            m_->transitions.push_back(std::move(t));
            m_->states[state].initial = static_cast<int>(m_->transitions.size()) - 1;
        }
        if (element == "scxml" && s.children.empty())
            error(node, "<scxml> needs at least one state");
    }

    void buildInitial(int state, const pugi::xml_node& node, const Namespaces& outer) {
        int transitions = 0;
        for (const pugi::xml_node& child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            const Namespaces ns = namespacesAt(child, outer);
            const std::string name = elementName(child, ns);
            if (name.empty()) continue;
            if (name != "transition") {
                error(child, "<" + name + "> is not allowed in <initial>");
                continue;
            }
            if (child.attribute("event") || child.attribute("cond"))
                error(child, "the transition of <initial> has no event or cond");
            m_->states[state].initial = addTransition(state, child, ns, state);
            ++transitions;
        }
        if (transitions != 1) error(node, "<initial> needs exactly one <transition>");
    }

    void buildHistory(int state, const pugi::xml_node& node, const Namespaces& ns) {
        const std::string type = node.attribute("type").value();
        if (!type.empty() && type != "shallow" && type != "deep")
            error(node, "history type must be 'shallow' or 'deep', not '" + type + "'");
        m_->states[state].deepHistory = type == "deep";
        buildChildren(state, node, ns, "history");
        if (m_->states[state].initial < 0)
            error(node, "<history> needs a <transition> (its default)");
    }

    void buildDataModel(int state, const pugi::xml_node& node, const Namespaces& outer) {
        for (const pugi::xml_node& child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            const Namespaces ns = namespacesAt(child, outer);
            const std::string name = elementName(child, ns);
            if (name.empty()) continue;
            if (name != "data") {
                error(child, "<" + name + "> is not allowed in <datamodel>");
                continue;
            }
            checkAttributes(child, "data");
            Data d;
            d.id = child.attribute("id").value();
            d.where = where(child);
            if (d.id.empty()) error(child, "<data> needs an 'id'");
            d.expr = exprOf(child, "expr");
            const bool hasBody = hasElementChildren(child) || !textOf(child).empty();
            if ((child.attribute("expr") ? 1 : 0) + (child.attribute("src") ? 1 : 0) +
                    (hasBody ? 1 : 0) >
                1)
                error(child, "<data> may have one of 'expr', 'src' or a body");
            if (child.attribute("src")) {
                d.hasSrc = true;
                d.srcMissing =
                    !readFile(resolveSource(folder_, child.attribute("src").value()), d.srcText);
            }
            if (hasBody) d.inlineValue = inlineContent(child);
            m_->states[state].data.push_back(std::move(d));
        }
    }

    void buildDoneData(int state, const pugi::xml_node& node, const Namespaces& outer) {
        checkAttributes(node, "donedata");
        State& s = m_->states[state];
        s.hasDoneData = true;
        for (const pugi::xml_node& child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            const Namespaces ns = namespacesAt(child, outer);
            const std::string name = elementName(child, ns);
            if (name == "content") {
                m_->states[state].doneContent = contentOf(child);
            } else if (name == "param") {
                m_->states[state].doneParams.push_back(paramOf(child));
            } else if (!name.empty()) {
                error(child, "<" + name + "> is not allowed in <donedata>");
            }
        }
        if (s.doneContent.present && !s.doneParams.empty())
            error(node, "<donedata> has <content> or <param>, not both");
    }

    Invoke invokeOf(const pugi::xml_node& node, const Namespaces& outer) {
        checkAttributes(node, "invoke");
        exclusive(node, "type", "typeexpr");
        exclusive(node, "src", "srcexpr");
        exclusive(node, "id", "idlocation");
        Invoke inv;
        inv.where = where(node);
        inv.type = node.attribute("type").value();
        inv.typeexpr = exprOf(node, "typeexpr");
        inv.src = node.attribute("src").value();
        inv.srcexpr = exprOf(node, "srcexpr");
        inv.id = node.attribute("id").value();
        inv.idlocation = exprOf(node, "idlocation");
        inv.namelist = namelistOf(node);
        const std::string af = node.attribute("autoforward").value();
        if (!af.empty() && af != "true" && af != "false")
            error(node, "autoforward must be 'true' or 'false'");
        inv.autoforward = af == "true";
        for (const pugi::xml_node& child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            const Namespaces ns = namespacesAt(child, outer);
            const std::string name = elementName(child, ns);
            if (name == "content") {
                inv.content = contentOf(child);
                for (const pugi::xml_node& sub : child.children()) {
                    if (sub.type() != pugi::node_element) continue;
                    const Namespaces subNs = namespacesAt(sub, ns);
                    if (elementName(sub, subNs) != "scxml") continue;
                    Loader inner(file_, folder_, lineStarts_, errors_);
                    inv.inlineChart = inner.build(sub, ns);
                }
            } else if (name == "param") {
                inv.params.push_back(paramOf(child));
            } else if (name == "finalize") {
                checkAttributes(child, "finalize");
                inv.finalize = blockOf(child, ns, "finalize");
            } else if (!name.empty()) {
                error(child, "<" + name + "> is not allowed in <invoke>");
            }
        }
        if (inv.content.present && (node.attribute("src") || node.attribute("srcexpr")))
            error(node, "<invoke> has 'src'/'srcexpr' or <content>, not both");
        return inv;
    }

    Block blockOf(const pugi::xml_node& node, const Namespaces& outer, const std::string& parent) {
        Block block;
        const DepthGuard depth(*this, node);
        if (depth.tooDeep()) return block;
        for (const pugi::xml_node& child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            const Namespaces ns = namespacesAt(child, outer);
            const std::string name = elementName(child, ns);
            if (name.empty()) continue;
            if ((name == "elseif" || name == "else") && parent == "if") continue;  // ifOf
            block.push_back(actionOf(child, ns, parent));
        }
        return block;
    }

    Action actionOf(const pugi::xml_node& node, const Namespaces& ns, const std::string& parent) {
        static const std::set<std::string> kActions = {"raise",  "if",   "foreach", "log",
                                                       "assign", "send", "cancel",  "script"};
        Action a;
        a.where = where(node);
        const std::string name = elementName(node, ns);
        if (!kActions.count(name)) {
            const bool known = knownAttributes().count(name) > 0;
            error(node, known ? "<" + name + "> is not allowed in <" + parent + ">"
                              : "unknown element <" + name + ">");
            a.kind = Action::Kind::Log;  // inert; the chart is refused anyway
            return a;
        }
        checkAttributes(node, name);
        if (name == "raise") {
            a.kind = Action::Kind::Raise;
            a.event = node.attribute("event").value();
            if (a.event.empty()) error(node, "<raise> needs an 'event'");
        } else if (name == "log") {
            a.kind = Action::Kind::Log;
            a.label = node.attribute("label").value();
            a.expr = exprOf(node, "expr");
        } else if (name == "assign") {
            a.kind = Action::Kind::Assign;
            a.location = exprOf(node, "location");
            if (a.location.empty()) error(node, "<assign> needs a 'location'");
            a.expr = exprOf(node, "expr");
            const bool hasBody = hasElementChildren(node) || !textOf(node).empty();
            if (hasBody && node.attribute("expr"))
                error(node, "<assign> may have 'expr' or a body, not both");
            if (hasBody) a.content = inlineContent(node);
        } else if (name == "script") {
            a.kind = Action::Kind::Script;
            if (node.attribute("src")) {
                std::string text;
                if (!readFile(resolveSource(folder_, node.attribute("src").value()), text))
                    error(node, std::string("cannot read script '") +
                                    node.attribute("src").value() + "'");
                a.expr = {text, where(node)};
            } else {
                a.expr = {textOf(node), where(node)};
            }
            checkVocabulary(node, a.expr.text, false);
        } else if (name == "cancel") {
            a.kind = Action::Kind::Cancel;
            exclusive(node, "sendid", "sendidexpr");
            a.sendid = node.attribute("sendid").value();
            a.sendidexpr = exprOf(node, "sendidexpr");
            if (!node.attribute("sendid") && !node.attribute("sendidexpr"))
                error(node, "<cancel> needs 'sendid' or 'sendidexpr'");
        } else if (name == "foreach") {
            a.kind = Action::Kind::Foreach;
            a.array = exprOf(node, "array");
            a.item = exprOf(node, "item");
            a.index = exprOf(node, "index");
            if (a.array.empty() || a.item.empty())
                error(node, "<foreach> needs 'array' and 'item'");
            a.body = blockOf(node, ns, "foreach");
        } else if (name == "if") {
            ifOf(node, ns, a);
        } else if (name == "send") {
            sendOf(node, ns, a);
        }
        return a;
    }

    void ifOf(const pugi::xml_node& node, const Namespaces& outer, Action& a) {
        a.kind = Action::Kind::If;
        if (!node.attribute("cond")) error(node, "<if> needs a 'cond'");
        a.branches.push_back({exprOf(node, "cond"), {}});
        bool sawElse = false;
        for (const pugi::xml_node& child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            const Namespaces ns = namespacesAt(child, outer);
            const std::string name = elementName(child, ns);
            if (name.empty()) continue;
            if (name == "elseif" || name == "else") {
                checkAttributes(child, name);
                if (sawElse) error(child, "<" + name + "> after <else>");
                sawElse = name == "else";
                if (name == "elseif" && !child.attribute("cond"))
                    error(child, "<elseif> needs a 'cond'");
                a.branches.push_back(
                    {name == "else" ? Expr{"true", where(child)} : exprOf(child, "cond"), {}});
                continue;
            }
            a.branches.back().body.push_back(actionOf(child, ns, "if"));
        }
    }

    void sendOf(const pugi::xml_node& node, const Namespaces& outer, Action& a) {
        a.kind = Action::Kind::Send;
        exclusive(node, "event", "eventexpr");
        exclusive(node, "target", "targetexpr");
        exclusive(node, "type", "typeexpr");
        exclusive(node, "id", "idlocation");
        exclusive(node, "delay", "delayexpr");
        a.event = node.attribute("event").value();
        a.eventexpr = exprOf(node, "eventexpr");
        a.target = node.attribute("target").value();
        a.targetexpr = exprOf(node, "targetexpr");
        a.type = node.attribute("type").value();
        a.typeexpr = exprOf(node, "typeexpr");
        a.id = node.attribute("id").value();
        a.idlocation = exprOf(node, "idlocation");
        a.delay = node.attribute("delay").value();
        a.delayexpr = exprOf(node, "delayexpr");
        a.namelist = namelistOf(node);
        for (const pugi::xml_node& child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            const Namespaces ns = namespacesAt(child, outer);
            const std::string name = elementName(child, ns);
            if (name == "content") {
                a.content = contentOf(child);
            } else if (name == "param") {
                a.params.push_back(paramOf(child));
            } else if (!name.empty()) {
                error(child, "<" + name + "> is not allowed in <send>");
            }
        }
        if (a.content.present && (!a.params.empty() || !a.namelist.empty()))
            error(node, "<send> has <content> or 'namelist'/<param>, not both");
        if (a.type == kDeviceProcessor && !a.event.empty()) {
            const Word* word = findWord(a.event);
            if (!word || !word->isCommand())
                error(node, "the device I/O processor takes commands; '" + a.event +
                                "' is not one" +
                                (word ? "" : suggestion(a.event, Words::Commands)));
        }
        if (!a.content.present && a.params.empty() && a.namelist.empty() &&
            !node.attribute("event") && !node.attribute("eventexpr"))
            error(node, "<send> needs 'event', 'eventexpr' or <content>");
    }

    bool descends(int s, int ancestor) const {
        for (int p = m_->states[s].parent; p >= 0; p = m_->states[p].parent)
            if (p == ancestor) return true;
        return false;
    }

    void resolve() {
        for (const PendingTargets& p : pending_) {
            Transition& t = m_->transitions[p.transition];
            const std::vector<std::string> ids = splitWords(p.targets);
            if (ids.empty()) errors_.push_back({p.where, "empty target"});
            for (const std::string& id : ids) {
                const auto it = ids_.find(id);
                if (it == ids_.end()) {
                    errors_.push_back({p.where, "unknown target state '" + id + "'"});
                    continue;
                }
                if (p.mustDescendFrom >= 0 && !descends(it->second, p.mustDescendFrom)) {
                    errors_.push_back({p.where, "initial state '" + id + "' is not inside '" +
                                                    m_->states[p.mustDescendFrom].id + "'"});
                    continue;
                }
                t.targets.push_back(it->second);
            }
        }
    }

    const std::string& file_;
    std::filesystem::path folder_;
    const std::vector<std::size_t>& lineStarts_;
    std::vector<Diagnostic>& errors_;
    Model* m_ = nullptr;
    std::map<std::string, int> ids_;
    std::vector<PendingTargets> pending_;
    int depth_ = 0;
    bool tooDeepReported_ = false;
};

}  // namespace

std::shared_ptr<const Model> parseModel(std::string_view xml, const std::string& file,
                                        const std::filesystem::path& folder) {
    std::vector<std::size_t> lineStarts{0};
    for (std::size_t i = 0; i < xml.size(); ++i)
        if (xml[i] == '\n') lineStarts.push_back(i + 1);
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed = doc.load_buffer(xml.data(), xml.size());
    std::vector<Diagnostic> errors;
    if (!parsed) {
        const auto it = std::upper_bound(lineStarts.begin(), lineStarts.end(),
                                         static_cast<std::size_t>(parsed.offset));
        errors.push_back({{file, static_cast<int>(it - lineStarts.begin())},
                          std::string("not well-formed XML: ") + parsed.description()});
        throw LoadError(std::move(errors));
    }
    Loader loader(file, folder, lineStarts, errors);
    auto model = loader.build(doc.document_element(), Namespaces{});
    if (!errors.empty()) throw LoadError(std::move(errors));
    return model;
}

}  // namespace detail

const std::string& Chart::name() const { return model_->name; }
const std::string& Chart::file() const { return model_->file; }
const std::string& Chart::dataModel() const { return model_->dataModel; }

std::optional<SourceLocation> Chart::firstInvoke() const {
    for (const auto& s : model_->states)
        if (!s.invokes.empty()) return s.invokes.front().where;
    return std::nullopt;
}

std::vector<std::string> Chart::stateIds() const {
    std::vector<std::string> ids;
    for (std::size_t i = 1; i < model_->states.size(); ++i) ids.push_back(model_->states[i].id);
    return ids;
}

Chart parseChart(std::string_view xml, const std::string& file,
                 const std::filesystem::path& folder) {
    return Chart(detail::parseModel(xml, file, folder));
}

Chart loadChart(const std::filesystem::path& file) {
    std::string text;
    if (!detail::readFile(file, text))
        throw LoadError({{{file.string(), 0}, "cannot read the chart"}});
    return parseChart(text, file.string(), file.parent_path());
}

}  // namespace marq::chart
