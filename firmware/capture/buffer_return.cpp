#include "marq/capture/buffer_return.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>

#include "marq/base/clock.h"
#include "marq/base/error.h"

namespace marq::capture {

BufferReturn::BufferReturn() : event_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {
    if (event_.get() < 0) throw Error::fromErrno("buffer return: eventfd", errno);
}

void BufferReturn::notify() noexcept {
    if (!armed_.exchange(false)) return;
    const std::uint64_t one = 1;
    // EAGAIN only when the counter is full, and then it is readable anyway.
    [[maybe_unused]] const ssize_t n = ::write(event_.get(), &one, sizeof one);
}

void BufferReturn::drain() {
    std::uint64_t count = 0;
    [[maybe_unused]] const ssize_t n = ::read(event_.get(), &count, sizeof count);
}

bool BufferReturn::waitForFree(const FramePool& pool, int timeoutMs) {
    const std::int64_t start = monotonicNs();
    for (;;) {
        drain();
        // Armed before looking, so a release between the look and poll()
        // still writes the eventfd.
        armed_.store(true);
        if (pool.findFree() != pool.size()) {
            armed_.store(false);
            return true;
        }
        int left = -1;
        if (timeoutMs >= 0) {
            const std::int64_t spentMs = (monotonicNs() - start) / 1'000'000;
            left = static_cast<int>(timeoutMs - spentMs);
            if (left < 0) left = 0;
        }
        ++polls_;
        pollfd p{event_.get(), POLLIN, 0};
        const int r = ::poll(&p, 1, left);
        if (r < 0 && errno != EINTR) throw Error::fromErrno("buffer return: poll", errno);
        if (r == 0) return pool.findFree() != pool.size();
    }
}

}  // namespace marq::capture
