// Every program's command line as users meet it: marq and each of its
// commands, marqd, marq-stated, marq-exhibitd and marq-consoled answer --help and
// --version with exit code 0, and an unknown option with exit code 2 and a
// "did you mean"; arguments are checked before any slow work.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "support/run_program.h"

namespace {

using marq::testing::runProgram;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kMarq = MARQ_BINARY;
const std::string kVersion = MARQ_PROJECT_VERSION;

struct Program {
    std::vector<std::string> argv;  ///< the program and its command words
    std::string name;               ///< as its usage line and messages spell it
};

std::vector<Program> everyProgram() {
    std::vector<Program> programs{
        {{kMarq}, "marq"},
        {{MARQD_BINARY}, "marqd"},
        {{MARQ_EXHIBITD_BINARY}, "marq-exhibitd"},
        {{MARQ_CONFIG_DOC_BINARY}, "marq-config-doc"},
    };
#ifdef MARQ_STATED_BINARY
    programs.push_back({{MARQ_STATED_BINARY}, "marq-stated"});
#endif
#ifdef MARQ_CONSOLED_BINARY
    programs.push_back({{MARQ_CONSOLED_BINARY}, "marq-consoled"});
    programs.push_back({{MARQ_CONSOLED_BINARY, "user"}, "marq-consoled user"});
#endif
    for (const char* command : {"replay", "track", "synth", "record", "bench", "state", "gpio",
                                "input", "cameras", "chart"})
        programs.push_back({{kMarq, command}, std::string("marq ") + command});
    for (const char* subject : {"capture", "state", "gfx", "track", "pose"})
        programs.push_back({{kMarq, "bench", subject}, std::string("marq bench ") + subject});
    for (const char* action : {"list", "get", "set", "watch", "safe"})
        programs.push_back({{kMarq, "gpio", action}, std::string("marq gpio ") + action});
    programs.push_back({{kMarq, "input", "watch"}, "marq input watch"});
    for (const char* action : {"check", "run"})
        programs.push_back({{kMarq, "chart", action}, std::string("marq chart ") + action});
    return programs;
}

std::vector<std::string> with(std::vector<std::string> argv, const std::string& arg) {
    argv.push_back(arg);
    return argv;
}

TEST(CommandLines, EveryProgramAnswersHelp) {
    for (const Program& p : everyProgram()) {
        for (const char* option : {"--help", "-h"}) {
            const auto r = runProgram(with(p.argv, option));
            EXPECT_EQ(r.exitCode, 0) << p.name << " " << option << ": " << r.err;
            EXPECT_THAT(r.out, HasSubstr("usage: " + p.name + " [options]")) << p.name;
            EXPECT_THAT(r.out, HasSubstr("-h, --help")) << p.name;
            EXPECT_THAT(r.out, HasSubstr("exit status: 0 ok, 1 error")) << p.name;
            EXPECT_EQ(r.err, "") << p.name;
        }
    }
}

TEST(CommandLines, EveryProgramAnswersVersion) {
    std::string build;  // what follows the first line: the same for all (ArgParser::version())
    for (const Program& p : everyProgram()) {
        for (const char* option : {"--version", "-V"}) {
            const auto r = runProgram(with(p.argv, option));
            EXPECT_EQ(r.exitCode, 0) << p.name << " " << option << ": " << r.err;
            const std::string program = p.name.substr(0, p.name.find(' '));
            EXPECT_EQ(r.out.substr(0, r.out.find('\n')), program + " " + kVersion) << p.name;
            EXPECT_THAT(r.out, HasSubstr("backends: capture: y4m raw v4l2")) << p.name;
            const std::string rest = r.out.substr(r.out.find('\n'));
            if (build.empty()) build = rest;
            EXPECT_EQ(rest, build) << p.name << ": every program prints the same build";
        }
    }
}

// The version text is three lines: NAME VERSION, backends, libraries. The
// libraries are "name version" pairs, alphabetical, and name every library a
// listed backend needs.
TEST(CommandLines, VersionListsTheLibrariesOfTheBackends) {
    const auto r = runProgram({MARQD_BINARY, "--version"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::regex format(
        "marqd [0-9]+\\.[0-9]+\\.[0-9]+\n"
        "backends: capture: [^\n]+\n"
        "libraries: [a-z0-9_+-]+ [0-9][0-9A-Za-z.+~-]*(, [a-z0-9_+-]+ [0-9][0-9A-Za-z.+~-]*)*\n");
    ASSERT_TRUE(std::regex_match(r.out, format)) << r.out;
    const std::string libraries = r.out.substr(r.out.find("libraries: ") + 11);
    std::vector<std::string> names;
    for (std::size_t at = 0; at < libraries.size();) {
        const std::size_t space = libraries.find(' ', at);
        names.push_back(libraries.substr(at, space - at));
        const std::size_t comma = libraries.find(", ", space);
        at = comma == std::string::npos ? libraries.size() : comma + 2;
    }
    EXPECT_TRUE(std::is_sorted(names.begin(), names.end())) << libraries;
    const auto has = [&](const std::string& name) {
        return std::find(names.begin(), names.end(), name) != names.end();
    };
    for (const char* always :
         {"apriltag", "eigen", "libpng", "nlohmann_json", "pugixml", "yaml-cpp"})
        EXPECT_TRUE(has(always)) << always << " missing from: " << libraries;
    const std::string backends = r.out.substr(0, r.out.find("libraries: "));
    const std::vector<std::pair<std::string, std::string>> needs{
        {" libcamera", "libcamera"}, {" kms", "libdrm"},       {" egl", "egl"},
        {"dds", "cyclonedds"},       {"libgpiod", "libgpiod"}, {"systemd notify", "libsystemd"}};
    for (const auto& [backend, library] : needs)
        EXPECT_EQ(backends.find(backend) != std::string::npos, has(library))
            << "backend '" << backend << "' and library " << library << ": " << r.out;
}

TEST(CommandLines, UnknownOptionsAreUsageErrorsWithASuggestion) {
    for (const Program& p : everyProgram()) {
        const auto r = runProgram(with(p.argv, "--hepl"));
        EXPECT_EQ(r.exitCode, 2) << p.name << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr("unknown option '--hepl'; did you mean '--help'? (see '" +
                                     p.name + " --help')"))
            << p.name;
        EXPECT_EQ(r.out, "") << p.name;
    }
}

TEST(CommandLines, UnknownCommandsAreUsageErrorsWithASuggestion) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
        {{kMarq, "replya"}, "unknown command 'replya'; did you mean 'replay'? (see 'marq --help')"},
        {{kMarq, "bench", "trak"}, "unknown command 'trak'; did you mean 'track'?"},
        {{kMarq, "gpio", "lst"}, "unknown command 'lst'; did you mean 'list'?"},
        {{kMarq, "input", "wach"}, "unknown command 'wach'; did you mean 'watch'?"},
        {{kMarq, "state", "gett", "/"}, "unknown command 'gett'; did you mean 'get'?"},
        {{kMarq, "dance"}, "unknown command 'dance' (see 'marq --help')"},
    };
    for (const auto& [argv, message] : cases) {
        const auto r = runProgram(argv);
        EXPECT_EQ(r.exitCode, 2) << argv.back() << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr(message));
    }
    // No command at all: the commands are named.
    const auto bare = runProgram({kMarq});
    EXPECT_EQ(bare.exitCode, 2);
    EXPECT_THAT(bare.err, HasSubstr("missing COMMAND, one of: replay, track, synth"));
}

TEST(CommandLines, BadValuesAndMissingArgumentsAreUsageErrors) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
        {{kMarq, "synth", "--out", "x.y4m", "--frames", "many"},
         "option '--frames' expects an integer, got 'many'"},
        {{kMarq, "track", "--size", "big", "x.pgm"}, "option '--size' expects a number"},
        {{kMarq, "track"}, "missing IMAGE.pgm|IMAGE.png|IMAGE.jpg|VIDEO.y4m|VIDEO.raw"},
        {{kMarq, "record", "in.y4m"}, "--out FILE.raw|FILE.y4m is required"},
        {{kMarq, "record", "in.y4m", "--out", "x.mp4"}, "--out must end in .raw or .y4m"},
        {{kMarq, "state", "get"}, "usage: marq state get XPATH"},
        {{kMarq, "state", "--domain", "300", "dump"}, "option '--domain' must be in 0..230"},
        {{kMarq, "gpio", "watch", "--count", "-1", "x"}, "'--count' must be at least 0"},
        {{MARQD_BINARY, "--config"}, "option '--config' needs a value FILE"},
        {{MARQ_EXHIBITD_BINARY, "extra"}, "unexpected argument 'extra'"},
    };
    for (const auto& [argv, message] : cases) {
        const auto r = runProgram(argv);
        EXPECT_EQ(r.exitCode, 2) << message << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr(message));
    }
}

// The checks come first: a bad --max-frames does not wait for the demo
// video to be rendered (seconds), a misspelt state command does not wait
// for a server (--timeout, 5 s by default).
TEST(CommandLines, ArgumentsAreCheckedBeforeSlowWork) {
    const auto demoDir = std::filesystem::path(::testing::TempDir()) / "command_lines_demo";
    std::filesystem::remove_all(demoDir);
    std::filesystem::create_directories(demoDir);
    const auto start = std::chrono::steady_clock::now();
    const auto replay =
        runProgram({kMarq, "replay", "--max-frames", "x"}, {{"MARQ_DEMO_DIR", demoDir.string()}});
    EXPECT_EQ(replay.exitCode, 2) << replay.err;
    EXPECT_THAT(replay.err, HasSubstr("option '--max-frames' expects an integer, got 'x'"));
    EXPECT_THAT(replay.err, Not(HasSubstr("rendering the demo")));
    EXPECT_TRUE(std::filesystem::is_empty(demoDir)) << "the demo was rendered first";

    const auto state = runProgram({kMarq, "state", "--timeout", "60000", "gett", "/"});
    EXPECT_EQ(state.exitCode, 2) << state.err;
    const auto state2 = runProgram({kMarq, "state", "--timeout", "60000", "set", "/a/@b"});
    EXPECT_EQ(state2.exitCode, 2) << state2.err;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 20.0) << "a usage error waited for slow work";
}

}  // namespace
