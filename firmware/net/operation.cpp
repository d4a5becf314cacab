#include "marq/net/operation.h"

#include <array>

namespace marq::net {
namespace {

// Indexed by the enum's value; the order is fixed by the wire format.
constexpr std::array<std::string_view, kOpKindCount> kOpNames = {
    "getElement",   "getElementExists", "addElement",      "addElements",     "removeElement",
    "getAttribute", "addAttribute",     "updateAttribute", "removeAttribute", "invokeScript"};
constexpr std::array<std::string_view, kStatusCount> kStatusNames = {"Ok",
                                                                     "NoMatch",
                                                                     "ConditionFailed",
                                                                     "InvalidXPath",
                                                                     "InvalidXml",
                                                                     "WrongNodeType",
                                                                     "AttributeExists",
                                                                     "InvalidArgument",
                                                                     "UnknownScript",
                                                                     "ScriptError"};

}  // namespace

bool isModifying(OpKind kind) {
    switch (kind) {
        case OpKind::AddElement:
        case OpKind::AddElements:
        case OpKind::RemoveElement:
        case OpKind::AddAttribute:
        case OpKind::UpdateAttribute:
        case OpKind::RemoveAttribute: return true;
        // A script may modify; the store decides per script (script.h).
        case OpKind::InvokeScript:
        case OpKind::GetElement:
        case OpKind::GetElementExists:
        case OpKind::GetAttribute: return false;
    }
    return false;
}

std::string_view opKindName(OpKind kind) {
    const auto index = static_cast<std::size_t>(kind);
    return index < kOpNames.size() ? kOpNames[index] : std::string_view("unknown");
}

std::string_view statusName(Status status) {
    const auto index = static_cast<std::size_t>(status);
    return index < kStatusNames.size() ? kStatusNames[index] : std::string_view("unknown");
}

bool parseOpKind(std::string_view name, OpKind& kind) {
    for (std::size_t i = 0; i < kOpNames.size(); ++i) {
        if (kOpNames[i] == name) {
            kind = static_cast<OpKind>(i);
            return true;
        }
    }
    return false;
}

}  // namespace marq::net
