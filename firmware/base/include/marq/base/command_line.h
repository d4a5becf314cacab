#pragma once
/// \file
/// Command-line parsing shared by marq's subcommands and marqd: long options
/// with values or flags, positional arguments, --help text, and errors that
/// name the option.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace marq {

class ArgParser {
public:
    ArgParser(std::string program, std::string summary);

    /// `--name VALUE` (metavar shown in help).
    void option(const std::string& name, const std::string& metavar, const std::string& help);
    /// `--name` without a value.
    void flag(const std::string& name, const std::string& help);
    void positional(const std::string& metavar, const std::string& help, bool required,
                    bool repeated = false);

    /// Returns false when --help was given (help printed to stdout). Throws
    /// marq::Error on unknown options, missing values or positionals.
    bool parse(int argc, char** argv);

    bool has(const std::string& name) const;
    std::optional<std::string> value(const std::string& name) const;
    double number(const std::string& name, double fallback) const;
    long integer(const std::string& name, long fallback) const;
    /// `--name a,b,c` as {"a", "b", "c"} (empty when not given). The parser
    /// keeps only the last of a repeated option, so lists are comma-joined;
    /// an empty item is an error naming the option and `item`.
    std::vector<std::string> list(const std::string& name, const std::string& item) const;
    const std::vector<std::string>& positionals() const { return positionals_; }
    std::string help() const;

private:
    struct Spec {
        std::string metavar;  // empty for flags
        std::string help;
    };
    std::string program_, summary_;
    std::map<std::string, Spec> specs_;
    std::vector<std::string> order_;
    std::string positionalMetavar_, positionalHelp_;
    bool positionalRequired_ = false, positionalRepeated_ = false;
    std::map<std::string, std::string> values_;
    std::vector<std::string> positionals_;
};

}  // namespace marq
