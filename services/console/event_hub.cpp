#include "event_hub.h"

namespace marq::console {

void EventHub::publish(std::string json) {
    {
        const std::lock_guard lock(mutex_);
        ++current_.version;
        current_.json = std::move(json);
    }
    changed_.notify_all();
}

EventHub::Snapshot EventHub::latest() const {
    const std::lock_guard lock(mutex_);
    return current_;
}

std::optional<EventHub::Snapshot> EventHub::waitNewer(std::uint64_t version,
                                                      std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return closed_ || current_.version > version; });
    if (closed_ || current_.version <= version) return std::nullopt;
    return current_;
}

void EventHub::close() {
    {
        const std::lock_guard lock(mutex_);
        closed_ = true;
    }
    changed_.notify_all();
}

bool EventHub::closed() const {
    const std::lock_guard lock(mutex_);
    return closed_;
}

}  // namespace marq::console
