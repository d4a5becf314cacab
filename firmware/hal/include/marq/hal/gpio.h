#pragma once
/// \file
/// GPIO lines through the Linux GPIO character device (libgpiod). Lines are
/// named by the board file (board.h) and addressed by chip + offset or by
/// the kernel's line name. Values here are always logical: an active-low
/// line reads true when its pin is low.
///
/// Inputs are requested with edge events on both edges and debounced in
/// software (debounce.h). Outputs have a safe state: they are requested at
/// it, driven back to it by setSafe() and by the destructor, and the board
/// file documents that it is also the state of a released pin, so a crashed
/// or killed process leaves them safe (docs/hal.md, "Safe outputs").
///
/// The libgpiod API is isolated in one source file per major version
/// (v1.6: Debian 12; v2: Yocto); the build picks the one that matches the
/// installed headers. Built without libgpiod (MARQ_WITH_GPIOD=OFF), opening a
/// line throws marq::Error saying so.
///
/// Thread safety: none; one thread owns a GpioLines.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marq/hal/debounce.h"

namespace marq::hal {

enum class LineDirection : std::uint8_t { Input, Output };
enum class LineBias : std::uint8_t { AsIs, Disabled, PullUp, PullDown };

/// One line as the board file declares it.
struct LineSpec {
    /// The program's name for it ("exhibit_switch", "relay").
    std::string name;
    /// "gpiochip0", "/dev/gpiochip0", or a chip label ("pinctrl-bcm2711");
    /// empty with `lineName`: every chip is searched.
    std::string chip;
    /// The offset on the chip, or
    std::optional<unsigned> offset;
    /// the kernel's name for the line ("GPIO17").
    std::string lineName;
    LineDirection direction = LineDirection::Input;
    bool activeLow = false;
    LineBias bias = LineBias::AsIs;
    /// Inputs: software debounce period (0: none).
    std::int64_t debounceNs = 0;
    /// Outputs: the logical value at start, on exit and after a crash.
    bool safeValue = false;
    /// Free text: connector pin, what it drives (board files document pins).
    std::string description;
};

/// Where a line is: the chip's device node and the offset on it.
struct LineAddress {
    std::string chipPath;
    unsigned offset = 0;
    bool operator==(const LineAddress&) const = default;
};

struct GpioLineInfo {
    unsigned offset = 0;
    std::string name;      ///< empty when the kernel gives none
    std::string consumer;  ///< who holds it, if used
    bool used = false;
    bool output = false;
    bool activeLow = false;
};

struct GpioChipInfo {
    std::string path;   ///< /dev/gpiochipN
    std::string name;   ///< gpiochipN
    std::string label;  ///< the driver's label (gpio-sim: the bank label)
    std::vector<GpioLineInfo> lines;
};

/// "libgpiod 1.6.3 (API v1)", or "none (built without libgpiod)".
std::string gpioBackendName();
/// Every GPIO chip, by device number. Empty without libgpiod or chips.
std::vector<GpioChipInfo> listGpioChips();
/// Finds the chip and offset of `spec`. Throws marq::Error naming the line
/// and what was not found (no such chip, label, line name, offset out of range).
LineAddress resolveLine(const LineSpec& spec);

/// Parses a command-line line address: "CHIP:OFFSET" ("gpiochip0:17",
/// "hil-bank:4") or "CHIP:NAME" or a bare line NAME. Throws marq::Error.
LineSpec parseLineAddress(std::string_view text);
std::string_view lineBiasName(LineBias bias);
/// "as-is", "disabled", "pull-up", "pull-down"; false if unknown.
bool parseLineBias(std::string_view text, LineBias& bias);

/// A debounced change on one input of a GpioLines.
struct LineChange {
    std::size_t line = 0;  ///< index into GpioLines::specs()
    StateChange change;
};

class LineRequest;  // the backend's requested line (internal)

class GpioLines {
public:
    /// Requests every line: inputs with both-edge events and their current
    /// level as the debounced state, outputs driven to their safe value.
    /// All or nothing; throws marq::Error naming the line that failed
    /// (e.g. "busy" when another process holds it).
    explicit GpioLines(std::vector<LineSpec> specs, const std::string& consumer = "marq");
    /// Drives every output to its safe value, then releases the lines.
    ~GpioLines();
    GpioLines(const GpioLines&) = delete;
    GpioLines& operator=(const GpioLines&) = delete;

    const std::vector<LineSpec>& specs() const { return specs_; }
    const LineAddress& address(std::size_t line) const;
    /// Index of the line called `name`, if any.
    std::optional<std::size_t> find(std::string_view name) const;

    /// Inputs: the debounced state. Outputs: the value last driven.
    bool get(std::size_t line) const;
    /// The logical level the hardware reads now (no debounce).
    bool read(std::size_t line);
    /// Drives an output (logical value). Throws for an input.
    void set(std::size_t line, bool value);
    /// Every output to its safe value, all tried; throws naming the lines that failed.
    void setSafe();

    /// Waits up to `timeoutNs` (negative: forever) for input edges, feeds
    /// them to the debouncers and returns the changes that settled, oldest
    /// first. Returns early (possibly with nothing) when one of `wakeFds` is
    /// readable, so a signal pipe or another event source can interrupt it.
    std::vector<LineChange> wait(std::int64_t timeoutNs, std::span<const int> wakeFds = {});
    std::vector<LineChange> wait(std::int64_t timeoutNs, int wakeFd) {
        return wait(timeoutNs, std::span<const int>(&wakeFd, wakeFd >= 0 ? 1 : 0));
    }
    /// Edge events seen so far (before debounce), for logs and tests.
    std::uint64_t edgeCount() const { return edges_; }

private:
    std::vector<LineChange> settleAll(std::int64_t nowNs);

    std::vector<LineSpec> specs_;
    std::vector<LineAddress> addresses_;
    std::vector<std::unique_ptr<LineRequest>> requests_;
    std::vector<Debouncer> debouncers_;
    std::vector<bool> values_;
    std::vector<LevelSample> scratch_;
    std::uint64_t edges_ = 0;
};

}  // namespace marq::hal
