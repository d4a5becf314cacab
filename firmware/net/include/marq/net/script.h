#pragma once
/// \file
/// Muddleware Script (thesis 5.4): small XML programs registered by name and
/// run with one call. Four actions, each yielding true or false and a list of
/// values passed up to its parent:
///
///     <ActionAnd name="checkGameWon">                 true iff every child is true
///       <ActionEqual value="3">                       true iff the child is true and
///         <ActionExecute operation="getAttribute"      all its values equal `value`
///             xpath="/Game/Level/@id"/>
///       </ActionEqual>
///       ...
///     </ActionAnd>
///
/// - ActionAnd / ActionOr: one or more children, evaluated in order and
///   short-circuited (And stops at the first false, Or at the first true), so
///   "lock, then act" is written as ActionAnd(updateAttribute with Expect, ...).
/// - ActionEqual value="v": exactly one child.
/// - ActionExecute operation="<op>" xpath="..." [only-first-xpathitem="true"]
///   [name="..."] [value="..."]: runs one operation (operation.h's names). It
///   is true when the operation returns Ok (for getElementExists: when the
///   element exists), false on NoMatch, ConditionFailed or AttributeExists. For
///   addElement(s) the fragment is `value` or else the element's children; for
///   updateAttribute, child <Expect value="..."/> elements make it conditional.
///
/// Running a script gives Ok when the root action is true (values: the root's
/// values), ConditionFailed when it is false, ScriptError when an action fails
/// hard (e.g. a wrong node type). run() itself leaves the changes made before
/// a false or failing action; StateStore runs each script as one unit and
/// keeps its changes only when it returns Ok, so a script is a small
/// transaction (the thesis leaves this open).

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "marq/net/operation.h"
#include "marq/net/state_document.h"

namespace marq::net {

class Script {
public:
    /// Parses and checks `xml` (InvalidXml if it does not parse, InvalidArgument
    /// naming the element and byte offset if it breaks the dialect, InvalidXPath
    /// if an XPath does not compile). On success fills `script`.
    static Result compile(std::string_view xml, Script& script);

    const std::string& name() const { return name_; }
    /// The XML it was compiled from (what the store persists).
    const std::string& source() const { return source_; }
    /// Whether some action may change the document.
    bool mayModify() const { return mayModify_; }

    /// Runs the script on `doc`; each modifying operation that changed the
    /// document is appended to `applied` (what the journal records).
    Result run(StateDocument& doc, std::vector<Operation>& applied) const;

    struct Action {
        enum class Type { And, Or, Equal, Execute } type = Type::And;
        std::string value;  ///< ActionEqual's comparison value
        Operation op;       ///< ActionExecute's operation
        std::vector<Action> children;
    };

private:
    std::string name_, source_;
    Action root_;
    bool mayModify_ = false;
};

/// Scripts by name. Registering a name again replaces the script.
class ScriptRegistry {
public:
    /// Compiles and registers; the compile error if it fails (nothing registered).
    Result add(std::string_view xml);
    bool remove(std::string_view name);
    /// nullptr when no script has that name.
    const Script* find(std::string_view name) const;
    std::size_t size() const { return scripts_.size(); }
    /// Every registered script, by name.
    std::vector<const Script*> all() const;

private:
    std::map<std::string, Script, std::less<>> scripts_;
};

}  // namespace marq::net
