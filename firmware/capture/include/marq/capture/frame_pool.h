#pragma once
/// \file
/// Frames as reference-counted handles on the source's buffers.
///
/// A source owns a FramePool with one slot per buffer (a driver buffer, a
/// region of a mapped file). Publishing a slot hands out a FrameRef; copies of
/// it share the slot, and when the last one is released the pool's recycle
/// callback gives the buffer back (for V4L2: queues it to the driver again).
/// Nothing is allocated per frame: slots are made once, the count is
/// intrusive.
///
/// Thread safety: FrameRef copies and releases may happen on any thread; the
/// recycle callback runs on the thread that drops the last reference. The pool
/// must outlive every FrameRef taken from it.

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>

#include "marq/capture/frame.h"

namespace marq::capture {

class FramePool;

namespace detail {
struct FrameSlot {
    Frame frame;
    std::atomic<int> references{0};
    FramePool* pool = nullptr;
    std::size_t index = 0;
};
}  // namespace detail

class FrameRef {
public:
    FrameRef() = default;
    FrameRef(const FrameRef& other) noexcept;
    FrameRef(FrameRef&& other) noexcept : slot_(other.slot_) { other.slot_ = nullptr; }
    FrameRef& operator=(const FrameRef& other) noexcept;
    FrameRef& operator=(FrameRef&& other) noexcept;
    ~FrameRef() { reset(); }

    /// Drops this reference (the buffer is recycled if it was the last).
    void reset() noexcept;

    explicit operator bool() const { return slot_ != nullptr; }
    const Frame& operator*() const { return slot_->frame; }
    const Frame* operator->() const { return &slot_->frame; }
    /// The slot (buffer index) in its pool; for sources and tests.
    std::size_t slotIndex() const { return slot_->index; }
    int useCount() const { return slot_ ? slot_->references.load() : 0; }

private:
    friend class FramePool;
    explicit FrameRef(detail::FrameSlot* slot) : slot_(slot) {}
    detail::FrameSlot* slot_ = nullptr;
};

class FramePool {
public:
    using Recycle = std::function<void(std::size_t slotIndex)>;

    /// `slots` buffers; `recycle` (may be empty) is called when a published
    /// slot's last reference goes.
    FramePool(std::size_t slots, Recycle recycle);
    ~FramePool();
    FramePool(const FramePool&) = delete;
    FramePool& operator=(const FramePool&) = delete;

    std::size_t size() const { return count_; }
    /// The frame description of a slot, for the source to fill before publish().
    /// Only valid to change while the slot is not in use.
    Frame& frameOf(std::size_t slotIndex) { return slots_[slotIndex].frame; }
    bool inUse(std::size_t slotIndex) const { return slots_[slotIndex].references.load() > 0; }
    std::size_t inUseCount() const;
    /// A slot nobody holds, or size() when every slot is in use.
    std::size_t findFree() const;

    /// Hands out the first reference to a free slot. Throws marq::Error if the
    /// slot is still in use (a source bug, not an input error).
    FrameRef publish(std::size_t slotIndex);

private:
    friend class FrameRef;
    void released(detail::FrameSlot& slot) noexcept;

    std::size_t count_;
    std::unique_ptr<detail::FrameSlot[]> slots_;
    Recycle recycle_;
};

}  // namespace marq::capture
