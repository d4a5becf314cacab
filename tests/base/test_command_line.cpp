// Command-line parsing: options, flags, short forms, positionals, commands,
// and the usage errors every program reports the same way.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/base/spelling.h"
#include "marq/base/version.h"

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
    p.numberOption("size", "METRES", "marker size", 0.0, 10.0).shortName('s');
    p.integerOption("frames", "N", "frames", 0);
    p.option("peer", "ADDR", "a peer").repeatable();
    p.flag("json", "json output").shortName('j');
    p.positional("FILE", "inputs", true, true);
    return p;
}

void expectUsageError(marq::ArgParser p, std::vector<std::string> args,
                      const std::string& message) {
    Argv a(std::move(args));
    EXPECT_THAT([&] { p.parse(a.argc(), a.argv()); },
                ThrowsMessage<marq::UsageError>(HasSubstr(message)))
        << message;
}

TEST(ArgParser, ParsesOptionsFlagsAndPositionals) {
    auto p = parser();
    Argv a({"--size", "0.05", "a.pgm", "--json", "--size=0.07", "b.pgm", "--frames", "12"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_TRUE(p.has("json"));
    EXPECT_DOUBLE_EQ(p.number("size", 0), 0.07);
    EXPECT_EQ(p.integer("frames", -1), 12);
    EXPECT_EQ(p.integer("missing", -1), -1);
    EXPECT_EQ(p.positionals(), (std::vector<std::string>{"a.pgm", "b.pgm"}));
}

TEST(ArgParser, ShortFormsBundleAndTakeValues) {
    auto p = parser();
    Argv a({"-js", "0.5", "a.pgm", "-s0.25", "--", "-x.pgm"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_TRUE(p.has("json"));
    EXPECT_DOUBLE_EQ(p.number("size", 0), 0.25);
    EXPECT_EQ(p.positionals(), (std::vector<std::string>{"a.pgm", "-x.pgm"}));
}

TEST(ArgParser, NegativeNumbersArePositionals) {
    auto p = parser();
    Argv a({"-5", "-0.5"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_EQ(p.positionals(), (std::vector<std::string>{"-5", "-0.5"}));
}

TEST(ArgParser, RepeatableOptionsKeepEveryValue) {
    auto p = parser();
    Argv a({"--peer", "a", "x.pgm", "--peer=b"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_EQ(p.values("peer"), (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(p.value("peer"), "b");
    EXPECT_TRUE(p.values("json").empty());
}

TEST(ArgParser, UsageErrorsNameTheOptionAndSuggest) {
    expectUsageError(parser(), {"--colour", "x.pgm"},
                     "unknown option '--colour' (see 'marq test --help')");
    expectUsageError(parser(), {"--jsno", "x.pgm"},
                     "unknown option '--jsno'; did you mean '--json'? (see 'marq test --help')");
    expectUsageError(parser(), {"--hepl"}, "did you mean '--help'?");
    expectUsageError(parser(), {"-x", "x.pgm"}, "unknown option '-x'");
    expectUsageError(parser(), {"-frames", "1", "x.pgm"},
                     "unknown option '-f'; did you mean '--frames'?");
    expectUsageError(parser(), {"x.pgm", "--size"}, "option '--size' needs a value METRES");
    expectUsageError(parser(), {"x.pgm", "-s"}, "option '-s' needs a value METRES");
    expectUsageError(parser(), {"--json=1", "x.pgm"}, "option '--json' takes no value");
    expectUsageError(parser(), {"--json"}, "missing FILE");
}

TEST(ArgParser, ValuesAreCheckedWhileParsing) {
    expectUsageError(parser(), {"--size", "huge", "x.pgm"},
                     "option '--size' expects a number, got 'huge'");
    expectUsageError(parser(), {"--size", "nan", "x.pgm"}, "expects a number, got 'nan'");
    expectUsageError(parser(), {"--size", "11", "x.pgm"},
                     "option '--size' must be in 0..10, got '11'");
    expectUsageError(parser(), {"--frames", "x", "x.pgm"},
                     "option '--frames' expects an integer, got 'x'");
    expectUsageError(parser(), {"--frames", "1.5", "x.pgm"}, "expects an integer, got '1.5'");
    expectUsageError(parser(), {"--frames", "-1", "x.pgm"},
                     "option '--frames' must be at least 0, got '-1'");
    expectUsageError(parser(), {"--frames", "99999999999999999999", "x.pgm"}, "expects an integer");
    // Before anything else: the positional comes after the bad value.
    expectUsageError(parser(), {"--frames", "x"}, "expects an integer");
}

TEST(ArgParser, ListsSplitOnCommas) {
    auto p = parser();
    Argv a({"--peer", "a,b", "x.pgm"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_EQ(p.list("peer", "an address"), (std::vector<std::string>{"a", "b"}));
    auto q = parser();
    Argv b({"--peer", "a,", "x.pgm"});
    ASSERT_TRUE(q.parse(b.argc(), b.argv()));
    EXPECT_THAT([&] { q.list("peer", "an address"); },
                ThrowsMessage<marq::UsageError>(
                    HasSubstr("--peer expects an address before and after each ','")));
}

TEST(ArgParser, CommandsDispatchTheRest) {
    marq::ArgParser p("marq", "Tool.");
    p.command("replay", "replay a video");
    p.command("state", "shared state");
    Argv a({"replay", "--max-frames", "x", "video.y4m"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_EQ(p.command(), "replay");
    ASSERT_EQ(p.commandArgc(), 3);
    EXPECT_STREQ(p.commandArgv()[0], "--max-frames");

    marq::ArgParser q("marq", "Tool.");
    q.command("replay", "replay a video");
    q.command("state", "shared state");
    expectUsageError(q, {"replya"}, "unknown command 'replya'; did you mean 'replay'?");
    expectUsageError(q, {"dance"}, "unknown command 'dance' (see 'marq --help')");
    expectUsageError(q, {}, "missing COMMAND, one of: replay, state");
}

TEST(ArgParser, CommandsWithArgumentsParseOn) {
    const auto stateParser = [] {
        marq::ArgParser p("marq state", "State.");
        p.command("get", "XPATH");
        p.command("set", "XPATH VALUE");
        p.positional("ARGS", "arguments", false, true);
        p.flag("json", "json");
        return p;
    };
    auto p = stateParser();
    Argv a({"set", "/a/@b", "--json", "-5"});
    ASSERT_TRUE(p.parse(a.argc(), a.argv()));
    EXPECT_EQ(p.command(), "set");
    EXPECT_TRUE(p.has("json"));
    EXPECT_EQ(p.positionals(), (std::vector<std::string>{"/a/@b", "-5"}));
    expectUsageError(stateParser(), {"gett", "/"}, "unknown command 'gett'; did you mean 'get'?");
}

TEST(ArgParser, RequireChoiceSuggests) {
    const auto p = parser();
    EXPECT_NO_THROW(p.requireChoice("set", "b", {"a", "b"}));
    EXPECT_THAT(
        [&] {
            p.requireChoice("set", "pose", {"clutter", "poses"});
        },
        ThrowsMessage<marq::UsageError>(HasSubstr("unknown set 'pose'; did you mean 'poses'?")));
}

TEST(ArgParser, HelpAndVersionEndParsing) {
    auto p = parser();
    Argv a({"-h", "--size", "x"});
    // Values are checked as they come: a bad one after -h is still an error.
    EXPECT_THROW(p.parse(a.argc(), a.argv()), marq::UsageError);
    auto q = parser();
    Argv b({"-V"});
    testing::internal::CaptureStdout();
    EXPECT_FALSE(q.parse(b.argc(), b.argv()));
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_THAT(out, HasSubstr("marq " + std::string(marq::kVersion)));
    EXPECT_THAT(out, HasSubstr("backends: capture:"));
    auto r = parser();
    Argv c({"--help"});
    testing::internal::CaptureStdout();
    EXPECT_FALSE(r.parse(c.argc(), c.argv()));
    EXPECT_THAT(testing::internal::GetCapturedStdout(), HasSubstr("usage: marq test"));
}

TEST(ArgParser, HelpListsEveryOption) {
    auto p = parser();
    const std::string help = p.help();
    EXPECT_THAT(help, HasSubstr("usage: marq test [options] FILE..."));
    EXPECT_THAT(help, HasSubstr("-s, --size METRES"));
    EXPECT_THAT(help, HasSubstr("    --frames N"));
    EXPECT_THAT(help, HasSubstr("-j, --json"));
    EXPECT_THAT(help, HasSubstr("-h, --help"));
    EXPECT_THAT(help, HasSubstr("-V, --version"));
    EXPECT_THAT(help, HasSubstr("a peer (repeatable)"));
    EXPECT_THAT(help, HasSubstr("exit status: 0 ok, 1 error"));
}

TEST(Spelling, DistanceCountsSwapsAsOne) {
    EXPECT_EQ(marq::editDistance("gett", "get"), 1u);
    EXPECT_EQ(marq::editDistance("hepl", "help"), 1u);
    EXPECT_EQ(marq::editDistance("", "abc"), 3u);
    EXPECT_EQ(marq::editDistance("kitten", "sitting"), 3u);
    const std::vector<std::string> words{"replay", "record", "track"};
    EXPECT_EQ(marq::closestSpelling("recrod", words), "record");
    EXPECT_EQ(marq::closestSpelling("trak", words), "track");
    EXPECT_FALSE(marq::closestSpelling("dance", words));
    EXPECT_FALSE(marq::closestSpelling("x", std::vector<std::string>{"y"}));
}

}  // namespace
