#pragma once
/// \file
/// The page flip in flight on one DRM device: waits for its event (the next
/// frame must not draw into a buffer still being scanned out) and keeps the
/// flips' timing from the events' vblank timestamps.

#include <string>

namespace marq::gfx::kms {

class PageFlips {
public:
    /// `periodNs`: the mode's refresh period (KmsDevice::framePeriodNs()).
    PageFlips(int fd, double periodNs, std::string device);

    /// Pass as drmModeAtomicCommit's user data with DRM_MODE_PAGE_FLIP_EVENT.
    void* userData() { return this; }
    /// A commit with DRM_MODE_PAGE_FLIP_EVENT has been queued.
    void queued() { pending_ = true; }
    bool pending() const { return pending_; }
    /// Blocks until the queued flip's event; no-op without one. Throws
    /// marq::Error when no event comes within a second (display gone).
    void wait();

    /// "N page flips, period P ms; intervals mean A min B max C ms; K of M on
    /// the vblank grid" (within 1 ms of a whole number of periods); empty
    /// before the second flip.
    std::string summary() const;

private:
    static void onFlip(int fd, unsigned int sequence, unsigned int seconds,
                       unsigned int microseconds, unsigned int crtc, void* self);
    void record(double timestampNs);

    int fd_;
    double periodNs_;
    std::string device_;
    bool pending_ = false;
    long flips_ = 0, intervals_ = 0, onVblankGrid_ = 0;
    double sumMs_ = 0, minMs_ = 1e9, maxMs_ = 0, lastNs_ = -1;
};

}  // namespace marq::gfx::kms
