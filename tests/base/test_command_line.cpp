// Command-line parsing: options, flags, positionals and their errors.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "marq/base/command_line.h"
#include "marq/base/error.h"

namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

struct Argv {
    explicit Argv(std::vector<std::string> a) : args(std::move(a)) {
        for (auto& s : args) pointers.push_back(s.data());
    }
    int argc() const { return static_cast<int>(pointers.size()); }
    char** argv() { return pointers.data(); }
    std::vector<std::string> args;
    std::vector<char*> pointers;
};

marq::ArgParser parser() {
    marq::ArgParser p("marq test", "Test program.");
    p.option("size", "METRES", "marker size");
    p.flag("json", "json output");
    p.positional("FILE", "inputs", true, true);
    return p;
}

TEST(ArgParser, ParsesOptionsFlagsAndPositionals) {
    auto p = parser();
    Argv a({"--size", "0.05", "a.pgm", "--json", "--size=0.07", "b.pgm"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_TRUE(p.has("json"));
    EXPECT_DOUBLE_EQ(p.number("size", 0), 0.07);
    EXPECT_EQ(p.positionals(), (std::vector<std::string>{"a.pgm", "b.pgm"}));
}

TEST(ArgParser, ErrorsNameTheOption) {
    auto check = [](std::vector<std::string> args, const std::string& message) {
        auto p = parser();
        Argv a(std::move(args));
        EXPECT_THAT([&] { p.parse(a.argc(), a.argv()); },
                    ThrowsMessage<marq::Error>(HasSubstr(message)));
    };
    check({"--colour", "x.pgm"}, "unknown option '--colour' (see 'marq test --help')");
    check({"-x", "x.pgm"}, "unknown option '-x'");
    check({"x.pgm", "--size"}, "option '--size' needs a value METRES");
    check({"--json=1", "x.pgm"}, "option '--json' takes no value");
    check({"--json"}, "missing FILE");
    auto p = parser();
    Argv a({"--size", "huge", "x.pgm"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_THAT([&] { p.number("size", 0); },
                ThrowsMessage<marq::Error>(HasSubstr("expects a number, got 'huge'")));
}

TEST(ArgParser, HelpListsEveryOption) {
    auto p = parser();
    const std::string help = p.help();
    EXPECT_THAT(help, HasSubstr("usage: marq test [options] FILE..."));
    EXPECT_THAT(help, HasSubstr("--size METRES"));
    EXPECT_THAT(help, HasSubstr("--json"));
    EXPECT_THAT(help, HasSubstr("--help"));
}

}  // namespace
