#include "marq/capture/frame_pool.h"

#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::capture {

FrameRef::FrameRef(const FrameRef& other) noexcept : slot_(other.slot_) {
    if (slot_ != nullptr) slot_->references.fetch_add(1, std::memory_order_relaxed);
}

FrameRef& FrameRef::operator=(const FrameRef& other) noexcept {
    if (this != &other) {
        // Take the new reference first: other may be the only thing keeping
        // our own slot alive (aliasing through a copy).
        if (other.slot_ != nullptr) other.slot_->references.fetch_add(1, std::memory_order_relaxed);
        reset();
        slot_ = other.slot_;
    }
    return *this;
}

FrameRef& FrameRef::operator=(FrameRef&& other) noexcept {
    if (this != &other) {
        reset();
        slot_ = other.slot_;
        other.slot_ = nullptr;
    }
    return *this;
}

void FrameRef::reset() noexcept {
    if (slot_ == nullptr) return;
    detail::FrameSlot* slot = slot_;
    slot_ = nullptr;
    // acq_rel: the releasing thread's reads of the buffer happen before the
    // buffer is handed back to the producer.
    if (slot->references.fetch_sub(1, std::memory_order_acq_rel) == 1) slot->pool->released(*slot);
}

FramePool::FramePool(std::size_t slots, Recycle recycle)
    : count_(slots),
      slots_(std::make_unique<detail::FrameSlot[]>(slots)),
      recycle_(std::move(recycle)) {
    if (slots == 0) throw Error("a frame pool needs at least one slot");
    for (std::size_t i = 0; i < slots; ++i) {
        slots_[i].pool = this;
        slots_[i].index = i;
    }
}

FramePool::~FramePool() {
    if (const std::size_t held = inUseCount(); held > 0) {
        // A FrameRef outliving its source would point at freed buffers.
        MARQ_LOG(Error) << "frame pool destroyed with " << held << " frames still referenced";
    }
}

std::size_t FramePool::inUseCount() const {
    std::size_t held = 0;
    for (std::size_t i = 0; i < count_; ++i) held += inUse(i) ? 1 : 0;
    return held;
}

std::size_t FramePool::findFree() const {
    for (std::size_t i = 0; i < count_; ++i) {
        if (!inUse(i)) return i;
    }
    return count_;
}

FrameRef FramePool::publish(std::size_t slotIndex) {
    int expected = 0;
    if (slotIndex >= count_ || !slots_[slotIndex].references.compare_exchange_strong(expected, 1)) {
        throw Error("frame pool: slot " + std::to_string(slotIndex) + " published while in use");
    }
    return FrameRef(&slots_[slotIndex]);
}

void FramePool::released(detail::FrameSlot& slot) noexcept {
    if (recycle_) recycle_(slot.index);
}

}  // namespace marq::capture
