#pragma once
/// \file
/// The shared state: one schema-less XML document, addressed by XPath 1.0
/// (pugixml's implementation), changed only through Operations. Every
/// operation is atomic on its own: it checks all its targets before it changes
/// any, so a failed operation leaves the document as it was.
///
/// Thread safety: none; the server applies operations from one thread.

#include <pugixml.hpp>
#include <string>
#include <string_view>

#include "marq/net/operation.h"

namespace marq::net {

class StateDocument {
public:
    StateDocument() = default;
    /// Deep copies (the batch rollback copy, snapshots in tests).
    StateDocument(const StateDocument& other);
    StateDocument& operator=(const StateDocument& other);
    StateDocument(StateDocument&&) noexcept = default;
    StateDocument& operator=(StateDocument&&) noexcept = default;
    ~StateDocument() = default;

    /// Replaces the whole document by `xml` (a snapshot, an initial state).
    /// InvalidXml with the byte offset if it does not parse; the document is
    /// then unchanged.
    Result load(std::string_view xml);
    /// The whole document, unindented; load(toXml()) gives the same document.
    std::string toXml() const;

    /// Applies one operation (not InvokeScript: scripts live in StateStore).
    Result apply(const Operation& op);
    /// Applies a read-only operation (getElement, getElementExists,
    /// getAttribute); InvalidArgument for any other.
    Result query(const Operation& op) const;

    // One-call forms of apply(), as Muddleware's single-operation API.
    Result getElement(std::string_view xpath, bool onlyFirst = false) const;
    Result getElementExists(std::string_view xpath) const;
    Result addElement(std::string_view xpath, std::string_view xml, bool onlyFirst = false);
    Result addElements(std::string_view xpath, std::string_view xml, bool onlyFirst = false);
    Result removeElement(std::string_view xpath, bool onlyFirst = false);
    Result getAttribute(std::string_view xpath, bool onlyFirst = false) const;
    Result addAttribute(std::string_view xpath, std::string_view name, std::string_view value,
                        bool onlyFirst = false);
    /// With a non-empty `expected`, updates only if every target currently
    /// holds one of those values; ConditionFailed otherwise.
    Result updateAttribute(std::string_view xpath, std::string_view value,
                           std::vector<std::string> expected = {}, bool onlyFirst = false);
    Result removeAttribute(std::string_view xpath, bool onlyFirst = false);

    /// Read access for watches (watch.h); never use it to modify.
    const pugi::xml_document& dom() const { return doc_; }

private:
    pugi::xml_document doc_;
};

/// Compiles `xpath` into `query`; Ok, or InvalidXPath naming the offset and
/// pugixml's description, also when the expression is not a node set.
Result compileXPath(std::string_view xpath, pugi::xpath_query& query);

/// XML of one node (an element's subtree, or the document's children), unindented.
std::string nodeXml(const pugi::xml_node& node);

/// `text` with & < > " ' escaped, for attribute values in XML fragments.
std::string xmlEscaped(std::string_view text);

}  // namespace marq::net
