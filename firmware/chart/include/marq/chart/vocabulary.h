#pragma once
/// \file
/// The thesis' hotspot vocabulary (Tables 6.1 and 6.2, chapter 6.2),
/// available to every chart:
///
/// - **Commands** (`CLIENT_ShowDialog`, ..., `DB_ValueSet`) are executable
///   content: a call in a `<script>` or an expression
///   (`CLIENT_ShowDialog('Intro', 'intro.ogg')`), or a `<send>` to the device
///   I/O processor (`<send type="marq:device" event="CLIENT_StartAudio">`
///   with `<param name="audio" expr="'right.ogg'"/>`), which the null data
///   model can use too.
/// - **Guards** are events or data model functions. `CLIENT_` guards are
///   what the device answers (`CLIENT_Action`, `CLIENT_AudioFinished`,
///   `CLIENT_TimerFinished`): events of that name, and functions that are
///   true while such an event with that name is being processed
///   (`cond="CLIENT_Action('yes')"`). `DB_` guards are functions that ask
///   the shared state (`cond="DB_InventoryFull()"`).
///
/// The loader checks every call to a `CLIENT_` or `DB_` name: one that is
/// not in the vocabulary, a command in a `cond`, and a device `<send>` of
/// anything but a command are load errors with file:line.
///
/// Commands and `DB_` guards go to the Runtime's Vocabulary (set by its
/// owner: the game server maps them onto the shared state, docs/hotspots.md);
/// without one they are error.execution.
///
/// Thread safety: the tables are immutable. Allocation: none after start.

#include <string>
#include <string_view>
#include <vector>

#include "marq/chart/data_model.h"

namespace marq::chart {

/// The type URI of the device I/O processor for `<send>`.
inline constexpr std::string_view kDeviceProcessor = "marq:device";

struct Word {
    enum class Kind : std::uint8_t { Command, Guard };
    std::string name;
    Kind kind = Kind::Command;
    /// The argument names, in call order: positional arguments are given
    /// to the Vocabulary as a JSON object under these names.
    std::vector<std::string> params;
    /// The last parameter takes every remaining argument as an array
    /// (CLIENT_ActivateTools(TOOL1, TOOL2, ...)).
    bool variadic = false;
    /// What it does (Tables 6.1/6.2), for docs and `marq chart vocabulary`.
    std::string meaning;

    bool isCommand() const { return kind == Kind::Command; }
    /// A guard the device answers with an event of this name.
    bool isEventGuard() const { return kind == Kind::Guard && name.rfind("CLIENT_", 0) == 0; }
};

/// Every command and guard, commands first, in the thesis' order.
const std::vector<Word>& vocabulary();
/// nullptr when `name` is not in the vocabulary.
const Word* findWord(std::string_view name);
/// Whether `name` is in the vocabulary's namespace (CLIENT_ or DB_).
bool isVocabularyName(std::string_view name);
/// Positional arguments (a JSON array) as the word's named arguments;
/// missing ones are absent, extra ones are an ExecutionError naming `where`.
Json namedArguments(const Word& word, const Json& positional, const SourceLocation& where);

/// One call of a command or DB_ guard, as the Runtime hands it over.
struct Call {
    /// The session's _name (the game server names an instance
    /// "TEAM/HOTSPOT", a venue controller "venue/ID").
    const std::string& session;
    const Word& word;
    /// Named arguments (an object).
    const Json& args;
    /// Where the call is in the chart.
    const SourceLocation& where;
};

/// What a Runtime's owner does with commands and DB_ guards.
class Vocabulary {
public:
    virtual ~Vocabulary() = default;
    /// Carries out a command; throws ExecutionError (with call.where) when
    /// it cannot, which becomes error.execution in the chart.
    virtual void command(const Call& call) = 0;
    /// Answers a DB_ guard; throws ExecutionError as command().
    virtual bool guard(const Call& call) = 0;
};

}  // namespace marq::chart
