#pragma once
// The newest venue snapshot (JSON), handed from the thread that talks to the
// state server and the telemetry topic to the HTTP threads: every page's
// event stream waits here for the next version.
//
// Thread safety: all members lock; wait() blocks the calling HTTP thread.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

namespace marq::console {

class EventHub {
public:
    struct Snapshot {
        std::uint64_t version = 0;
        std::string json;
    };

    /// A new snapshot; wakes every waiter.
    void publish(std::string json);
    Snapshot latest() const;
    /// The first snapshot newer than `version`, waiting up to `timeout`;
    /// nullopt on timeout or once closed.
    std::optional<Snapshot> waitNewer(std::uint64_t version, std::chrono::milliseconds timeout);
    /// Ends every wait (shutdown: the HTTP server joins its threads).
    void close();
    bool closed() const;

private:
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    Snapshot current_;
    bool closed_ = false;
};

}  // namespace marq::console
