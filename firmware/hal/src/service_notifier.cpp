#include "marq/hal/service_notifier.h"

#include "marq/base/clock.h"
#include "marq/base/log.h"

#ifdef MARQ_WITH_SYSTEMD
#include <systemd/sd-daemon.h>
#endif

namespace marq::hal {

ServiceNotifier::ServiceNotifier() {
#ifdef MARQ_WITH_SYSTEMD
    std::uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) > 0) {
        watchdogIntervalNs_ = static_cast<std::int64_t>(usec) * 1000;
        MARQ_LOG(Info) << "systemd watchdog every " << usec / 1000 << " ms";
    }
#endif
}

void ServiceNotifier::ready() {
#ifdef MARQ_WITH_SYSTEMD
    sd_notify(0, "READY=1");
#endif
}

void ServiceNotifier::status(const std::string& text) {
#ifdef MARQ_WITH_SYSTEMD
    sd_notifyf(0, "STATUS=%s", text.c_str());
#else
    (void)text;
#endif
}

void ServiceNotifier::watchdog() {
    if (watchdogIntervalNs_ <= 0) return;
    const std::int64_t now = monotonicNs();
    if (now - lastPingNs_ < watchdogIntervalNs_ / 2) return;
    lastPingNs_ = now;
#ifdef MARQ_WITH_SYSTEMD
    sd_notify(0, "WATCHDOG=1");
#endif
}

void ServiceNotifier::stopping() {
#ifdef MARQ_WITH_SYSTEMD
    sd_notify(0, "STOPPING=1");
#endif
}

}  // namespace marq::hal
