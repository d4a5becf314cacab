// The configuration-table machinery on a small struct of its own: reading,
// the errors a table makes, and the reference it writes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "marq/base/config_table.h"
#include "marq/base/spelling.h"

namespace marq::config {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

enum class Mode { Slow, Fast };

struct Settings {
    Mode mode = Mode::Slow;
    int count = 4;
    std::optional<double> scale;
    bool extra = false;
};

const Section<Settings>& settingsSection() {
    using K = Keys<Settings>;
    static const Section<Settings> section(
        "demo", "A demonstration section.",
        {K::choice("mode", &Settings::mode, {{"slow", Mode::Slow}, {"fast", Mode::Fast}},
                   "How fast."),
         K::integer("count", &Settings::count, Range::between(2, 32), "buffers", "How many."),
         K::number("scale", &Settings::scale, Range::aboveUpTo(0, 1), "", "A factor."),
         K::boolean("extra", &Settings::extra, "Only when fast.")
             .onlyWhen(
                 {[](const Settings& s) { return s.mode == Mode::Fast; }, "demo.mode: fast"})});
    return section;
}

std::filesystem::path writeFile(const std::string& text) {
    const auto path = std::filesystem::path(::testing::TempDir()) / "config_table.yaml";
    std::ofstream(path) << text;
    return path;
}

Settings readSettings(const std::string& text) {
    const YamlReader reader(writeFile(text));
    Settings settings;
    settingsSection().read(reader, reader.load(), settings);
    return settings;
}

TEST(ConfigTable, ReadsEveryKeyTypeAndKeepsDefaults) {
    const Settings s = readSettings("mode: fast\nscale: 0.5\nextra: true\n");
    EXPECT_EQ(s.mode, Mode::Fast);
    EXPECT_EQ(s.count, 4);
    EXPECT_EQ(s.scale, 0.5);
    EXPECT_TRUE(s.extra);
}

TEST(ConfigTable, ErrorsCarryLineRangeUnitAndNames) {
    struct Case {
        std::string text, message;
    };
    const Case cases[] = {
        {"mode: fast\ncout: 3\n", ":2: unknown key 'cout' in demo, did you mean 'count'?"},
        {"count: 64\n", ":1: demo.count must be 2..32 (buffers), got 64"},
        {"count: many\n", ":1: 'demo.count' must be an integer (buffers)"},
        {"scale: 0\n", ":1: demo.scale must be in (0, 1], got 0"},
        {"mode: quick\n", ":1: demo.mode 'quick' is not known (known: slow, fast)"},
        {"extra: true\n", ":1: demo.extra needs demo.mode: fast"},
        {"count: 3\ncount: 4\n", "'count' appears twice in demo"},
    };
    for (const Case& c : cases) {
        EXPECT_THAT([&] { readSettings(c.text); }, ThrowsMessage<Error>(HasSubstr(c.message)))
            << c.text;
    }
}

// A struct filled in code meets the same ranges as one read from a file.
TEST(ConfigTable, ChecksValuesSetInCode) {
    Settings settings;
    EXPECT_NO_THROW(settingsSection().check(settings));
    settings.count = 64;
    EXPECT_THAT([&] { settingsSection().check(settings); },
                ThrowsMessage<Error>(HasSubstr("demo.count must be 2..32 (buffers), got 64")));
    settings.count = 4;
    settings.scale = 2.5;
    EXPECT_THAT([&] { settingsSection().check(settings); },
                ThrowsMessage<Error>(HasSubstr("demo.scale must be in (0, 1], got 2.5")));
}

TEST(ConfigTable, MarkdownListsEveryKey) {
    const std::string md = settingsSection().markdown();
    EXPECT_THAT(md, HasSubstr("### `demo`\n\nA demonstration section."));
    EXPECT_THAT(md, HasSubstr("| `mode` | one of slow, fast | `slow` | How fast. |"));
    EXPECT_THAT(md, HasSubstr("| `count` | integer 2..32, buffers | `4` | How many. |"));
    EXPECT_THAT(md, HasSubstr("| `scale` | number in (0, 1] | `none` | A factor. |"));
    EXPECT_THAT(md, HasSubstr("Only when fast. Needs demo.mode: fast."));
}

TEST(ConfigTable, RangesReadAsTheyCheck) {
    EXPECT_EQ(Range::between(2, 32).text(), "2..32");
    EXPECT_EQ(Range::positive().text(), "positive");
    EXPECT_EQ(Range::atLeast(1).text(), "1 or more");
    EXPECT_EQ(Range::atLeast(0).text(), "0 or more");
    EXPECT_EQ(Range::aboveUpTo(0, 1).text(), "in (0, 1]");
    EXPECT_TRUE(Range::aboveUpTo(0, 1).contains(1));
    EXPECT_FALSE(Range::aboveUpTo(0, 1).contains(0));
    EXPECT_FALSE(Range::positive().contains(0));
    EXPECT_TRUE(Range::any().contains(-1e9));
    EXPECT_EQ(formatNumber(0.001), "0.001");
    EXPECT_EQ(formatNumber(30), "30");
}

TEST(ConfigTable, SuggestionsAreTyposOnly) {
    // The tables suggest through marq/base/spelling.h, as the command line does.
    const std::vector<std::string> source{"source", "stats"}, kinds{"type", "path", "loop"},
        fps{"fps", "gain"};
    EXPECT_EQ(marq::editDistance("pacnig", "pacing"), 1u);  // a transposition
    EXPECT_EQ(marq::closestSpelling("sauce", source), "source");
    EXPECT_EQ(marq::closestSpelling("colour", kinds), std::nullopt);
    EXPECT_EQ(marq::closestSpelling("fsp", fps), "fps");
}

}  // namespace
}  // namespace marq::config
