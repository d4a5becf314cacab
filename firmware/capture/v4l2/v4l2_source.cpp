#include "marq/capture/v4l2_source.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>

#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/capture/buffer_return.h"
#include "marq/capture/mode_selection.h"
#include "v4l2_ioctl.h"

namespace marq::capture {
namespace {

/// Thrown inside the source when the device went away; never escapes next().
struct DeviceLost {
    int errnum;
};

using v4l2::xioctl;

bool isDeviceGone(int errnum) { return errnum == ENODEV || errnum == EIO || errnum == ENXIO; }

std::string fourccName(std::uint32_t fourcc) {
    std::string s(4, ' ');
    for (int i = 0; i < 4; ++i) s[i] = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    return s;
}

}  // namespace

std::vector<std::uint32_t> v4l2FourccsFor(PixelFormat format) {
    switch (format) {
        case PixelFormat::Grey: return {V4L2_PIX_FMT_GREY};
        case PixelFormat::Nv12: return {V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_NV12M};
        case PixelFormat::Yuv420: return {V4L2_PIX_FMT_YUV420, V4L2_PIX_FMT_YUV420M};
        case PixelFormat::Yuyv: return {V4L2_PIX_FMT_YUYV};
        case PixelFormat::Rgb24: return {V4L2_PIX_FMT_RGB24};
        case PixelFormat::Bgr24: return {V4L2_PIX_FMT_BGR24};
        case PixelFormat::Rgb565: return {V4L2_PIX_FMT_RGB565};
    }
    return {};
}

std::optional<V4l2FormatChoice> chooseV4l2Format(std::span<const PixelFormat> wanted,
                                                 std::span<const std::uint32_t> offered) {
    for (PixelFormat format : wanted) {
        for (std::uint32_t fourcc : v4l2FourccsFor(format)) {
            if (std::find(offered.begin(), offered.end(), fourcc) != offered.end())
                return V4l2FormatChoice{format, fourcc};
        }
    }
    return std::nullopt;
}

/// One streaming session on an open device: its buffers, their mappings and
/// the pool that hands them out. Replaced as a whole when the device is lost.
class V4l2Source::Session {
public:
    /// With `required`, a device that comes up in another mode is refused
    /// before any buffer is allocated (a reconnect must not change the stream).
    Session(const V4l2Config& config, StreamInfo& info, const StreamInfo* required = nullptr);
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    /// Waits up to `timeoutMs` (-1: no limit) for a filled buffer; returns
    /// false on timeout.
    bool waitReadable(int timeoutMs);
    /// Dequeues one buffer without waiting; nullopt when none is ready.
    std::optional<std::size_t> dequeue(std::int64_t& sequence, std::int64_t& timestampNs);
    void queue(std::size_t index);

    FramePool& pool() { return *pool_; }
    BufferReturn& returns() { return returns_; }
    /// Consumers hold every buffer: the driver has none to fill.
    bool exhausted() const { return pool_->inUseCount() == pool_->size(); }
    int fd() const { return fd_; }
    bool multiPlanar() const { return multiPlanar_; }
    /// After this, releases no longer queue buffers (the fd is dead).
    void markLost() { lost_.store(true); }
    bool idle() const { return pool_->inUseCount() == 0; }

private:
    void release() noexcept;
    void fail(const std::string& what) const;
    void configure(const V4l2Config& config, StreamInfo& info, const StreamInfo* required);
    void allocate(const V4l2Config& config, const StreamInfo& info);

    std::filesystem::path device_;
    int fd_ = -1;
    v4l2_buf_type type_ = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    bool multiPlanar_ = false;
    std::uint32_t fourcc_ = 0;
    std::uint32_t bytesPerLine_ = 0;
    int planes_ = 1;
    struct Mapping {
        void* address = MAP_FAILED;
        std::size_t length = 0;
        int dmabuf = -1;
    };
    std::vector<std::array<Mapping, VIDEO_MAX_PLANES>> buffers_;
    BufferReturn returns_;  ///< before pool_: its recycle callback uses it
    std::unique_ptr<FramePool> pool_;
    std::atomic<bool> lost_{false};
    bool streaming_ = false;
};

void V4l2Source::Session::fail(const std::string& what) const {
    throw Error(device_.string() + ": " + what);
}

V4l2Source::Session::Session(const V4l2Config& config, StreamInfo& info, const StreamInfo* required)
    : device_(config.device) {
    fd_ = ::open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw Error::fromErrno("cannot open " + device_.string(), errno);
    try {
        configure(config, info, required);
        allocate(config, info);
        for (std::size_t i = 0; i < buffers_.size(); ++i) queue(i);
        int type = type_;
        if (xioctl(fd_, VIDIOC_STREAMON, &type) < 0)
            fail(std::string("VIDIOC_STREAMON: ") + std::strerror(errno));
        streaming_ = true;
    } catch (...) {
        release();
        throw;
    }
}

V4l2Source::Session::~Session() { release(); }

void V4l2Source::Session::release() noexcept {
    if (fd_ < 0) return;
    if (streaming_) {
        int type = type_;
        xioctl(fd_, VIDIOC_STREAMOFF, &type);
        streaming_ = false;
    }
    for (auto& buffer : buffers_) {
        for (Mapping& m : buffer) {
            if (m.dmabuf >= 0) ::close(m.dmabuf);
            if (m.address != MAP_FAILED) ::munmap(m.address, m.length);
            m = Mapping{};
        }
    }
    buffers_.clear();
    ::close(fd_);
    fd_ = -1;
}

void V4l2Source::Session::configure(const V4l2Config& config, StreamInfo& info,
                                    const StreamInfo* required) {
    v4l2_capability caps{};
    if (xioctl(fd_, VIDIOC_QUERYCAP, &caps) < 0) fail("not a V4L2 device (VIDIOC_QUERYCAP failed)");
    const std::uint32_t deviceCaps =
        (caps.capabilities & V4L2_CAP_DEVICE_CAPS) ? caps.device_caps : caps.capabilities;
    if (deviceCaps & V4L2_CAP_VIDEO_CAPTURE) {
        type_ = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    } else if (deviceCaps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) {
        type_ = V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;
        multiPlanar_ = true;
    } else {
        fail(std::string("'") + reinterpret_cast<const char*>(caps.card) +
             "' is not a video capture device");
    }
    if (!(deviceCaps & V4L2_CAP_STREAMING)) fail("the driver does not support streaming I/O");

    // The first preferred format the device offers.
    std::vector<std::uint32_t> offered;
    v4l2_fmtdesc desc{};
    desc.type = type_;
    for (; xioctl(fd_, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index)
        offered.push_back(desc.pixelformat);
    const auto choice = chooseV4l2Format(config.formats, offered);
    if (!choice) {
        std::string list;
        for (std::uint32_t f : offered) list += (list.empty() ? "" : ", ") + fourccName(f);
        fail("offers none of the configured pixel formats (it has: " + list + ")");
    }
    const PixelFormat chosen = choice->format;
    fourcc_ = choice->fourcc;

    std::vector<FrameSize> modes = config.modes;
    v4l2_frmsizeenum size{};
    size.pixel_format = fourcc_;
    // A configured mode list replaces what the driver claims.
    for (; config.modes.empty() && xioctl(fd_, VIDIOC_ENUM_FRAMESIZES, &size) == 0; ++size.index) {
        if (size.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
            modes.push_back(
                {static_cast<int>(size.discrete.width), static_cast<int>(size.discrete.height)});
        } else {
            break;  // stepwise or continuous: the driver adjusts what we ask for
        }
    }
    FrameSize mode{config.width, config.height};
    if (const auto best = selectMode(modes, mode)) mode = *best;

    v4l2_format format{};
    format.type = type_;
    if (multiPlanar_) {
        format.fmt.pix_mp.width = mode.width;
        format.fmt.pix_mp.height = mode.height;
        format.fmt.pix_mp.pixelformat = fourcc_;
        format.fmt.pix_mp.field = V4L2_FIELD_NONE;
    } else {
        format.fmt.pix.width = mode.width;
        format.fmt.pix.height = mode.height;
        format.fmt.pix.pixelformat = fourcc_;
        format.fmt.pix.field = V4L2_FIELD_NONE;
    }
    if (xioctl(fd_, VIDIOC_S_FMT, &format) < 0)
        fail(std::string("VIDIOC_S_FMT: ") + std::strerror(errno));
    if (multiPlanar_) {
        info.width = static_cast<int>(format.fmt.pix_mp.width);
        info.height = static_cast<int>(format.fmt.pix_mp.height);
        fourcc_ = format.fmt.pix_mp.pixelformat;
        planes_ = format.fmt.pix_mp.num_planes;
        bytesPerLine_ = format.fmt.pix_mp.plane_fmt[0].bytesperline;
    } else {
        info.width = static_cast<int>(format.fmt.pix.width);
        info.height = static_cast<int>(format.fmt.pix.height);
        fourcc_ = format.fmt.pix.pixelformat;
        planes_ = 1;
        bytesPerLine_ = format.fmt.pix.bytesperline;
    }
    bool accepted = false;
    for (std::uint32_t fourcc : v4l2FourccsFor(chosen)) accepted = accepted || fourcc == fourcc_;
    if (!accepted) fail("the driver replaced the pixel format with " + fourccName(fourcc_));
    info.format = chosen;
    info.frameCount = -1;
    if (required && (info.width != required->width || info.height != required->height ||
                     info.format != required->format)) {
        fail("came back as " + std::to_string(info.width) + "x" + std::to_string(info.height) +
             " " + std::string(pixelFormatName(info.format)) +
             ", not the mode the pipeline was built for");
    }

    if (config.fps) {
        v4l2_streamparm parm{};
        parm.type = type_;
        parm.parm.capture.timeperframe = {1, static_cast<std::uint32_t>(*config.fps)};
        if (xioctl(fd_, VIDIOC_S_PARM, &parm) < 0 ||
            !(parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
            MARQ_LOG(Warning) << device_.string()
                              << ": the driver does not take a frame rate; using its default";
        }
    }
    v4l2_streamparm parm{};
    parm.type = type_;
    if (xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0) {
        info.fpsNumerator = static_cast<int>(parm.parm.capture.timeperframe.denominator);
        info.fpsDenominator = static_cast<int>(parm.parm.capture.timeperframe.numerator);
    }

    auto setControl = [&](std::uint32_t id, std::int32_t value, const char* name) {
        v4l2_control control{id, value};
        if (xioctl(fd_, VIDIOC_S_CTRL, &control) < 0) {
            fail(std::string("cannot set control ") + name + " to " + std::to_string(value) + ": " +
                 std::strerror(errno));
        }
    };
    if (config.exposure) {
        setControl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "exposure_auto");
        setControl(V4L2_CID_EXPOSURE_ABSOLUTE, *config.exposure, "exposure");
    }
    if (config.gain) setControl(V4L2_CID_GAIN, *config.gain, "gain");
    if (config.lockAutoExposure)
        setControl(V4L2_CID_3A_LOCK, V4L2_LOCK_EXPOSURE, "auto-exposure lock");
    if (config.rotationDegrees != 0 && config.rotationDegrees != 180)
        fail("rotation " + std::to_string(config.rotationDegrees) +
             " needs a transpose the driver cannot do (0 or 180; flips are possible)");
    const bool rotate180 = config.rotationDegrees == 180;
    // Only touched when asked for: a driver's own default orientation stays.
    if (rotate180 || config.horizontalFlip || config.verticalFlip) {
        setControl(V4L2_CID_HFLIP, rotate180 != config.horizontalFlip ? 1 : 0, "horizontal flip");
        setControl(V4L2_CID_VFLIP, rotate180 != config.verticalFlip ? 1 : 0, "vertical flip");
    }
}

void V4l2Source::Session::allocate(const V4l2Config& config, const StreamInfo& info) {
    v4l2_requestbuffers request{};
    request.count = static_cast<std::uint32_t>(config.buffers);
    request.type = type_;
    request.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_REQBUFS, &request) < 0)
        fail(std::string("VIDIOC_REQBUFS: ") + std::strerror(errno));
    if (request.count < 2)
        fail("the driver gave only " + std::to_string(request.count) + " buffer(s)");
    buffers_.resize(request.count);
    pool_ = std::make_unique<FramePool>(request.count, [this](std::size_t index) {
        // The consumer let go of the frame: hand the buffer back to the driver.
        if (!lost_.load()) queue(index);
        returns_.notify();
    });

    for (std::uint32_t i = 0; i < request.count; ++i) {
        std::array<v4l2_plane, VIDEO_MAX_PLANES> planes{};
        v4l2_buffer buffer{};
        buffer.type = type_;
        buffer.memory = V4L2_MEMORY_MMAP;
        buffer.index = i;
        if (multiPlanar_) {
            buffer.m.planes = planes.data();
            buffer.length = static_cast<std::uint32_t>(planes_);
        }
        if (xioctl(fd_, VIDIOC_QUERYBUF, &buffer) < 0)
            fail(std::string("VIDIOC_QUERYBUF: ") + std::strerror(errno));
        for (int p = 0; p < planes_; ++p) {
            Mapping& m = buffers_[i][p];
            const std::uint32_t offset = multiPlanar_ ? planes[p].m.mem_offset : buffer.m.offset;
            m.length = multiPlanar_ ? planes[p].length : buffer.length;
            m.address = ::mmap(nullptr, m.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, offset);
            if (m.address == MAP_FAILED) fail(std::string("mmap: ") + std::strerror(errno));
            if (config.exportDmabuf) {
                v4l2_exportbuffer exported{};
                exported.type = type_;
                exported.index = i;
                exported.plane = static_cast<std::uint32_t>(p);
                exported.flags = O_CLOEXEC | O_RDONLY;
                if (xioctl(fd_, VIDIOC_EXPBUF, &exported) < 0) {
                    fail(
                        std::string("VIDIOC_EXPBUF (dma-buf export; set dmabuf: false to skip): ") +
                        std::strerror(errno));
                }
                m.dmabuf = exported.fd;
            }
        }

        // The plane layout is fixed per buffer: describe it once.
        Frame& frame = pool_->frameOf(i);
        frame.width = info.width;
        frame.height = info.height;
        frame.format = info.format;
        const auto* base = static_cast<const std::uint8_t*>(buffers_[i][0].address);
        const int stride = static_cast<int>(bytesPerLine_);
        const int lumaBytes = stride * info.height;
        auto plane = [&](int p, const std::uint8_t* data, int planeStride, int step,
                         std::uint32_t offset) {
            const Mapping& m = buffers_[i][std::min(p, planes_ - 1)];
            frame.planes[p] = Plane{data, planeStride, step, m.dmabuf, offset};
        };
        switch (info.format) {
            case PixelFormat::Grey:
                plane(0, base, stride, 1, 0);
                frame.planeCount = 1;
                break;
            case PixelFormat::Yuyv:
            case PixelFormat::Rgb24:
            case PixelFormat::Bgr24:
            case PixelFormat::Rgb565:
                plane(0, base, stride, bytesPerPixel(info.format), 0);
                frame.planeCount = 1;
                break;
            case PixelFormat::Nv12:
                plane(0, base, stride, 1, 0);
                if (planes_ > 1) {
                    plane(1, static_cast<const std::uint8_t*>(buffers_[i][1].address), stride, 1,
                          0);
                } else {
                    plane(1, base + lumaBytes, stride, 1, static_cast<std::uint32_t>(lumaBytes));
                }
                frame.planeCount = 2;
                break;
            case PixelFormat::Yuv420: {
                const int chromaStride = stride / 2;
                const int chromaBytes = chromaStride * ((info.height + 1) / 2);
                plane(0, base, stride, 1, 0);
                if (planes_ > 2) {
                    plane(1, static_cast<const std::uint8_t*>(buffers_[i][1].address), chromaStride,
                          1, 0);
                    plane(2, static_cast<const std::uint8_t*>(buffers_[i][2].address), chromaStride,
                          1, 0);
                } else {
                    plane(1, base + lumaBytes, chromaStride, 1,
                          static_cast<std::uint32_t>(lumaBytes));
                    plane(2, base + lumaBytes + chromaBytes, chromaStride, 1,
                          static_cast<std::uint32_t>(lumaBytes + chromaBytes));
                }
                frame.planeCount = 3;
                break;
            }
        }
    }
}

void V4l2Source::Session::queue(std::size_t index) {
    std::array<v4l2_plane, VIDEO_MAX_PLANES> planes{};
    v4l2_buffer buffer{};
    buffer.type = type_;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = static_cast<std::uint32_t>(index);
    if (multiPlanar_) {
        buffer.m.planes = planes.data();
        buffer.length = static_cast<std::uint32_t>(planes_);
    }
    if (xioctl(fd_, VIDIOC_QBUF, &buffer) < 0) {
        // Called from FrameRef releases too, which must not throw: a lost
        // device is noticed by the next dequeue.
        if (isDeviceGone(errno)) {
            lost_.store(true);
            return;
        }
        MARQ_LOG(Error) << device_.string() << ": VIDIOC_QBUF of buffer " << index << ": "
                        << std::strerror(errno);
    }
}

bool V4l2Source::Session::waitReadable(int timeoutMs) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeoutMs);
    if (r < 0 && errno != EINTR) throw DeviceLost{errno};
    if (r > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL))) {
        // POLLERR also means "no buffer queued"; only a failing dequeue
        // tells a lost device apart, so let dequeue() decide.
        return true;
    }
    return r > 0;
}

std::optional<std::size_t> V4l2Source::Session::dequeue(std::int64_t& sequence,
                                                        std::int64_t& timestampNs) {
    if (lost_.load()) throw DeviceLost{ENODEV};
    std::array<v4l2_plane, VIDEO_MAX_PLANES> planes{};
    v4l2_buffer buffer{};
    buffer.type = type_;
    buffer.memory = V4L2_MEMORY_MMAP;
    if (multiPlanar_) {
        buffer.m.planes = planes.data();
        buffer.length = static_cast<std::uint32_t>(planes_);
    }
    if (xioctl(fd_, VIDIOC_DQBUF, &buffer) < 0) {
        if (errno == EAGAIN) return std::nullopt;
        if (errno == EINVAL && pool_->inUseCount() == pool_->size()) return std::nullopt;
        throw DeviceLost{errno};
    }
    sequence = buffer.sequence;
    timestampNs = static_cast<std::int64_t>(buffer.timestamp.tv_sec) * 1'000'000'000 +
                  static_cast<std::int64_t>(buffer.timestamp.tv_usec) * 1000;
    if (buffer.flags & V4L2_BUF_FLAG_ERROR) {
        // A corrupted frame: give it back and wait for the next one.
        queue(buffer.index);
        return std::nullopt;
    }
    return buffer.index;
}

V4l2Source::V4l2Source(V4l2Config config) : config_(std::move(config)) {
    if (config_.buffers < 2 || config_.buffers > 32)
        throw Error(config_.device.string() + ": buffers must be 2..32, got " +
                    std::to_string(config_.buffers));
    if (config_.formats.empty())
        throw Error(config_.device.string() + ": no pixel format configured");
    reconnectTimer_ = UniqueFd(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK));
    if (reconnectTimer_.get() < 0) throw Error::fromErrno(describe() + ": timerfd_create", errno);
    session_ = std::make_unique<Session>(config_, info_);
    lastFrameNs_ = monotonicNs();
    lastDropLogNs_ = lastFrameNs_;
    MARQ_LOG(Info) << describe() << ": " << info_.width << "x" << info_.height << " "
                   << pixelFormatName(info_.format) << ", " << info_.fpsNumerator << "/"
                   << info_.fpsDenominator << " fps, "
                   << (session_->multiPlanar() ? "multi-planar" : "single-planar") << " mmap"
                   << (config_.exportDmabuf ? " + dma-buf" : "");
}

V4l2Source::~V4l2Source() = default;

const StreamInfo& V4l2Source::info() const { return info_; }

std::string V4l2Source::describe() const { return "v4l2:" + config_.device.string(); }

int V4l2Source::waitFd() const {
    if (!session_) return reconnectTimer_.get();
    // With no buffer queued the device polls POLLERR at once: wait for a
    // buffer to come back instead.
    return session_->exhausted() ? session_->returns().fd() : session_->fd();
}

CaptureCounters V4l2Source::captureCounters() const {
    return {counters_.frames, counters_.dropped + counters_.driverDropped,
            counters_.stalls + counters_.bufferStalls};
}

SourceHealth V4l2Source::health() const {
    return {session_ ? SourceState::Streaming : SourceState::Lost, counters_.reconnectAttempts};
}

void V4l2Source::deviceLost(int errnum, FrameRef& out) {
    MARQ_LOG(Error) << describe() << ": device lost (" << std::strerror(errnum)
                    << "); reconnecting";
    session_->markLost();
    // Our caller's previous frame is the usual last user of the old
    // buffers: let it go so the old device node can close before the
    // driver comes back (otherwise it re-registers under a new name).
    out.reset();
    retired_.push_back(std::move(session_));
    std::erase_if(retired_, [](const std::unique_ptr<Session>& old) { return old->idle(); });
    // The first attempt at once, then 100 ms doubling up to maxBackoff.
    outageAttempts_ = 0;
    backoff_ = std::chrono::milliseconds(100);
    scheduleAttempt(monotonicNs());
}

void V4l2Source::scheduleAttempt(std::int64_t atNs) {
    nextAttemptNs_ = atNs;
    itimerspec spec{};
    spec.it_value.tv_sec = static_cast<time_t>(atNs / 1'000'000'000);
    spec.it_value.tv_nsec = static_cast<long>(atNs % 1'000'000'000);
    if (spec.it_value.tv_sec == 0 && spec.it_value.tv_nsec == 0) spec.it_value.tv_nsec = 1;
    if (::timerfd_settime(reconnectTimer_.get(), TFD_TIMER_ABSTIME, &spec, nullptr) != 0)
        throw Error::fromErrno(describe() + ": timerfd_settime", errno);
}

bool V4l2Source::tryReconnect() {
    std::uint64_t expirations = 0;
    [[maybe_unused]] const ssize_t n =
        ::read(reconnectTimer_.get(), &expirations, sizeof expirations);
    ++counters_.reconnectAttempts;
    ++outageAttempts_;
    try {
        StreamInfo fresh = info_;
        session_ = std::make_unique<Session>(config_, fresh, &info_);
        ++counters_.reconnects;
        sessionBase_ = expectedSequence_;
        lastFrameNs_ = monotonicNs();
        MARQ_LOG(Notice) << describe() << ": streaming again after " << outageAttempts_
                         << " attempt(s)";
        return true;
    } catch (const Error& e) {
        // Logged once per doubling so a long outage does not flood the journal.
        const std::uint64_t failed = outageAttempts_ - 1;
        if ((failed & (failed - 1)) == 0) {
            MARQ_LOG(Warning) << e.what() << "; retrying";
        }
    }
    scheduleAttempt(monotonicNs() + std::chrono::nanoseconds(backoff_).count());
    backoff_ = std::min(backoff_ * 2, config_.maxBackoff);
    return false;
}

void V4l2Source::noteWaiting(std::int64_t nowNs) {
    // A device that is there but sends nothing: said every frameTimeout.
    const std::int64_t waited = nowNs - lastFrameNs_;
    if (waited < std::chrono::nanoseconds(config_.frameTimeout).count()) return;
    ++counters_.stalls;
    MARQ_LOG(Warning) << describe() << ": no frame for " << waited / 1'000'000 << " ms";
    lastFrameNs_ = nowNs;
}

void V4l2Source::noteSequence(std::int64_t driverSequence) {
    const std::int64_t sequence = sessionBase_ + driverSequence;
    if (sequence > expectedSequence_)
        counters_.driverDropped += static_cast<std::uint64_t>(sequence - expectedSequence_);
    expectedSequence_ = sequence + 1;
}

void V4l2Source::noteDrops(std::int64_t nowNs) {
    const std::uint64_t dropped = counters_.dropped + counters_.driverDropped;
    if (dropped == droppedAtLastLog_) return;
    const std::int64_t interval = std::chrono::nanoseconds(config_.dropLogInterval).count();
    // The first drop is said at once, later ones once per interval.
    if (droppedAtLastLog_ != 0 && nowNs - lastDropLogNs_ < interval) return;
    if (LogLevel::Warning <= logLevel()) {
        // Formatted on the stack: this runs inside next(), which allocates
        // nothing per frame (the capture-zero-copy scenario counts it).
        char line[512];
        std::snprintf(
            line, sizeof line,
            "v4l2:%s: %llu frame(s) dropped in the last %lld s (%llu of %llu in all: %llu "
            "by the driver, %llu superseded by newer ones)",
            config_.device.c_str(), static_cast<unsigned long long>(dropped - droppedAtLastLog_),
            static_cast<long long>((nowNs - lastDropLogNs_ + 500'000'000) / 1'000'000'000),
            static_cast<unsigned long long>(dropped),
            static_cast<unsigned long long>(dropped + counters_.frames),
            static_cast<unsigned long long>(counters_.driverDropped),
            static_cast<unsigned long long>(counters_.dropped));
        logLine(LogLevel::Warning, line);
    }
    droppedAtLastLog_ = dropped;
    lastDropLogNs_ = nowNs;
}

namespace {

constexpr std::int64_t kNoDeadline = std::numeric_limits<std::int64_t>::max();

/// Milliseconds left until `deadlineNs` for poll(): -1 without a deadline,
/// rounded up so a wait never ends just before it.
int msUntil(std::int64_t deadlineNs, std::int64_t nowNs) {
    if (deadlineNs == kNoDeadline) return -1;
    if (deadlineNs <= nowNs) return 0;
    return static_cast<int>(std::min<std::int64_t>((deadlineNs - nowNs + 999'999) / 1'000'000,
                                                   std::numeric_limits<int>::max()));
}

}  // namespace

bool V4l2Source::waitForBuffer(std::int64_t deadlineNs) {
    if (!starved_) {
        starved_ = true;
        ++counters_.bufferStalls;
        // A consumer that keeps every buffer but one can starve the driver
        // once a frame: said at most once per dropLogInterval.
        const std::int64_t now = monotonicNs();
        const std::int64_t interval = std::chrono::nanoseconds(config_.dropLogInterval).count();
        if (stallsAtLastLog_ == 0 || now - lastStallLogNs_ >= interval) {
            MARQ_LOG(Warning) << describe() << ": consumers hold all " << session_->pool().size()
                              << " buffers; the driver has none to fill, waiting for one back ("
                              << counters_.bufferStalls - stallsAtLastLog_
                              << " time(s) since the last such line)";
            stallsAtLastLog_ = counters_.bufferStalls;
            lastStallLogNs_ = now;
        }
    }
    return session_->returns().waitForFree(session_->pool(), msUntil(deadlineNs, monotonicNs()));
}

NextResult V4l2Source::next(FrameRef& out, std::chrono::milliseconds timeout) {
    const std::int64_t start = monotonicNs();
    const std::int64_t deadline =
        timeout.count() < 0 ? kNoDeadline : start + std::chrono::nanoseconds(timeout).count();
    for (;;) {
        std::erase_if(retired_, [](const std::unique_ptr<Session>& s) { return s->idle(); });
        const std::int64_t now = monotonicNs();
        if (!session_) {
            // Lost: one open attempt when it is due, else wait for its time
            // (the timerfd) as long as the timeout allows.
            if (now >= nextAttemptNs_ && tryReconnect()) continue;
            pollfd p{reconnectTimer_.get(), POLLIN, 0};
            if (::poll(&p, 1, msUntil(deadline, monotonicNs())) <= 0) return NextResult::NotYet;
            continue;
        }
        try {
            if (session_->exhausted()) {
                if (!waitForBuffer(deadline)) return NextResult::NotYet;
                continue;
            }
            if (!session_->waitReadable(msUntil(deadline, now))) {
                noteWaiting(monotonicNs());
                return NextResult::NotYet;
            }
            // Keep only the newest of everything that is ready; the rest goes
            // straight back to the driver.
            std::optional<std::size_t> newest;
            std::int64_t timestampNs = 0;
            for (;;) {
                std::int64_t driverSequence = 0, t = 0;
                const auto index = session_->dequeue(driverSequence, t);
                if (!index) break;
                noteSequence(driverSequence);
                if (newest) {
                    session_->queue(*newest);
                    ++counters_.dropped;
                }
                newest = index;
                timestampNs = t;
            }
            if (!newest) {
                if (monotonicNs() >= deadline) return NextResult::NotYet;
                continue;
            }
            if (counters_.frames == 0) firstTimestampNs_ = timestampNs;
            Frame& frame = session_->pool().frameOf(*newest);
            frame.sequence = counters_.frames;
            frame.captureSequence = expectedSequence_ - 1;
            frame.timestampNs = timestampNs - firstTimestampNs_;
            frame.dequeuedNs = monotonicNs();
            lastFrameNs_ = frame.dequeuedNs;
            starved_ = false;
            ++counters_.frames;
            noteDrops(frame.dequeuedNs);
            out = session_->pool().publish(*newest);
            return NextResult::Frame;
        } catch (const DeviceLost& lost) {
            deviceLost(lost.errnum, out);
            return NextResult::NotYet;
        }
    }
}

}  // namespace marq::capture
