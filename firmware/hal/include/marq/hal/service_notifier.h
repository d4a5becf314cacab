#pragma once
/// \file
/// The service manager's view of marqd: readiness, status text and the
/// watchdog (sd_notify). Without systemd (or when built without libsystemd)
/// every call is a no-op, so marqd runs the same from a terminal.

#include <cstdint>
#include <string>

namespace marq::hal {

class ServiceNotifier {
public:
    ServiceNotifier();

    /// READY=1, once the first frame has gone through the pipeline.
    void ready();
    void status(const std::string& text);
    /// WATCHDOG=1, rate-limited to half the configured WatchdogSec; call it
    /// from the frame loop so a stuck loop is what trips the watchdog.
    void watchdog();
    void stopping();

    bool watchdogEnabled() const { return watchdogIntervalNs_ > 0; }

private:
    std::int64_t watchdogIntervalNs_ = 0;
    std::int64_t lastPingNs_ = 0;
};

}  // namespace marq::hal
