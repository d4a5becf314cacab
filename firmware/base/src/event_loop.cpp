#include "marq/base/event_loop.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>

#include "marq/base/error.h"

namespace marq {
namespace {

// The stop eventfd the signal handler writes; -1 when no loop listens.
// Lock-free, so the handler may read it.
std::atomic<int> signalStopFd{-1};
static_assert(std::atomic<int>::is_always_lock_free);

void writeStop(int fd) noexcept {
    const std::uint64_t one = 1;
    // An eventfd write fails only when the counter would overflow, which
    // 2^64 - 2 stop requests do not reach.
    [[maybe_unused]] const ssize_t n = ::write(fd, &one, sizeof one);
}

void onStopSignal(int) {
    const int saved = errno;  // the interrupted code may be reading errno
    if (const int fd = signalStopFd.load(); fd >= 0) writeStop(fd);
    errno = saved;
}

constexpr std::size_t kStopSlot = 0;
constexpr std::size_t kTimerSlot = 1;
constexpr std::size_t kFirstWatched = 2;

}  // namespace

EventLoop::EventLoop()
    : stop_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)),
      timer_(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK)) {
    if (stop_.get() < 0) throw Error::fromErrno("event loop: eventfd", errno);
    if (timer_.get() < 0) throw Error::fromErrno("event loop: timerfd_create", errno);
    fds_.push_back({stop_.get(), POLLIN, 0});
    fds_.push_back({timer_.get(), POLLIN, 0});
}

EventLoop::~EventLoop() {
    int mine = stop_.get();
    signalStopFd.compare_exchange_strong(mine, -1);
}

void EventLoop::requestStop() noexcept { writeStop(stop_.get()); }

bool EventLoop::stopRequested() const {
    // The eventfd is never read, so it stays readable once written.
    pollfd p{stop_.get(), POLLIN, 0};
    return ::poll(&p, 1, 0) > 0 && (p.revents & POLLIN) != 0;
}

void EventLoop::stopOnSignals() {
    signalStopFd.store(stop_.get());
    struct sigaction action {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    // SA_RESTART: other blocking calls carry on; the eventfd wakes the wait.
    action.sa_flags = SA_RESTART;
    if (sigaction(SIGTERM, &action, nullptr) != 0 || sigaction(SIGINT, &action, nullptr) != 0)
        throw Error::fromErrno("event loop: sigaction", errno);
}

void EventLoop::setTick(std::chrono::milliseconds period) {
    itimerspec spec{};
    const auto ms = period.count();
    spec.it_interval.tv_sec = static_cast<time_t>(ms / 1000);
    spec.it_interval.tv_nsec = static_cast<long>(ms % 1000) * 1'000'000;
    spec.it_value = spec.it_interval;  // first tick one period from now; zero disarms
    if (::timerfd_settime(timer_.get(), 0, &spec, nullptr) != 0)
        throw Error::fromErrno("event loop: timerfd_settime", errno);
}

std::size_t EventLoop::watch(int fd) {
    fds_.push_back({fd, POLLIN, 0});
    return fds_.size() - 1 - kFirstWatched;
}

void EventLoop::rewatch(std::size_t slot, int fd) {
    pollfd& p = fds_.at(kFirstWatched + slot);
    p.fd = fd;  // poll() skips negative descriptors
    p.revents = 0;
}

bool EventLoop::readable(std::size_t slot) const {
    const pollfd& p = fds_.at(kFirstWatched + slot);
    return p.fd >= 0 && (p.revents & (POLLIN | POLLERR | POLLHUP | POLLNVAL)) != 0;
}

Wakeup EventLoop::wait(std::chrono::milliseconds timeout) {
    for (pollfd& p : fds_) p.revents = 0;
    const int ready = ::poll(fds_.data(), fds_.size(), static_cast<int>(timeout.count()));
    Wakeup wakeup;
    if (ready < 0) {
        if (errno == EINTR) return wakeup;
        throw Error::fromErrno("event loop: poll", errno);
    }
    if (ready == 0) {
        wakeup.timedOut = true;
        return wakeup;
    }
    wakeup.stop = (fds_[kStopSlot].revents & POLLIN) != 0;
    if ((fds_[kTimerSlot].revents & POLLIN) != 0) {
        std::uint64_t expirations = 0;
        if (::read(timer_.get(), &expirations, sizeof expirations) ==
            static_cast<ssize_t>(sizeof expirations))
            wakeup.ticks = expirations;
    }
    return wakeup;
}

}  // namespace marq
