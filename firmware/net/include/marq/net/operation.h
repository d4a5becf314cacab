#pragma once
/// \file
/// Operations on the shared state and their results, as plain data: a client
/// builds an Operation, the server applies it and answers with a Result. Both
/// are encoded by wire.h so they can travel over the network and into the
/// journal unchanged. The set of operations is the one of the thesis'
/// Muddleware (chapter 5.4), plus script invocation.

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace marq::net {

enum class OpKind : std::uint8_t {
    GetElement = 0,        ///< XML of the selected elements
    GetElementExists = 1,  ///< "true" or "false"; never NoMatch
    AddElement = 2,        ///< `value` is one element, appended under each target
    AddElements = 3,       ///< `value` is one or more elements, appended under each target
    RemoveElement = 4,     ///< removes the selected elements
    GetAttribute = 5,      ///< values of the selected attributes
    AddAttribute = 6,      ///< adds attribute `name`=`value` to the selected elements
    UpdateAttribute = 7,   ///< sets the selected attributes to `value`, optionally conditional
    RemoveAttribute = 8,   ///< removes the selected attributes
    InvokeScript = 9,      ///< runs the registered script `name` (state_store.h)
};
inline constexpr int kOpKindCount = 10;

/// One operation. Which fields are used depends on `kind`; unused ones stay empty.
struct Operation {
    OpKind kind = OpKind::GetElement;
    /// XPath 1.0 expression selecting the targets (elements or attributes).
    std::string xpath;
    /// Apply to the first selected node in document order only (Muddleware's
    /// "only-first-xpathitem"); otherwise to every selected node.
    bool onlyFirst = false;
    /// AddAttribute: the attribute's name. InvokeScript: the script's name.
    std::string name;
    /// AddElement(s): the XML fragment. AddAttribute, UpdateAttribute: the new value.
    std::string value;
    /// UpdateAttribute: when not empty, the update happens only if every
    /// targeted attribute currently holds one of these values (the locking
    /// primitive); otherwise nothing changes and the status is ConditionFailed.
    std::vector<std::string> expected;

    bool operator==(const Operation&) const = default;
};

enum class Status : std::uint8_t {
    Ok = 0,
    NoMatch = 1,          ///< the XPath selected nothing
    ConditionFailed = 2,  ///< a conditional update found a value not in its list
    InvalidXPath = 3,     ///< the XPath does not compile or is not a node set
    InvalidXml = 4,       ///< the XML fragment (or script) does not parse
    WrongNodeType = 5,    ///< e.g. an element where an attribute was expected
    AttributeExists = 6,  ///< AddAttribute on an element that already has it
    InvalidArgument = 7,  ///< a bad name or value, or an unusable operation
    UnknownScript = 8,    ///< InvokeScript with a name nobody registered
    ScriptError = 9,      ///< a script action failed hard (not merely "false")
};
inline constexpr int kStatusCount = 10;

/// The answer to one operation. Never silent: anything but Ok carries a
/// message naming the problem (the XPath or XML offset, the node, the value).
struct Result {
    Status status = Status::Ok;
    std::string message;
    /// GetElement: XML of each element; GetAttribute: each value;
    /// GetElementExists and boolean script actions: "true" or "false".
    std::vector<std::string> values;
    /// Nodes changed by a modifying operation (0 for queries).
    std::uint32_t affected = 0;

    bool ok() const { return status == Status::Ok; }
    bool operator==(const Result&) const = default;

    static Result failure(Status status, std::string message) {
        return Result{status, std::move(message), {}, 0};
    }
};

/// Whether `kind` may change the document (and so is journaled and triggers watches).
bool isModifying(OpKind kind);
std::string_view opKindName(OpKind kind);    ///< "getElement", ... as in the thesis
std::string_view statusName(Status status);  ///< "Ok", "NoMatch", ...
/// Parses a Muddleware operation name ("updateAttribute"); false if unknown.
bool parseOpKind(std::string_view name, OpKind& kind);

}  // namespace marq::net
