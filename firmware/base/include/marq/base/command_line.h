#pragma once
/// \file
/// The command line of every marq program: marq and its commands, marqd,
/// marq-stated and marq-exhibitd parse theirs with ArgParser, so all of them
/// read and fail alike:
///
/// - long options `--name VALUE`, `--name=VALUE` and flags `--name`; a
///   one-letter short form `-n VALUE` / `-nVALUE` / `-n` where declared;
///   `-h`/`--help` and `-V`/`--version` everywhere; `--` ends the options;
/// - positional arguments, and commands (`marq COMMAND ...`);
/// - values of integer and number options are checked while parsing, so a
///   bad value fails before the program does anything slow;
/// - every usage error is a UsageError: its message names the option or
///   command, suggests the closest spelling ("did you mean '--help'?") and
///   points at --help; programs exit with kExitUsage (2) for it.
///
/// Thread safety: none; a parser lives in main's thread. Allocation: parsing
/// allocates; it runs once at start-up.

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "marq/base/error.h"

namespace marq {

/// Exit codes of every marq program.
inline constexpr int kExitOk = 0;
/// A runtime error: a file, a device or the network failed (the message says which).
inline constexpr int kExitFailure = 1;
/// The command line cannot be run: unknown option or command, missing or bad value.
inline constexpr int kExitUsage = 2;

/// A command line that cannot be run; main() returns kExitUsage for it.
class UsageError : public Error {
public:
    using Error::Error;
};

class ArgParser {
public:
    /// `program` as users type it ("marq replay"); its first word names the
    /// program in --version. `summary` is the help's paragraph.
    ArgParser(std::string program, std::string summary);

    /// How one declared option may be written; returned by the declarations
    /// below (a reference that stays valid for the parser's life).
    class Option {
    public:
        /// `-c` for `--config`: a letter that no other option of this parser uses.
        Option& shortName(char name);
        /// Keep every occurrence (values()); otherwise the last one counts.
        Option& repeatable();

    private:
        friend class ArgParser;
        enum class Kind : std::uint8_t { Flag, Text, Integer, Number };
        Kind kind = Kind::Flag;
        std::string metavar;  // empty for flags
        std::string help;
        char letter = 0;
        bool repeated = false;
        double min = -std::numeric_limits<double>::infinity();
        double max = std::numeric_limits<double>::infinity();
    };

    /// `--name VALUE`, any text (metavar shown in help).
    Option& option(const std::string& name, const std::string& metavar, const std::string& help);
    /// `--name N`: a decimal integer in [min, max], checked by parse().
    Option& integerOption(const std::string& name, const std::string& metavar,
                          const std::string& help, long min = std::numeric_limits<long>::min(),
                          long max = std::numeric_limits<long>::max());
    /// `--name X`: a decimal number in [min, max], checked by parse().
    Option& numberOption(const std::string& name, const std::string& metavar,
                         const std::string& help,
                         double min = -std::numeric_limits<double>::infinity(),
                         double max = std::numeric_limits<double>::infinity());
    /// `--name` without a value.
    Option& flag(const std::string& name, const std::string& help);
    void positional(const std::string& metavar, const std::string& help, bool required,
                    bool repeated = false);
    /// A command of this program, listed in the help. With commands and no
    /// positional declared, parse() stops at the command: command() names it
    /// and commandArgc()/commandArgv() hold what follows, for the command's
    /// own parser. With a positional declared too, the first positional must
    /// be a command and parsing goes on (options may follow it).
    void command(const std::string& name, const std::string& summary);
    /// A closing paragraph of the help (environment, where to read more).
    void epilog(const std::string& text);

    /// Parses argv (without the program name). Returns false when --help or
    /// --version was given (printed to stdout): the program exits with
    /// kExitOk. Throws UsageError on unknown options or commands, missing or
    /// malformed values, missing or surplus positionals.
    bool parse(int argc, char** argv);

    bool has(const std::string& name) const;
    /// The last value given (nullopt if the option was not given).
    std::optional<std::string> value(const std::string& name) const;
    /// Every value of a repeatable option, in order (empty if not given).
    const std::vector<std::string>& values(const std::string& name) const;
    /// The option's value as a number or integer, else `fallback`. Options
    /// declared numeric were checked by parse(); text ones are checked here
    /// (UsageError).
    double number(const std::string& name, double fallback) const;
    long integer(const std::string& name, long fallback) const;
    /// `--name a,b,c` as {"a", "b", "c"} (empty when not given); an empty
    /// item is a UsageError naming the option and `item`.
    std::vector<std::string> list(const std::string& name, const std::string& item) const;
    const std::vector<std::string>& positionals() const { return positionals_; }

    /// The command given (commands declared); empty before parse().
    const std::string& command() const { return command_; }
    /// What follows the command (dispatch: no positional declared).
    int commandArgc() const { return commandArgc_; }
    char** commandArgv() const { return commandArgv_; }

    std::string help() const;
    /// "marq 0.1.0", then "backends: ..." and "libraries: ..." (marq/base/version.h).
    std::string version() const;
    /// A UsageError for this program: `message`, then "(see 'PROGRAM --help')".
    UsageError usageError(const std::string& message) const;
    /// `given` must be one of `choices` (`what`: "command", "subject", ...);
    /// throws a UsageError with the closest choice otherwise.
    void requireChoice(const std::string& what, const std::string& given,
                       const std::vector<std::string>& choices) const;

private:
    Option& declare(const std::string& name, Option spec);
    void parseOption(const std::string& arg, int& i, int argc, char** argv);
    void parseShortOption(const std::string& arg, int& i, int argc, char** argv);
    void store(const std::string& name, const Option& spec, const std::string& value);
    long integerValue(const std::string& name, const std::string& text) const;
    double numberValue(const std::string& name, const std::string& text) const;
    bool takePositional(const std::string& arg, int i, int argc, char** argv);
    std::string optionLabel(const std::string& name, const Option& spec) const;

    std::string program_, summary_, epilog_;
    std::map<std::string, Option> specs_;
    std::vector<std::string> order_;
    std::string positionalMetavar_, positionalHelp_;
    bool positionalRequired_ = false, positionalRepeated_ = false;
    std::vector<std::pair<std::string, std::string>> commands_;
    std::map<std::string, std::vector<std::string>> values_;
    std::vector<std::string> positionals_;
    std::string command_;
    int commandArgc_ = 0;
    char** commandArgv_ = nullptr;
};

}  // namespace marq
