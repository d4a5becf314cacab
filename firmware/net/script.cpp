#include "marq/net/script.h"

#include <utility>

namespace marq::net {
namespace {

using Action = Script::Action;

Result dialectError(const pugi::xml_node& node, const std::string& message) {
    return Result::failure(Status::InvalidArgument, "script: byte " +
                                                        std::to_string(node.offset_debug()) +
                                                        ": <" + node.name() + ">: " + message);
}

bool parseBool(std::string_view text, bool& out) {
    if (text == "true" || text == "1") {
        out = true;
        return true;
    }
    if (text == "false" || text == "0") {
        out = false;
        return true;
    }
    return false;
}

Result compileExecute(const pugi::xml_node& node, Action& action, bool& mayModify) {
    action.type = Action::Type::Execute;
    Operation& op = action.op;
    const pugi::xml_attribute operation = node.attribute("operation");
    if (!operation) return dialectError(node, "needs an 'operation' attribute");
    if (!parseOpKind(operation.value(), op.kind) || op.kind == OpKind::InvokeScript) {
        return dialectError(node, "unknown operation '" + std::string(operation.value()) + "'");
    }
    const pugi::xml_attribute xpath = node.attribute("xpath");
    if (!xpath) return dialectError(node, "needs an 'xpath' attribute");
    op.xpath = xpath.value();
    pugi::xpath_query query;
    Result compiled = compileXPath(op.xpath, query);
    if (!compiled.ok()) {
        compiled.message =
            "script: byte " + std::to_string(node.offset_debug()) + ": " + compiled.message;
        return compiled;
    }
    if (const pugi::xml_attribute first = node.attribute("only-first-xpathitem")) {
        if (!parseBool(first.value(), op.onlyFirst)) {
            return dialectError(node, "only-first-xpathitem must be true or false");
        }
    }
    op.name = node.attribute("name").value();
    const pugi::xml_attribute value = node.attribute("value");
    op.value = value.value();
    for (const pugi::xml_node child : node.children()) {
        if (child.type() != pugi::node_element) continue;
        if (op.kind == OpKind::UpdateAttribute && std::string_view(child.name()) == "Expect") {
            op.expected.emplace_back(child.attribute("value").value());
        } else if ((op.kind == OpKind::AddElement || op.kind == OpKind::AddElements) && !value) {
            op.value += nodeXml(child);
        } else {
            return dialectError(
                child, "unexpected inside ActionExecute " + std::string(opKindName(op.kind)));
        }
    }
    mayModify = mayModify || isModifying(op.kind);
    return {};
}

Result compileAction(const pugi::xml_node& node, Action& action, bool& mayModify) {
    const std::string_view tag = node.name();
    if (tag == "ActionExecute") return compileExecute(node, action, mayModify);
    if (tag == "ActionAnd") {
        action.type = Action::Type::And;
    } else if (tag == "ActionOr") {
        action.type = Action::Type::Or;
    } else if (tag == "ActionEqual") {
        action.type = Action::Type::Equal;
        const pugi::xml_attribute value = node.attribute("value");
        if (!value) return dialectError(node, "needs a 'value' attribute");
        action.value = value.value();
    } else {
        return dialectError(node,
                            "unknown action (ActionAnd, ActionOr, ActionEqual, ActionExecute)");
    }
    for (const pugi::xml_node child : node.children()) {
        if (child.type() != pugi::node_element) continue;
        Action& sub = action.children.emplace_back();
        Result compiled = compileAction(child, sub, mayModify);
        if (!compiled.ok()) return compiled;
    }
    if (action.children.empty()) return dialectError(node, "needs at least one child action");
    if (action.type == Action::Type::Equal && action.children.size() != 1) {
        return dialectError(node, "takes exactly one child action");
    }
    return {};
}

struct Outcome {
    bool truth = false;
    std::vector<std::string> values;
};

// Evaluates one action; returns false (and fills `error`) only on a hard error.
bool evaluate(const Action& action, StateDocument& doc, std::vector<Operation>& applied,
              Outcome& out, Result& error) {
    switch (action.type) {
        case Action::Type::Execute: {
            Result r = doc.apply(action.op);
            if (r.ok()) {
                if (isModifying(action.op.kind) && r.affected > 0) applied.push_back(action.op);
                out.truth = action.op.kind != OpKind::GetElementExists || r.values.at(0) == "true";
                out.values = std::move(r.values);
                return true;
            }
            if (r.status == Status::NoMatch || r.status == Status::ConditionFailed ||
                r.status == Status::AttributeExists) {
                out.truth = false;
                return true;
            }
            error = Result::failure(Status::ScriptError, std::string(opKindName(action.op.kind)) +
                                                             " failed: " + r.message);
            return false;
        }
        case Action::Type::Equal: {
            Outcome sub;
            if (!evaluate(action.children.front(), doc, applied, sub, error)) return false;
            out.truth = sub.truth && !sub.values.empty();
            for (const auto& v : sub.values) out.truth = out.truth && v == action.value;
            break;
        }
        case Action::Type::And:
        case Action::Type::Or: {
            const bool isAnd = action.type == Action::Type::And;
            out.truth = isAnd;
            for (const Action& child : action.children) {
                Outcome sub;
                if (!evaluate(child, doc, applied, sub, error)) return false;
                if (sub.truth != isAnd) {  // And met a false, Or met a true: decided
                    out.truth = !isAnd;
                    break;
                }
            }
            break;
        }
    }
    out.values = {out.truth ? "true" : "false"};
    return true;
}

}  // namespace

Result Script::compile(std::string_view xml, Script& script) {
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed =
        doc.load_buffer(xml.data(), xml.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!parsed) {
        return Result::failure(Status::InvalidXml, "script: byte " + std::to_string(parsed.offset) +
                                                       ": " + parsed.description());
    }
    const pugi::xml_node root = doc.document_element();
    if (!root) return Result::failure(Status::InvalidXml, "script has no element");
    const pugi::xml_attribute name = root.attribute("name");
    if (!name || name.value()[0] == '\0') return dialectError(root, "needs a 'name' attribute");
    Script compiled;
    compiled.name_ = name.value();
    compiled.source_ = xml;
    Result result = compileAction(root, compiled.root_, compiled.mayModify_);
    if (!result.ok()) return result;
    script = std::move(compiled);
    return {};
}

Result Script::run(StateDocument& doc, std::vector<Operation>& applied) const {
    Outcome out;
    Result error;
    const std::size_t before = applied.size();
    if (!evaluate(root_, doc, applied, out, error)) {
        error.message = "script " + name_ + ": " + error.message;
        return error;
    }
    if (!out.truth) {
        return Result::failure(Status::ConditionFailed, "script " + name_ + " evaluated to false");
    }
    return Result{
        Status::Ok, {}, std::move(out.values), static_cast<std::uint32_t>(applied.size() - before)};
}

Result ScriptRegistry::add(std::string_view xml) {
    Script script;
    Result compiled = Script::compile(xml, script);
    if (!compiled.ok()) return compiled;
    std::string name = script.name();
    scripts_.insert_or_assign(std::move(name), std::move(script));
    return {};
}

bool ScriptRegistry::remove(std::string_view name) {
    const auto it = scripts_.find(name);
    if (it == scripts_.end()) return false;
    scripts_.erase(it);
    return true;
}

std::vector<const Script*> ScriptRegistry::all() const {
    std::vector<const Script*> out;
    out.reserve(scripts_.size());
    for (const auto& entry : scripts_) out.push_back(&entry.second);
    return out;
}

const Script* ScriptRegistry::find(std::string_view name) const {
    const auto it = scripts_.find(name);
    return it == scripts_.end() ? nullptr : &it->second;
}

}  // namespace marq::net
