// Line addresses and the checks made before any hardware is touched. The
// lines themselves are exercised on the emulated board (hil/scenarios/gpio-*.sh):
// this machine has no GPIO chip.
#include <gtest/gtest.h>

#include "marq/base/error.h"
#include "marq/hal/gpio.h"

using namespace marq::hal;

TEST(LineAddress, ChipAndOffset) {
    const LineSpec s = parseLineAddress("gpiochip0:17");
    EXPECT_EQ(s.chip, "gpiochip0");
    EXPECT_EQ(s.offset, 17u);
    EXPECT_TRUE(s.lineName.empty());
}

TEST(LineAddress, LabelAndLineName) {
    const LineSpec s = parseLineAddress("hil-bank:led");
    EXPECT_EQ(s.chip, "hil-bank");
    EXPECT_FALSE(s.offset);
    EXPECT_EQ(s.lineName, "led");
}

TEST(LineAddress, BareLineNameSearchesEveryChip) {
    const LineSpec s = parseLineAddress("GPIO17");
    EXPECT_TRUE(s.chip.empty());
    EXPECT_EQ(s.lineName, "GPIO17");
}

TEST(LineAddress, PathWithColonTakesTheLastOne) {
    const LineSpec s = parseLineAddress("/dev/gpiochip4:3");
    EXPECT_EQ(s.chip, "/dev/gpiochip4");
    EXPECT_EQ(s.offset, 3u);
}

TEST(LineAddress, Malformed) {
    EXPECT_THROW(parseLineAddress(""), marq::Error);
    EXPECT_THROW(parseLineAddress(":3"), marq::Error);
    EXPECT_THROW(parseLineAddress("gpiochip0:"), marq::Error);
}

TEST(LineBias, NamesRoundTrip) {
    for (LineBias b : {LineBias::AsIs, LineBias::Disabled, LineBias::PullUp, LineBias::PullDown}) {
        LineBias parsed{};
        ASSERT_TRUE(parseLineBias(lineBiasName(b), parsed));
        EXPECT_EQ(parsed, b);
    }
    LineBias b{};
    EXPECT_FALSE(parseLineBias("pull-sideways", b));
}

TEST(ResolveLine, NeedsAnOffsetOrAName) {
    LineSpec s;
    s.name = "x";
    s.chip = "gpiochip0";
    try {
        resolveLine(s);
        FAIL() << "resolved a line without offset or name";
    } catch (const marq::Error& e) {
        EXPECT_NE(std::string(e.what()).find("needs an offset or a line name"), std::string::npos);
    }
}

TEST(ResolveLine, UnknownLabelNamesTheChipsThereAre) {
    LineSpec s;
    s.name = "door";
    s.chip = "no-such-label";
    s.offset = 1;
    try {
        resolveLine(s);
        FAIL() << "resolved a line on a chip that does not exist";
    } catch (const marq::Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("line 'door'"), std::string::npos) << what;
        EXPECT_NE(what.find("no GPIO chip labelled 'no-such-label'"), std::string::npos) << what;
    }
}

TEST(ResolveLine, MissingChipNodeIsAnError) {
    LineSpec s;
    s.name = "door";
    s.chip = "/dev/gpiochip-that-is-not-there";
    s.offset = 0;
    EXPECT_THROW(resolveLine(s), marq::Error);
}

TEST(GpioBackend, NamesTheLibgpiodApi) {
    const std::string name = gpioBackendName();
#if defined(MARQ_TEST_GPIOD_API)
    EXPECT_NE(name.find("(API v" MARQ_TEST_GPIOD_API ")"), std::string::npos) << name;
#else
    EXPECT_NE(name.find("without libgpiod"), std::string::npos) << name;
#endif
}
