#include "marq/net/state_document.h"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

namespace marq::net {
namespace {

struct StringWriter : pugi::xml_writer {
    std::string out;
    void write(const void* data, std::size_t size) override {
        out.append(static_cast<const char*>(data), size);
    }
};

// pugixml writes any name it is given, so a bad one would only show up when
// the snapshot fails to load. Check the XML Name production here (ASCII part;
// bytes >= 0x80 are accepted as UTF-8 name characters).
bool validName(std::string_view name) {
    if (name.empty()) return false;
    for (std::size_t i = 0; i < name.size(); ++i) {
        const auto c = static_cast<unsigned char>(name[i]);
        const bool start =
            (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' || c >= 0x80;
        const bool rest = (c >= '0' && c <= '9') || c == '-' || c == '.';
        if (!start && !(i > 0 && rest)) return false;
    }
    return true;
}

// XML 1.0 cannot carry control characters other than tab, newline and
// carriage return (not even escaped), and a NUL would cut pugixml's C string.
bool validValue(std::string_view value, std::string& why) {
    for (std::size_t i = 0; i < value.size(); ++i) {
        const auto c = static_cast<unsigned char>(value[i]);
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
            why = "value has control character " + std::to_string(c) + " at byte " +
                  std::to_string(i) + ", which XML cannot carry";
            return false;
        }
    }
    return true;
}

std::string describe(const pugi::xpath_node& node) {
    if (node.attribute()) return node.parent().path() + "/@" + node.attribute().name();
    if (node.node().type() == pugi::node_document) return "/";
    return node.node().path();
}

// The targets of `xpath`, in document order, only the first if asked.
Result select(const pugi::xml_document& doc, std::string_view xpath, bool onlyFirst,
              std::vector<pugi::xpath_node>& out) {
    pugi::xpath_query query;
    Result compiled = compileXPath(xpath, query);
    if (!compiled.ok()) return compiled;
    pugi::xpath_node_set set = query.evaluate_node_set(doc);
    set.sort();
    out.assign(set.begin(), set.end());
    if (onlyFirst && out.size() > 1) out.resize(1);
    if (out.empty()) {
        return Result::failure(Status::NoMatch, "XPath " + std::string(xpath) + " selects nothing");
    }
    return {};
}

// Every target must be an element (or, where `allowDocument`, the document node "/").
Result requireElements(const std::vector<pugi::xpath_node>& nodes, std::string_view xpath,
                       bool allowDocument) {
    for (const auto& n : nodes) {
        const auto type = n.node().type();
        if (n.attribute() ||
            !(type == pugi::node_element || (allowDocument && type == pugi::node_document))) {
            return Result::failure(Status::WrongNodeType, "XPath " + std::string(xpath) +
                                                              " selects " + describe(n) +
                                                              ", which is not an element");
        }
    }
    return {};
}

Result requireAttributes(const std::vector<pugi::xpath_node>& nodes, std::string_view xpath) {
    for (const auto& n : nodes) {
        if (!n.attribute()) {
            return Result::failure(Status::WrongNodeType, "XPath " + std::string(xpath) +
                                                              " selects " + describe(n) +
                                                              ", which is not an attribute");
        }
    }
    return {};
}

Result parseFragment(std::string_view xml, bool single, pugi::xml_document& fragment) {
    const pugi::xml_parse_result parsed = fragment.load_buffer(
        xml.data(), xml.size(), pugi::parse_default | pugi::parse_fragment, pugi::encoding_utf8);
    if (!parsed) {
        return Result::failure(
            Status::InvalidXml,
            "XML fragment: byte " + std::to_string(parsed.offset) + ": " + parsed.description());
    }
    std::size_t elements = 0;
    for (const pugi::xml_node child : fragment.children()) {
        if (child.type() != pugi::node_element) {
            return Result::failure(
                Status::InvalidXml,
                "XML fragment: only elements may stand at its top level, found " +
                    std::string(child.type() == pugi::node_pcdata ||
                                        child.type() == pugi::node_cdata
                                    ? "text"
                                    : "a comment or declaration"));
        }
        ++elements;
    }
    if (elements == 0) return Result::failure(Status::InvalidXml, "XML fragment has no element");
    if (single && elements != 1) {
        return Result::failure(Status::InvalidXml,
                               "addElement takes one element, the fragment has " +
                                   std::to_string(elements) + " (use addElements)");
    }
    return {};
}

Result doGetElement(const std::vector<pugi::xpath_node>& nodes) {
    Result result;
    for (const auto& n : nodes) result.values.push_back(nodeXml(n.node()));
    return result;
}

Result doAddElements(const Operation& op, const std::vector<pugi::xpath_node>& targets) {
    pugi::xml_document fragment;
    Result parsed = parseFragment(op.value, op.kind == OpKind::AddElement, fragment);
    if (!parsed.ok()) return parsed;
    const auto count = static_cast<std::size_t>(
        std::distance(fragment.children().begin(), fragment.children().end()));
    for (const auto& t : targets) {
        // One root element keeps the snapshot a well-formed XML document.
        if (t.node().type() == pugi::node_document && (t.node().first_child() || count > 1)) {
            return Result::failure(Status::InvalidArgument,
                                   "the document takes one root element; add under it instead");
        }
    }
    Result result;
    for (const auto& t : targets) {
        for (const pugi::xml_node child : fragment.children()) {
            t.node().append_copy(child);
            ++result.affected;
        }
    }
    return result;
}

Result doRemoveElement(const std::vector<pugi::xpath_node>& targets) {
    Result result;
    // Reverse document order removes descendants before their ancestors, so no
    // handle in `targets` points into a subtree that is already freed.
    for (auto it = targets.rbegin(); it != targets.rend(); ++it) {
        pugi::xml_node node = it->node();
        node.parent().remove_child(node);
        ++result.affected;
    }
    return result;
}

Result doAddAttribute(const Operation& op, const std::vector<pugi::xpath_node>& targets) {
    if (!validName(op.name)) {
        return Result::failure(Status::InvalidArgument,
                               "\"" + op.name + "\" is not a valid attribute name");
    }
    std::string why;
    if (!validValue(op.value, why)) return Result::failure(Status::InvalidArgument, why);
    for (const auto& t : targets) {
        if (t.node().attribute(op.name.c_str())) {
            return Result::failure(Status::AttributeExists,
                                   describe(t) + " already has attribute " + op.name);
        }
    }
    Result result;
    for (const auto& t : targets) {
        t.node().append_attribute(op.name.c_str()).set_value(op.value.data(), op.value.size());
        ++result.affected;
    }
    return result;
}

Result doUpdateAttribute(const Operation& op, const std::vector<pugi::xpath_node>& targets) {
    std::string why;
    if (!validValue(op.value, why)) return Result::failure(Status::InvalidArgument, why);
    if (!op.expected.empty()) {
        for (const auto& t : targets) {
            const std::string_view current = t.attribute().value();
            if (std::find(op.expected.begin(), op.expected.end(), current) == op.expected.end()) {
                std::string list;
                for (const auto& e : op.expected) list += (list.empty() ? "\"" : ", \"") + e + "\"";
                return Result::failure(
                    Status::ConditionFailed,
                    describe(t) + " is \"" + std::string(current) + "\", not one of " + list);
            }
        }
    }
    Result result;
    for (const auto& t : targets) {
        pugi::xml_attribute attr = t.attribute();
        attr.set_value(op.value.data(), op.value.size());
        ++result.affected;
    }
    return result;
}

Result doRemoveAttribute(const std::vector<pugi::xpath_node>& targets) {
    Result result;
    for (const auto& t : targets) {
        pugi::xml_node owner = t.parent();
        owner.remove_attribute(t.attribute());
        ++result.affected;
    }
    return result;
}

}  // namespace

Result compileXPath(std::string_view xpath, pugi::xpath_query& query) {
    const std::string text(xpath);
    if (text.size() != std::strlen(text.c_str())) {
        return Result::failure(Status::InvalidXPath, "XPath contains a NUL byte");
    }
    try {
        query = pugi::xpath_query(text.c_str());
    } catch (const pugi::xpath_exception& e) {
        return Result::failure(Status::InvalidXPath, "XPath " + text + ": offset " +
                                                         std::to_string(e.result().offset) + ": " +
                                                         e.result().description());
    }
    if (query.return_type() != pugi::xpath_type_node_set) {
        return Result::failure(Status::InvalidXPath,
                               "XPath " + text + " yields a value, expected a node set");
    }
    return {};
}

std::string nodeXml(const pugi::xml_node& node) {
    StringWriter writer;
    if (node.type() == pugi::node_document) {
        for (const pugi::xml_node child : node.children()) {
            child.print(writer, "", pugi::format_raw, pugi::encoding_utf8);
        }
    } else {
        node.print(writer, "", pugi::format_raw, pugi::encoding_utf8);
    }
    return std::move(writer.out);
}

StateDocument::StateDocument(const StateDocument& other) { doc_.reset(other.doc_); }

StateDocument& StateDocument::operator=(const StateDocument& other) {
    if (this != &other) doc_.reset(other.doc_);
    return *this;
}

Result StateDocument::load(std::string_view xml) {
    pugi::xml_document fresh;
    const pugi::xml_parse_result parsed =
        fresh.load_buffer(xml.data(), xml.size(), pugi::parse_default, pugi::encoding_utf8);
    // An empty document is a valid state (nothing stored yet).
    if (!parsed && parsed.status != pugi::status_no_document_element) {
        return Result::failure(
            Status::InvalidXml,
            "XML document: byte " + std::to_string(parsed.offset) + ": " + parsed.description());
    }
    doc_ = std::move(fresh);
    return {};
}

std::string StateDocument::toXml() const { return nodeXml(doc_); }

Result StateDocument::query(const Operation& op) const {
    if (isModifying(op.kind) || op.kind == OpKind::InvokeScript) {
        return Result::failure(Status::InvalidArgument,
                               std::string(opKindName(op.kind)) + " is not a query");
    }
    std::vector<pugi::xpath_node> targets;
    Result selected = select(doc_, op.xpath, op.onlyFirst, targets);
    if (op.kind == OpKind::GetElementExists) {
        if (selected.status == Status::NoMatch) return Result{Status::Ok, {}, {"false"}, 0};
        if (selected.ok()) return Result{Status::Ok, {}, {"true"}, 0};
        return selected;
    }
    if (!selected.ok()) return selected;
    if (op.kind == OpKind::GetElement) {
        Result checked = requireElements(targets, op.xpath, true);
        return checked.ok() ? doGetElement(targets) : checked;
    }
    Result checked = requireAttributes(targets, op.xpath);  // GetAttribute
    if (!checked.ok()) return checked;
    Result result;
    for (const auto& t : targets) result.values.emplace_back(t.attribute().value());
    return result;
}

Result StateDocument::apply(const Operation& op) {
    if (op.kind == OpKind::InvokeScript) {
        return Result::failure(Status::InvalidArgument,
                               "invokeScript runs in a StateStore, not on a bare document");
    }
    if (!isModifying(op.kind)) return query(op);
    std::vector<pugi::xpath_node> targets;
    Result selected = select(doc_, op.xpath, op.onlyFirst, targets);
    if (!selected.ok()) return selected;

    Result checked;
    switch (op.kind) {
        case OpKind::AddElement:
        case OpKind::AddElements:
            checked = requireElements(targets, op.xpath, true);
            return checked.ok() ? doAddElements(op, targets) : checked;
        case OpKind::RemoveElement:
            checked = requireElements(targets, op.xpath, false);
            return checked.ok() ? doRemoveElement(targets) : checked;
        case OpKind::AddAttribute:
            checked = requireElements(targets, op.xpath, false);
            return checked.ok() ? doAddAttribute(op, targets) : checked;
        case OpKind::UpdateAttribute:
            checked = requireAttributes(targets, op.xpath);
            return checked.ok() ? doUpdateAttribute(op, targets) : checked;
        case OpKind::RemoveAttribute:
            checked = requireAttributes(targets, op.xpath);
            return checked.ok() ? doRemoveAttribute(targets) : checked;
        case OpKind::GetElement:
        case OpKind::GetElementExists:
        case OpKind::GetAttribute:
        case OpKind::InvokeScript: break;  // handled above
    }
    return Result::failure(Status::InvalidArgument, "unknown operation kind");
}

Result StateDocument::getElement(std::string_view xpath, bool onlyFirst) const {
    return query({OpKind::GetElement, std::string(xpath), onlyFirst, {}, {}, {}});
}
Result StateDocument::getElementExists(std::string_view xpath) const {
    return query({OpKind::GetElementExists, std::string(xpath), false, {}, {}, {}});
}
Result StateDocument::addElement(std::string_view xpath, std::string_view xml, bool onlyFirst) {
    return apply({OpKind::AddElement, std::string(xpath), onlyFirst, {}, std::string(xml), {}});
}
Result StateDocument::addElements(std::string_view xpath, std::string_view xml, bool onlyFirst) {
    return apply({OpKind::AddElements, std::string(xpath), onlyFirst, {}, std::string(xml), {}});
}
Result StateDocument::removeElement(std::string_view xpath, bool onlyFirst) {
    return apply({OpKind::RemoveElement, std::string(xpath), onlyFirst, {}, {}, {}});
}
Result StateDocument::getAttribute(std::string_view xpath, bool onlyFirst) const {
    return query({OpKind::GetAttribute, std::string(xpath), onlyFirst, {}, {}, {}});
}
Result StateDocument::addAttribute(std::string_view xpath, std::string_view name,
                                   std::string_view value, bool onlyFirst) {
    return apply({OpKind::AddAttribute,
                  std::string(xpath),
                  onlyFirst,
                  std::string(name),
                  std::string(value),
                  {}});
}
Result StateDocument::updateAttribute(std::string_view xpath, std::string_view value,
                                      std::vector<std::string> expected, bool onlyFirst) {
    return apply({OpKind::UpdateAttribute,
                  std::string(xpath),
                  onlyFirst,
                  {},
                  std::string(value),
                  std::move(expected)});
}
Result StateDocument::removeAttribute(std::string_view xpath, bool onlyFirst) {
    return apply({OpKind::RemoveAttribute, std::string(xpath), onlyFirst, {}, {}, {}});
}

std::string xmlEscaped(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += c;
        }
    }
    return out;
}

}  // namespace marq::net
