#include "marq/base/command_line.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "marq/base/spelling.h"
#include "marq/base/version.h"

namespace marq {
namespace {

std::string didYouMean(const std::optional<std::string>& suggestion, const std::string& prefix) {
    return suggestion ? "; did you mean '" + prefix + *suggestion + "'?" : "";
}

std::string formatBound(double v) {
    char text[32];
    std::snprintf(text, sizeof(text), "%g", v);
    return text;
}

/// "in 0..230", "at least 1", "at most 9", or empty for an unbounded option.
std::string rangeText(double min, double max) {
    const bool low =
        std::isfinite(min) && min > static_cast<double>(std::numeric_limits<long>::min());
    const bool high =
        std::isfinite(max) && max < static_cast<double>(std::numeric_limits<long>::max());
    if (low && high) return "in " + formatBound(min) + ".." + formatBound(max);
    if (low) return "at least " + formatBound(min);
    if (high) return "at most " + formatBound(max);
    return "";
}

bool looksLikeNegativeNumber(const std::string& arg) {
    return arg.size() > 1 && arg[0] == '-' &&
           (std::isdigit(static_cast<unsigned char>(arg[1])) || arg[1] == '.');
}

}  // namespace

ArgParser::Option& ArgParser::Option::shortName(char name) {
    letter = name;
    return *this;
}

ArgParser::Option& ArgParser::Option::repeatable() {
    repeated = true;
    return *this;
}

ArgParser::ArgParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
    flag("help", "show this help and exit").shortName('h');
    flag("version", "show the version and the build's backends and exit").shortName('V');
}

ArgParser::Option& ArgParser::declare(const std::string& name, Option spec) {
    if (specs_.count(name) != 0)
        throw std::logic_error(program_ + ": option --" + name + " declared twice");
    order_.push_back(name);
    return specs_[name] = std::move(spec);
}

ArgParser::Option& ArgParser::option(const std::string& name, const std::string& metavar,
                                     const std::string& help) {
    Option spec;
    spec.kind = Option::Kind::Text;
    spec.metavar = metavar;
    spec.help = help;
    return declare(name, std::move(spec));
}

ArgParser::Option& ArgParser::integerOption(const std::string& name, const std::string& metavar,
                                            const std::string& help, long min, long max) {
    Option& spec = option(name, metavar, help);
    spec.kind = Option::Kind::Integer;
    spec.min = static_cast<double>(min);
    spec.max = static_cast<double>(max);
    return spec;
}

ArgParser::Option& ArgParser::numberOption(const std::string& name, const std::string& metavar,
                                           const std::string& help, double min, double max) {
    Option& spec = option(name, metavar, help);
    spec.kind = Option::Kind::Number;
    spec.min = min;
    spec.max = max;
    return spec;
}

ArgParser::Option& ArgParser::flag(const std::string& name, const std::string& help) {
    Option spec;
    spec.help = help;
    return declare(name, std::move(spec));
}

void ArgParser::positional(const std::string& metavar, const std::string& help, bool required,
                           bool repeated) {
    positionalMetavar_ = metavar;
    positionalHelp_ = help;
    positionalRequired_ = required;
    positionalRepeated_ = repeated;
}

void ArgParser::command(const std::string& name, const std::string& summary) {
    commands_.emplace_back(name, summary);
}

void ArgParser::epilog(const std::string& text) { epilog_ = text; }

UsageError ArgParser::usageError(const std::string& message) const {
    return UsageError(message + " (see '" + program_ + " --help')");
}

void ArgParser::requireChoice(const std::string& what, const std::string& given,
                              const std::vector<std::string>& choices) const {
    for (const std::string& choice : choices)
        if (choice == given) return;
    throw usageError("unknown " + what + " '" + given + "'" +
                     didYouMean(closestSpelling(given, choices), ""));
}

bool ArgParser::parse(int argc, char** argv) {
    bool onlyPositionals = false;
    for (int i = 0; i < argc; ++i) {
        const std::string arg = argv[i];
        if (!onlyPositionals && arg == "--") {
            onlyPositionals = true;
            continue;
        }
        if (!onlyPositionals && arg.rfind("--", 0) == 0) {
            parseOption(arg, i, argc, argv);
            continue;
        }
        if (!onlyPositionals && arg.size() > 1 && arg[0] == '-' && !looksLikeNegativeNumber(arg)) {
            parseShortOption(arg, i, argc, argv);
            continue;
        }
        if (takePositional(arg, i, argc, argv)) break;
    }
    if (has("help")) {
        std::fputs(help().c_str(), stdout);
        return false;
    }
    if (has("version")) {
        std::fputs(version().c_str(), stdout);
        return false;
    }
    if (!commands_.empty() && command_.empty()) {
        std::string names;
        for (const auto& [name, summary] : commands_) names += (names.empty() ? "" : ", ") + name;
        throw usageError("missing COMMAND, one of: " + names);
    }
    if (positionalRequired_ && positionals_.empty())
        throw usageError("missing " + positionalMetavar_);
    return true;
}

void ArgParser::parseOption(const std::string& arg, int& i, int argc, char** argv) {
    std::string name = arg.substr(2);
    std::optional<std::string> inlineValue;
    if (const auto eq = name.find('='); eq != std::string::npos) {
        inlineValue = name.substr(eq + 1);
        name = name.substr(0, eq);
    }
    const auto spec = specs_.find(name);
    if (spec == specs_.end())
        throw usageError("unknown option '--" + name + "'" +
                         didYouMean(closestSpelling(name, order_), "--"));
    if (spec->second.kind == Option::Kind::Flag) {
        if (inlineValue) throw usageError("option '--" + name + "' takes no value");
        store(name, spec->second, "");
        return;
    }
    if (!inlineValue) {
        if (i + 1 >= argc)
            throw usageError("option '--" + name + "' needs a value " + spec->second.metavar);
        inlineValue = argv[++i];
    }
    store(name, spec->second, *inlineValue);
}

void ArgParser::parseShortOption(const std::string& arg, int& i, int argc, char** argv) {
    // "-jc FILE", "-cFILE": flags may be bundled; a letter that takes a value
    // takes the rest of the word, or the next word.
    for (std::size_t k = 1; k < arg.size(); ++k) {
        const char letter = arg[k];
        auto spec = specs_.begin();
        while (spec != specs_.end() && spec->second.letter != letter) ++spec;
        if (spec == specs_.end())
            throw usageError("unknown option '-" + std::string(1, letter) + "'" +
                             (arg.size() > 2 && arg[1] != '-'
                                  ? didYouMean(closestSpelling(arg.substr(1), order_), "--")
                                  : ""));
        if (spec->second.kind == Option::Kind::Flag) {
            store(spec->first, spec->second, "");
            continue;
        }
        if (k + 1 < arg.size()) {
            store(spec->first, spec->second, arg.substr(k + 1));
        } else if (i + 1 < argc) {
            store(spec->first, spec->second, argv[++i]);
        } else {
            throw usageError("option '-" + std::string(1, letter) + "' needs a value " +
                             spec->second.metavar);
        }
        return;
    }
}

void ArgParser::store(const std::string& name, const Option& spec, const std::string& value) {
    if (spec.kind == Option::Kind::Integer || spec.kind == Option::Kind::Number) {
        const double v = spec.kind == Option::Kind::Integer
                             ? static_cast<double>(integerValue(name, value))
                             : numberValue(name, value);
        if (v < spec.min || v > spec.max)
            throw usageError("option '--" + name + "' must be " + rangeText(spec.min, spec.max) +
                             ", got '" + value + "'");
    }
    std::vector<std::string>& stored = values_[name];
    if (!spec.repeated) stored.clear();
    stored.push_back(value);
}

long ArgParser::integerValue(const std::string& name, const std::string& text) const {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE)
        throw usageError("option '--" + name + "' expects an integer, got '" + text + "'");
    return v;
}

double ArgParser::numberValue(const std::string& name, const std::string& text) const {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
        throw usageError("option '--" + name + "' expects a number, got '" + text + "'");
    return v;
}

bool ArgParser::takePositional(const std::string& arg, int i, int argc, char** argv) {
    if (!commands_.empty() && command_.empty()) {
        std::vector<std::string> names;
        for (const auto& [name, summary] : commands_) names.push_back(name);
        requireChoice("command", arg, names);
        command_ = arg;
        if (!positionalMetavar_.empty()) return false;
        commandArgc_ = argc - i - 1;
        commandArgv_ = argv + i + 1;
        return true;  // the rest is the command's
    }
    if (positionalMetavar_.empty()) throw usageError("unexpected argument '" + arg + "'");
    if (!positionalRepeated_ && !positionals_.empty())
        throw usageError("only one " + positionalMetavar_ + " expected, got '" + arg + "' too");
    positionals_.push_back(arg);
    return false;
}

bool ArgParser::has(const std::string& name) const { return values_.count(name) != 0; }

std::optional<std::string> ArgParser::value(const std::string& name) const {
    const auto it = values_.find(name);
    if (it == values_.end()) return std::nullopt;
    return it->second.back();
}

const std::vector<std::string>& ArgParser::values(const std::string& name) const {
    static const std::vector<std::string> kNone;
    const auto it = values_.find(name);
    return it == values_.end() ? kNone : it->second;
}

double ArgParser::number(const std::string& name, double fallback) const {
    const auto text = value(name);
    return text ? numberValue(name, *text) : fallback;
}

long ArgParser::integer(const std::string& name, long fallback) const {
    const auto text = value(name);
    return text ? integerValue(name, *text) : fallback;
}

std::vector<std::string> ArgParser::list(const std::string& name, const std::string& item) const {
    std::vector<std::string> items;
    const auto text = value(name);
    if (!text) return items;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text->find(',', start);
        items.push_back(text->substr(start, comma == std::string::npos ? comma : comma - start));
        if (items.back().empty())
            throw usageError(program_ + ": --" + name + " expects " + item +
                             " before and after each ',', got '" + *text + "'");
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return items;
}

std::string ArgParser::optionLabel(const std::string& name, const Option& spec) const {
    std::string label = spec.letter ? std::string("-") + spec.letter + ", " : "    ";
    label += "--" + name;
    if (!spec.metavar.empty()) label += " " + spec.metavar;
    return label;
}

std::string ArgParser::help() const {
    std::string text = "usage: " + program_ + " [options]";
    if (!commands_.empty()) text += positionalMetavar_.empty() ? " COMMAND ..." : " COMMAND";
    if (!positionalMetavar_.empty()) {
        const std::string p = positionalMetavar_ + (positionalRepeated_ ? "..." : "");
        text += positionalRequired_ ? " " + p : " [" + p + "]";
    }
    text += "\n\n" + summary_ + "\n";
    if (!commands_.empty()) {
        text += "\ncommands:\n";
        for (const auto& [name, summary] : commands_) {
            char line[32];
            std::snprintf(line, sizeof(line), "  %-10s ", name.c_str());
            text += line + summary + "\n";
        }
    }
    if (!positionalMetavar_.empty())
        text += "\narguments:\n  " + positionalMetavar_ + "\n          " + positionalHelp_ + "\n";
    text += "\noptions:\n";
    for (const std::string& name : order_) {
        const Option& spec = specs_.at(name);
        text += "  " + optionLabel(name, spec) + "\n          " + spec.help +
                (spec.repeated ? " (repeatable)" : "") + "\n";
    }
    if (!commands_.empty() && positionalMetavar_.empty())
        text += "\n'" + program_ + " COMMAND --help' describes each command.\n";
    if (!epilog_.empty()) text += "\n" + epilog_ + "\n";
    text += "\nexit status: 0 ok, 1 error (the message says what failed), 2 usage error.\n";
    return text;
}

std::string ArgParser::version() const {
    const std::string name = program_.substr(0, program_.find(' '));
    return name + " " + std::string(kVersion) + "\nbackends: " + std::string(kBuildBackends) +
           "\nlibraries: " + std::string(kBuildLibraries) + "\n";
}

}  // namespace marq
