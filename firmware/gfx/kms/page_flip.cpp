#include "kms/page_flip.h"

#include <poll.h>
#include <xf86drm.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <sstream>
#include <utility>

#include "marq/base/error.h"

namespace marq::gfx::kms {
namespace {

// A flip that takes longer than this means the display is gone.
constexpr int kFlipTimeoutMs = 1000;

}  // namespace

PageFlips::PageFlips(int fd, double periodNs, std::string device)
    : fd_(fd), periodNs_(periodNs), device_(std::move(device)) {}

void PageFlips::wait() {
    while (pending_) {
        pollfd pfd{fd_, POLLIN, 0};
        const int ready = poll(&pfd, 1, kFlipTimeoutMs);
        if (ready < 0 && errno == EINTR) continue;
        if (ready <= 0) {
            pending_ = false;
            throw Error("kms: no page-flip event within " + std::to_string(kFlipTimeoutMs) +
                        " ms on " + device_);
        }
        drmEventContext events{};
        events.version = 3;
        events.page_flip_handler2 = &PageFlips::onFlip;
        drmHandleEvent(fd_, &events);
    }
}

void PageFlips::onFlip(int /*fd*/, unsigned int /*sequence*/, unsigned int seconds,
                       unsigned int microseconds, unsigned int /*crtc*/, void* self) {
    auto* flips = static_cast<PageFlips*>(self);
    flips->pending_ = false;
    flips->record(seconds * 1e9 + microseconds * 1e3);
}

void PageFlips::record(double timestampNs) {
    ++flips_;
    if (lastNs_ >= 0) {
        const double interval = timestampNs - lastNs_;
        const double ms = interval / 1e6;
        ++intervals_;
        sumMs_ += ms;
        minMs_ = std::min(minMs_, ms);
        maxMs_ = std::max(maxMs_, ms);
        if (periodNs_ > 0) {
            const double periods = std::round(interval / periodNs_);
            if (periods >= 1 && std::abs(interval - periods * periodNs_) < 1e6) ++onVblankGrid_;
        }
    }
    lastNs_ = timestampNs;
}

std::string PageFlips::summary() const {
    if (intervals_ == 0) return {};
    std::ostringstream out;
    out << flips_ << " page flips, period " << periodNs_ / 1e6 << " ms; intervals mean "
        << sumMs_ / static_cast<double>(intervals_) << " min " << minMs_ << " max " << maxMs_
        << " ms; " << onVblankGrid_ << " of " << intervals_ << " on the vblank grid";
    return out.str();
}

}  // namespace marq::gfx::kms
