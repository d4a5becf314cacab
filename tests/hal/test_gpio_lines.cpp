// GpioLines' safe states on the fake chip (fake_gpio_backend.h): outputs are
// requested at their safe level, set() is logical, setSafe() and the
// destructor drive the safe level before the lines are released, and one
// line the chip refuses does not leave the others unsafe. The same on a
// real chip (gpio-sim, pulled toward the unsafe side): hil/scenarios/gpio-safe.sh.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "fake_gpio_backend.h"
#include "marq/base/error.h"
#include "marq/hal/gpio.h"

namespace {

using marq::hal::GpioLines;
using marq::hal::LineDirection;
using marq::hal::LineSpec;
namespace fake = marq::hal::fake;
using Event = fake::LineEvent;

LineSpec line(const char* name, unsigned offset, LineDirection direction, bool activeLow = false,
              bool safe = false) {
    LineSpec s;
    s.name = name;
    s.chip = fake::kChipPath;
    s.offset = offset;
    s.direction = direction;
    s.activeLow = activeLow;
    s.safeValue = safe;
    return s;
}

// Both safe states on both polarities, at offsets 0..3. Safe is logical, so
// the safe pin level is high for "active on active-high" and for "inactive
// on active-low".
std::vector<LineSpec> fourOutputs() {
    return {line("relay", 0, LineDirection::Output, false, false),
            line("lamp_low", 1, LineDirection::Output, true, false),
            line("mute", 2, LineDirection::Output, false, true),
            line("mute_low", 3, LineDirection::Output, true, true)};
}
constexpr bool kSafePin[] = {false, true, true, false};

class GpioLinesSafe : public ::testing::Test {
protected:
    void SetUp() override { fake::reset(); }
};

TEST_F(GpioLinesSafe, RequestsEveryOutputAtItsSafeLevel) {
    GpioLines lines(fourOutputs());
    ASSERT_EQ(fake::chip().events.size(), 4u);
    for (unsigned i = 0; i < 4; ++i) {
        SCOPED_TRACE(lines.specs()[i].name);
        EXPECT_EQ(fake::chip().events[i], (Event{Event::Requested, i, kSafePin[i]}));
        EXPECT_EQ(lines.get(i), lines.specs()[i].safeValue);
        EXPECT_EQ(fake::setsOf(i), "");  // no glitch: nothing set after the request
    }
}

TEST_F(GpioLinesSafe, SetIsLogical) {
    GpioLines lines(fourOutputs());
    for (unsigned i = 0; i < 4; ++i) lines.set(i, true);
    EXPECT_EQ(fake::setsOf(0) + fake::setsOf(1) + fake::setsOf(2) + fake::setsOf(3), "1010");
    for (unsigned i = 0; i < 4; ++i) EXPECT_TRUE(lines.get(i));
}

TEST_F(GpioLinesSafe, SetSafeDrivesTheSafeLevel) {
    GpioLines lines(fourOutputs());
    for (unsigned i = 0; i < 4; ++i) lines.set(i, !lines.specs()[i].safeValue);
    lines.setSafe();
    for (unsigned i = 0; i < 4; ++i) {
        SCOPED_TRACE(lines.specs()[i].name);
        EXPECT_EQ(fake::chip().physical[i], kSafePin[i]);
        EXPECT_EQ(lines.get(i), lines.specs()[i].safeValue);
    }
}

// What SIGTERM does to marq gpio set and marq-exhibitd: the destructor.
TEST_F(GpioLinesSafe, DestructorDrivesTheSafeLevelBeforeReleasing) {
    {
        GpioLines lines(fourOutputs());
        for (unsigned i = 0; i < 4; ++i) lines.set(i, !lines.specs()[i].safeValue);
        fake::chip().events.clear();
    }
    const auto& events = fake::chip().events;
    for (unsigned i = 0; i < 4; ++i) {
        SCOPED_TRACE(i);
        const auto released =
            std::find(events.begin(), events.end(), Event{Event::Released, i, false});
        ASSERT_NE(released, events.end());
        const auto lastSet =
            std::find_if(std::make_reverse_iterator(released), events.rend(),
                         [&](const Event& e) { return e.kind == Event::Set && e.offset == i; });
        ASSERT_NE(lastSet, events.rend()) << "released without being driven safe";
        EXPECT_EQ(lastSet->physical, kSafePin[i]);
    }
}

TEST_F(GpioLinesSafe, ALineTheChipRefusesDoesNotLeaveTheOthersUnsafe) {
    GpioLines lines(fourOutputs());
    for (unsigned i = 0; i < 4; ++i) lines.set(i, !lines.specs()[i].safeValue);
    fake::chip().failingSets = {0, 2};
    try {
        lines.setSafe();
        ADD_FAILURE() << "setSafe() did not report the lines it could not drive";
    } catch (const marq::Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("line 'relay': cannot set fake offset 0: EIO"), std::string::npos)
            << what;
        EXPECT_NE(what.find("line 'mute': cannot set fake offset 2: EIO"), std::string::npos)
            << what;
        EXPECT_EQ(what.find("lamp_low"), std::string::npos) << what;
    }
    EXPECT_EQ(fake::chip().physical[1], kSafePin[1]);
    EXPECT_EQ(fake::chip().physical[3], kSafePin[3]);
    EXPECT_NE(fake::chip().physical[0], kSafePin[0]);  // still where the chip left it
}

TEST_F(GpioLinesSafe, DestructorDrivesTheRestWhenALineFails) {
    {
        GpioLines lines(fourOutputs());
        for (unsigned i = 0; i < 4; ++i) lines.set(i, !lines.specs()[i].safeValue);
        fake::chip().failingSets = {0};
    }  // logs the failure, does not throw
    for (unsigned i = 1; i < 4; ++i) EXPECT_EQ(fake::chip().physical[i], kSafePin[i]) << i;
}

TEST_F(GpioLinesSafe, InputsAreNeverDriven) {
    fake::chip().physical[5] = true;
    GpioLines lines({line("switch", 5, LineDirection::Input, true),
                     line("relay", 0, LineDirection::Output, false, false)});
    EXPECT_FALSE(lines.get(0));  // active-low input at a high pin: off
    EXPECT_THROW(lines.set(0, true), marq::Error);
    lines.setSafe();
    EXPECT_EQ(fake::setsOf(5), "");
    EXPECT_EQ(fake::setsOf(0), "0");
}

}  // namespace
