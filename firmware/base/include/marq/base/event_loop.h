#pragma once
/// \file
/// One wait for everything a daemon's main loop reacts to: the file
/// descriptors it watches (a camera, input devices, a control FIFO), a
/// periodic timer (a timerfd: watchdog, telemetry heartbeat, animation) and
/// a stop request (an eventfd that SIGTERM/SIGINT write). Modelled on
/// rpicam-apps' event loop: a wait returns with what happened — a watched
/// descriptor became readable, the timer ticked, a stop was asked for, or
/// the timeout passed — and the caller decides.
///
/// Thread: one thread waits; requestStop() may be called from any thread
/// and from a signal handler. Allocation: watch() may allocate; wait()
/// allocates nothing. Errors: marq::Error naming the call and errno.

#include <poll.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "marq/base/unique_fd.h"

namespace marq {

/// What ended one EventLoop::wait().
struct Wakeup {
    bool stop = false;        ///< a stop was requested (stays set from then on)
    std::uint64_t ticks = 0;  ///< timer periods that passed since the last wait saw them
    bool timedOut = false;    ///< nothing happened within the timeout
};

class EventLoop {
public:
    /// Wait without limit.
    static constexpr std::chrono::milliseconds kForever{-1};

    /// Makes the stop eventfd and the (disarmed) timerfd.
    EventLoop();
    /// Disconnects stopOnSignals() from this loop.
    ~EventLoop();
    EventLoop(const EventLoop&) = delete;
    EventLoop& operator=(const EventLoop&) = delete;

    /// Asks the loop to stop: every wait from now on returns with stop set.
    /// Async-signal-safe (one write(2) to the eventfd).
    void requestStop() noexcept;
    /// True once requestStop() was called (does not wait).
    bool stopRequested() const;
    /// The stop eventfd (readable once a stop is requested), for a call that
    /// waits on its own (hal::GpioLines::wait) to be woken by it too.
    int stopFd() const { return stop_.get(); }
    /// SIGTERM and SIGINT call requestStop() on this loop (one loop per
    /// process; the last one installed wins).
    void stopOnSignals();

    /// Ticks every `period` from now on (timerfd, CLOCK_MONOTONIC); zero
    /// stops the timer. Ticks missed while the caller was busy are counted,
    /// not queued: Wakeup::ticks says how many periods passed.
    void setTick(std::chrono::milliseconds period);

    /// Watches `fd` for POLLIN from the next wait on; -1 keeps the slot
    /// empty. Returns the slot for readable() and rewatch(). Borrowed: the
    /// caller keeps the descriptor open while it is watched.
    std::size_t watch(int fd);
    /// Puts another descriptor (or -1: none) into a slot, e.g. a camera's
    /// new device node after a reconnect.
    void rewatch(std::size_t slot, int fd);
    /// After a wait: the slot's descriptor was readable (or reported an
    /// error or hang-up, which its owner's read will tell apart).
    bool readable(std::size_t slot) const;

    /// Waits until a watched descriptor is readable, the timer ticks, a stop
    /// is requested, or `timeout` passes (kForever: no limit; zero: only
    /// looks). Returns at once when one of them has happened already. EINTR
    /// returns an empty Wakeup (the caller loops).
    Wakeup wait(std::chrono::milliseconds timeout);

private:
    UniqueFd stop_;
    UniqueFd timer_;
    /// pollfd entries: [0] stop, [1] timer, then the watched slots.
    std::vector<pollfd> fds_;
};

}  // namespace marq
