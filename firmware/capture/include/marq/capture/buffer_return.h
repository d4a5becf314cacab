#pragma once
/// \file
/// Waiting for a consumer to give a buffer back, for sources whose buffers
/// can all be held downstream (V4L2: with no buffer queued, poll() on the
/// device says POLLERR at once, so waiting on the device would spin).
///
/// The source's pool recycle callback calls notify() after it has handed the
/// buffer back; the source calls waitForFree() when every slot is held. An
/// eventfd is written only while the source waits (at most once per wait),
/// so the usual release costs one atomic exchange, no system call.
///
/// Thread: waitForFree() and fd() on the source's thread; notify() on any
/// thread (wherever the last FrameRef goes). Allocates nothing.

#include <atomic>
#include <cstdint>

#include "marq/base/unique_fd.h"
#include "marq/capture/frame_pool.h"

namespace marq::capture {

class BufferReturn {
public:
    /// Throws marq::Error when no eventfd can be made.
    BufferReturn();

    /// A buffer came back: wakes a waiting source. Never throws.
    void notify() noexcept;

    /// Waits up to `timeoutMs` (-1: no limit) until `pool` has a free slot;
    /// true when it has one. On false the wait stays armed, so fd() becomes
    /// readable on the next return: a caller with its own event loop waits
    /// on fd() and calls again.
    bool waitForFree(const FramePool& pool, int timeoutMs);

    /// Readable once a buffer came back during an armed wait.
    int fd() const { return event_.get(); }

    /// poll() calls made by waitForFree so far: one per wait plus one per
    /// return that still left every slot held (how tests see it does not spin).
    std::uint64_t polls() const { return polls_; }

private:
    void drain();

    UniqueFd event_;
    std::atomic<bool> armed_{false};
    std::uint64_t polls_ = 0;
};

}  // namespace marq::capture
