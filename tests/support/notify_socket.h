#pragma once
// A datagram socket that stands in for systemd's $NOTIFY_SOCKET: what a
// service sends with sd_notify (READY=1, WATCHDOG=1, STATUS=...) arrives
// here, timestamped on arrival.

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "marq/base/clock.h"

namespace marq::testing {

struct NotifyMessage {
    std::int64_t atNs;
    std::string text;
};

class NotifySocket {
public:
    /// Binds `name` in the test's temporary directory.
    explicit NotifySocket(const std::string& name) {
        path_ = (std::filesystem::path(::testing::TempDir()) / name).string();
        std::filesystem::remove(path_);
        fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        sockaddr_un addr{};
        addr.sun_family = AF_UNIX;
        std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path_.c_str());
        bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    }
    ~NotifySocket() { ::close(fd_); }
    NotifySocket(const NotifySocket&) = delete;
    NotifySocket& operator=(const NotifySocket&) = delete;

    bool bound() const { return bound_; }
    const std::string& path() const { return path_; }

    /// Appends what has arrived (read promptly: the time is the reading's).
    void drain(std::vector<NotifyMessage>& out) const {
        char buffer[512];
        for (;;) {
            const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
            if (n <= 0) return;
            out.push_back({monotonicNs(), std::string(buffer, static_cast<std::size_t>(n))});
        }
    }
    /// Polls for `durationNs`, every millisecond.
    void collect(std::int64_t durationNs, std::vector<NotifyMessage>& out) const {
        const std::int64_t end = monotonicNs() + durationNs;
        while (monotonicNs() < end) {
            drain(out);
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        drain(out);
    }

private:
    std::string path_;
    int fd_ = -1;
    bool bound_ = false;
};

}  // namespace marq::testing
