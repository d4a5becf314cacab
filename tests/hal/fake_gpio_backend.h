#pragma once
// A stand-in for the libgpiod boundary (firmware/hal/src/gpio_backend.h):
// one chip, /dev/fake-gpiochip, whose lines keep their physical level and a
// log of what was done to them, so tests see what GpioLines drove and in
// which order, on the host without a GPIO chip. Linked instead of a
// gpio_gpiod_v*.cpp backend (tests/hal/CMakeLists.txt, test_gpio_lines).
//
// Thread safety: none; one test at a time.

#include <set>
#include <string>
#include <vector>

namespace marq::hal::fake {

inline constexpr const char* kChipPath = "/dev/fake-gpiochip";
inline constexpr unsigned kLines = 8;

/// One thing done to a line, in the order it was done.
struct LineEvent {
    enum Kind { Requested, Set, Released } kind;
    unsigned offset;
    bool physical;  ///< Requested: the initial level (outputs); Set: the level
    bool operator==(const LineEvent&) const = default;
};

struct Chip {
    bool physical[kLines] = {};
    std::vector<LineEvent> events;
    /// Offsets whose setPhysical() throws marq::Error (a chip refusing).
    std::set<unsigned> failingSets;
};

/// The chip the backend serves; reset() before each test.
Chip& chip();
void reset();
/// The Set events of one line, as physical levels ("0 1 0").
std::string setsOf(unsigned offset);

}  // namespace marq::hal::fake
