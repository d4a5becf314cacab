// Private to the capture room's V4L2 code.
#pragma once

#include <sys/ioctl.h>

#include <cerrno>

namespace marq::capture::v4l2 {

/// ioctl(2) retried while a signal interrupts it (EINTR): a V4L2 call
/// interrupted by marqd's own signals is not a device error.
inline int xioctl(int fd, unsigned long request, void* arg) {
    int r;
    do {
        r = ::ioctl(fd, request, arg);
    } while (r < 0 && errno == EINTR);
    return r;
}

}  // namespace marq::capture::v4l2
