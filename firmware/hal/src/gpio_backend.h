#pragma once
// The libgpiod boundary: one implementation per libgpiod major version
// (gpio_gpiod_v1.cpp, gpio_gpiod_v2.cpp) or none (gpio_unavailable.cpp).
// Everything above it (resolving names, active-low, debounce, safe state)
// is shared, so both versions behave the same. Values here are physical.

#include <memory>
#include <string>
#include <vector>

#include "marq/hal/gpio.h"

namespace marq::hal {

struct RequestSettings {
    LineDirection direction = LineDirection::Input;
    LineBias bias = LineBias::AsIs;
    bool initialPhysical = false;  // outputs
    std::string consumer;
};

class LineRequest {
public:
    virtual ~LineRequest() = default;
    virtual bool physical() = 0;
    virtual void setPhysical(bool value) = 0;
    /// Readable when edge events are queued; -1 for outputs.
    virtual int eventFd() const = 0;
    /// Appends the queued edges (physical level after the edge, monotonic
    /// timestamp) without blocking.
    virtual void readEdges(std::vector<LevelSample>& out) = 0;
};

namespace backend {

std::string name();
GpioChipInfo chipInfo(const std::string& path);
std::unique_ptr<LineRequest> request(const LineAddress& address, const RequestSettings& settings);

}  // namespace backend

/// The /dev/gpiochipN nodes, by number (shared by the backends).
std::vector<std::string> gpioChipPaths();

}  // namespace marq::hal
