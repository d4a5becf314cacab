#include "marq/base/command_line.h"

#include <cstdio>
#include <cstdlib>

#include "marq/base/error.h"

namespace marq {

ArgParser::ArgParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
    flag("help", "show this help and exit");
}

void ArgParser::option(const std::string& name, const std::string& metavar,
                       const std::string& help) {
    specs_[name] = {metavar, help};
    order_.push_back(name);
}

void ArgParser::flag(const std::string& name, const std::string& help) {
    specs_[name] = {"", help};
    order_.push_back(name);
}

void ArgParser::positional(const std::string& metavar, const std::string& help, bool required,
                           bool repeated) {
    positionalMetavar_ = metavar;
    positionalHelp_ = help;
    positionalRequired_ = required;
    positionalRepeated_ = repeated;
}

bool ArgParser::parse(int argc, char** argv) {
    const std::string seeHelp = " (see '" + program_ + " --help')";
    bool onlyPositionals = false;
    for (int i = 0; i < argc; ++i) {
        std::string arg = argv[i];
        if (!onlyPositionals && arg == "--") {
            onlyPositionals = true;
            continue;
        }
        if (!onlyPositionals && arg.size() > 1 && arg[0] == '-') {
            if (arg == "-h") arg = "--help";
            if (arg.rfind("--", 0) != 0) throw Error("unknown option '" + arg + "'" + seeHelp);
            std::string name = arg.substr(2);
            std::optional<std::string> inlineValue;
            if (const auto eq = name.find('='); eq != std::string::npos) {
                inlineValue = name.substr(eq + 1);
                name = name.substr(0, eq);
            }
            const auto spec = specs_.find(name);
            if (spec == specs_.end()) throw Error("unknown option '--" + name + "'" + seeHelp);
            if (spec->second.metavar.empty()) {
                if (inlineValue) throw Error("option '--" + name + "' takes no value" + seeHelp);
                values_[name] = "";
            } else if (inlineValue) {
                values_[name] = *inlineValue;
            } else {
                if (i + 1 >= argc)
                    throw Error("option '--" + name + "' needs a value " + spec->second.metavar +
                                seeHelp);
                values_[name] = argv[++i];
            }
            continue;
        }
        if (positionalMetavar_.empty()) throw Error("unexpected argument '" + arg + "'" + seeHelp);
        if (!positionalRepeated_ && !positionals_.empty())
            throw Error("only one " + positionalMetavar_ + " expected, got '" + arg + "' too" +
                        seeHelp);
        positionals_.push_back(arg);
    }
    if (has("help")) {
        std::fputs(help().c_str(), stdout);
        return false;
    }
    if (positionalRequired_ && positionals_.empty())
        throw Error("missing " + positionalMetavar_ + seeHelp);
    return true;
}

bool ArgParser::has(const std::string& name) const { return values_.count(name) != 0; }

std::optional<std::string> ArgParser::value(const std::string& name) const {
    const auto it = values_.find(name);
    if (it == values_.end()) return std::nullopt;
    return it->second;
}

double ArgParser::number(const std::string& name, double fallback) const {
    const auto text = value(name);
    if (!text) return fallback;
    char* end = nullptr;
    const double v = std::strtod(text->c_str(), &end);
    if (text->empty() || *end != '\0')
        throw Error("option '--" + name + "' expects a number, got '" + *text + "'");
    return v;
}

long ArgParser::integer(const std::string& name, long fallback) const {
    const auto text = value(name);
    if (!text) return fallback;
    char* end = nullptr;
    const long v = std::strtol(text->c_str(), &end, 10);
    if (text->empty() || *end != '\0')
        throw Error("option '--" + name + "' expects an integer, got '" + *text + "'");
    return v;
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
            throw Error(program_ + ": --" + name + " expects " + item +
                        " before and after each ',', got '" + *text + "'");
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return items;
}

std::string ArgParser::help() const {
    std::string text = "usage: " + program_ + " [options]";
    if (!positionalMetavar_.empty()) {
        const std::string p = positionalMetavar_ + (positionalRepeated_ ? "..." : "");
        text += positionalRequired_ ? " " + p : " [" + p + "]";
    }
    text += "\n\n" + summary_ + "\n\n";
    if (!positionalMetavar_.empty())
        text += "  " + positionalMetavar_ + "\n      " + positionalHelp_ + "\n";
    for (const std::string& name : order_) {
        const Spec& spec = specs_.at(name);
        text += "  --" + name + (spec.metavar.empty() ? "" : " " + spec.metavar) + "\n      " +
                spec.help + "\n";
    }
    return text;
}

}  // namespace marq
