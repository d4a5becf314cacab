#include "marq/capture/libcamera_source.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include "libcamera_compat.h"
#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/base/unique_fd.h"
#include "marq/capture/camera_list.h"
#include "marq/capture/frame_pool.h"

namespace marq::capture {

namespace lc = libcamera;

namespace {

// DRM's (and so libcamera's) RGB names give the order within a
// little-endian word, most significant first: RGB888 is B, G, R in memory
// (marq's Bgr24), BGR888 is R, G, B (marq's Rgb24); RGB565 is the
// little-endian 5-6-5 word of V4L2's RGBP.
lc::PixelFormat libcameraFormatOf(PixelFormat format) {
    switch (format) {
        case PixelFormat::Grey: return lc::formats::R8;
        case PixelFormat::Nv12: return lc::formats::NV12;
        case PixelFormat::Yuv420: return lc::formats::YUV420;
        case PixelFormat::Yuyv: return lc::formats::YUYV;
        case PixelFormat::Rgb24: return lc::formats::BGR888;
        case PixelFormat::Bgr24: return lc::formats::RGB888;
        case PixelFormat::Rgb565: return lc::formats::RGB565;
    }
    return {};
}

std::optional<PixelFormat> marqFormatOf(const lc::PixelFormat& format) {
    for (PixelFormat f : kAllPixelFormats)
        if (libcameraFormatOf(f) == format) return f;
    return std::nullopt;
}

}  // namespace

class LibcameraSource::Impl {
public:
    Impl(LibcameraConfig cfg, LibcameraCounters& countersRef);
    ~Impl();

    NextResult next(FrameRef& out, std::chrono::milliseconds timeout);
    int readyFd() const { return readyEvent_.get(); }

    LibcameraConfig config;
    LibcameraCounters& counters;
    StreamInfo info;
    std::string cameraId;
    std::string nativeFormat;

private:
    struct Mapped {
        void* address = MAP_FAILED;
        std::size_t length = 0;
    };
    struct Slot {
        std::unique_ptr<lc::Request> request;
        std::array<const std::uint8_t*, 3> planes{};
        std::array<int, 3> fds{-1, -1, -1};
        std::array<std::uint32_t, 3> offsets{};
        std::int64_t completedNs = 0;
    };

    void configure();
    void allocateAndMap();
    void onRequestCompleted(lc::Request* request);
    void requeue(std::size_t index);
    void queueAgain(std::size_t index);
    void runRequeueWorker();
    void fillFrame(std::size_t index);

    std::unique_ptr<lc::CameraManager> manager_;
    std::shared_ptr<lc::Camera> camera_;
    std::unique_ptr<lc::CameraConfiguration> configuration_;
    lc::Stream* stream_ = nullptr;
    std::unique_ptr<lc::FrameBufferAllocator> allocator_;
    std::vector<Slot> slots_;
    std::map<int, Mapped> mappings_;  ///< by dma-buf fd: planes of one buffer share one
    std::map<const lc::Request*, std::size_t> slotOfRequest_;
    std::unique_ptr<FramePool> pool_;
    int stride_ = 0;
    bool started_ = false;
    std::atomic<bool> stopping_{false};

    // Completed requests, oldest first; written on libcamera's thread, which
    // then counts readyEvent_ up (the consumer's waitFd()).
    std::mutex mutex_;
    UniqueFd readyEvent_{::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)};
    std::vector<std::size_t> ready_;
    std::int64_t lastFrameNs_ = 0;    ///< last delivery (or the start), monotonic
    std::vector<std::size_t> stale_;  ///< next()'s own: superseded frames to requeue
    std::int64_t firstTimestampNs_ = -1;
    std::uint64_t firstSequence_ = 0;

    // Released buffers go back to the camera from a thread of our own:
    // Request::reuse() and Camera::queueRequest() allocate inside libcamera,
    // and the consumer's frame path must not.
    std::mutex requeueMutex_;
    std::condition_variable requeueWanted_;
    std::vector<std::size_t> toRequeue_;
    std::vector<std::size_t> requeueBatch_;
    bool requeueStop_ = false;
    std::thread requeueWorker_;
};

LibcameraSource::Impl::Impl(LibcameraConfig cfg, LibcameraCounters& countersRef)
    : config(std::move(cfg)), counters(countersRef) {
    if (config.buffers < 2 || config.buffers > 32)
        throw Error("libcamera: buffers must be 2..32, not " + std::to_string(config.buffers));
    if (config.rotationDegrees != 0 && config.rotationDegrees != 180)
        throw Error("libcamera: rotation " + std::to_string(config.rotationDegrees) +
                    " is not possible in the camera pipeline (0 or 180; flips are)");
    manager_ = std::make_unique<lc::CameraManager>();
    if (const int rc = manager_->start(); rc < 0)
        throw Error::fromErrno("libcamera: cannot start the camera manager", -rc);
    const auto cameras = manager_->cameras();
    if (cameras.empty())
        throw Error("libcamera: no cameras (is a camera connected, and udev running? libcamera " +
                    std::string(lc::CameraManager::version()) + ")");
    for (std::size_t i = 0; i < cameras.size() && !camera_; ++i) {
        if (config.camera.empty() || config.camera == std::to_string(i) ||
            cameras[i]->id().find(config.camera) != std::string::npos)
            camera_ = cameras[i];
    }
    if (!camera_) {
        std::string known;
        for (const auto& c : cameras) known += (known.empty() ? "'" : ", '") + c->id() + "'";
        throw Error("libcamera: no camera matches '" + config.camera + "' (cameras: " + known +
                    ")");
    }
    cameraId = camera_->id();
    if (camera_->acquire() < 0)
        throw Error("libcamera: camera '" + cameraId + "' is in use by another process");
    configure();
    allocateAndMap();
    camera_->requestCompleted.connect(this, &Impl::onRequestCompleted);

    lc::ControlList controls(lc::controls::controls);
    const auto& offered = camera_->controls();
    auto require = [&](const lc::ControlId& id) {
        if (offered.find(&id) == offered.end())
            throw Error("libcamera: camera '" + cameraId + "' has no control " + id.name());
    };
    if (config.exposureUs) {
        require(lc::controls::ExposureTime);
        require(lc::controls::AeEnable);
        controls.set(lc::controls::AeEnable, false);
        controls.set(lc::controls::ExposureTime, static_cast<std::int32_t>(*config.exposureUs));
    }
    if (config.analogueGain) {
        require(lc::controls::AnalogueGain);
        controls.set(lc::controls::AnalogueGain, *config.analogueGain);
    }
    if (const int rc = camera_->start(&controls); rc < 0)
        throw Error::fromErrno("libcamera: cannot start camera '" + cameraId + "'", -rc);
    started_ = true;
    for (std::size_t i = 0; i < slots_.size(); ++i) {
        if (const int rc = camera_->queueRequest(slots_[i].request.get()); rc < 0)
            throw Error::fromErrno("libcamera: cannot queue a request to '" + cameraId + "'", -rc);
    }
    MARQ_LOG(Info) << "libcamera " << lc::CameraManager::version() << ": '" << cameraId << "' "
                   << info.width << "x" << info.height << " " << nativeFormat << ", "
                   << slots_.size() << " buffers, in place"
                   << (isPackedRgb(info.format)
                           ? " (packed RGB: the tracker's luminance costs a table pass per frame)"
                           : "");
}

void LibcameraSource::Impl::configure() {
    configuration_ = compat::viewfinderConfiguration(*camera_);
    if (!configuration_ || configuration_->empty())
        throw Error("libcamera: camera '" + cameraId + "' offers no viewfinder stream");
    lc::StreamConfiguration& stream = configuration_->at(0);
    const lc::Transform transform = compat::transformFor(
        config.rotationDegrees == 180, config.horizontalFlip, config.verticalFlip);
    // Try the wanted formats in order; the first that validates unchanged wins.
    // Cameras that offer none of them keep what libcamera adjusted to, if
    // it is a format marq reads at all.
    bool chosen = false;
    for (PixelFormat format : config.formats) {
        stream.pixelFormat = libcameraFormatOf(format);
        stream.size =
            lc::Size(static_cast<unsigned>(config.width), static_cast<unsigned>(config.height));
        stream.bufferCount = static_cast<unsigned>(config.buffers);
        compat::setTransform(*configuration_, transform);
        const auto status = configuration_->validate();
        if (status == lc::CameraConfiguration::Invalid) continue;
        if (stream.pixelFormat == libcameraFormatOf(format)) {
            info.format = format;
            chosen = true;
            break;
        }
    }
    if (!chosen) {
        stream.size =
            lc::Size(static_cast<unsigned>(config.width), static_cast<unsigned>(config.height));
        stream.bufferCount = static_cast<unsigned>(config.buffers);
        compat::setTransform(*configuration_, transform);
        if (configuration_->validate() == lc::CameraConfiguration::Invalid)
            throw Error("libcamera: camera '" + cameraId + "' rejects every configuration");
        const std::optional<PixelFormat> offered = marqFormatOf(stream.pixelFormat);
        if (!offered) {
            std::string known;
            for (PixelFormat f : kAllPixelFormats)
                known += (known.empty() ? "" : ", ") + libcameraFormatOf(f).toString();
            throw Error("libcamera: camera '" + cameraId + "' offers " +
                        stream.pixelFormat.toString() +
                        ", none of the configured formats and none marq reads (" + known + ")");
        }
        MARQ_LOG(Warning) << "libcamera: camera '" << cameraId
                          << "' offers none of the configured formats; taking "
                          << stream.pixelFormat.toString() << " (" << pixelFormatName(*offered)
                          << ")";
        info.format = *offered;
    }
    if (!compat::hasTransform(*configuration_, transform))
        throw Error("libcamera: camera '" + cameraId +
                    "' cannot apply the configured rotation/flip");
    if (camera_->configure(configuration_.get()) < 0)
        throw Error("libcamera: camera '" + cameraId + "' refused " + stream.toString());
    stream_ = stream.stream();
    stride_ = static_cast<int>(stream.stride);
    info.width = static_cast<int>(stream.size.width);
    info.height = static_cast<int>(stream.size.height);
    info.frameCount = -1;
    nativeFormat = stream.pixelFormat.toString();
}

void LibcameraSource::Impl::allocateAndMap() {
    allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
    if (allocator_->allocate(stream_) < 0)
        throw Error("libcamera: cannot allocate buffers for '" + cameraId + "'");
    const auto& buffers = allocator_->buffers(stream_);
    slots_.resize(buffers.size());
    for (std::size_t i = 0; i < buffers.size(); ++i) {
        lc::FrameBuffer* buffer = buffers[i].get();
        Slot& slot = slots_[i];
        slot.request = camera_->createRequest(i);
        if (!slot.request || slot.request->addBuffer(stream_, buffer) < 0)
            throw Error("libcamera: cannot make a request for buffer " + std::to_string(i));
        slotOfRequest_[slot.request.get()] = i;
        const auto& planes = buffer->planes();
        for (std::size_t p = 0; p < planes.size() && p < 3; ++p) {
            const int fd = planes[p].fd.get();
            std::size_t end = 0;
            for (const auto& other : planes)
                if (other.fd.get() == fd)
                    end = std::max<std::size_t>(end, other.offset + other.length);
            Mapped& m = mappings_[fd];
            if (m.address == MAP_FAILED) {
                m.address = mmap(nullptr, end, PROT_READ, MAP_SHARED, fd, 0);
                if (m.address == MAP_FAILED)
                    throw Error::fromErrno("libcamera: cannot map buffer " + std::to_string(i),
                                           errno);
                m.length = end;
            }
            slot.planes[p] = static_cast<const std::uint8_t*>(m.address) + planes[p].offset;
            slot.fds[p] = fd;
            slot.offsets[p] = planes[p].offset;
        }
    }
    pool_ =
        std::make_unique<FramePool>(slots_.size(), [this](std::size_t index) { requeue(index); });
    // Reserved once: next() must not allocate.
    ready_.reserve(slots_.size());
    stale_.reserve(slots_.size());
    toRequeue_.reserve(slots_.size());
    requeueBatch_.reserve(slots_.size());
    requeueWorker_ = std::thread([this] { runRequeueWorker(); });
}

LibcameraSource::Impl::~Impl() {
    stopping_ = true;
    if (requeueWorker_.joinable()) {
        {
            std::lock_guard lock(requeueMutex_);
            requeueStop_ = true;
        }
        requeueWanted_.notify_one();
        requeueWorker_.join();
    }
    if (started_) camera_->stop();
    if (camera_) {
        camera_->requestCompleted.disconnect(this);
        // Requests refer to the allocator's buffers: free them first.
        for (auto& slot : slots_) slot.request.reset();
        allocator_.reset();
        camera_->release();
        camera_.reset();
    }
    for (auto& [fd, m] : mappings_)
        if (m.address != MAP_FAILED) munmap(m.address, m.length);
    if (pool_ && pool_->inUseCount() > 0) {
        MARQ_LOG(Error) << "libcamera: source destroyed while " << pool_->inUseCount()
                        << " frames are still held";
    }
    manager_.reset();
}

void LibcameraSource::Impl::onRequestCompleted(lc::Request* request) {
    if (request->status() == lc::Request::RequestCancelled || stopping_) return;
    const auto it = slotOfRequest_.find(request);
    if (it == slotOfRequest_.end()) return;
    const std::int64_t now = monotonicNs();
    {
        std::lock_guard lock(mutex_);
        slots_[it->second].completedNs = now;
        ready_.push_back(it->second);
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(readyEvent_.get(), &one, sizeof one);
}

void LibcameraSource::Impl::requeue(std::size_t index) {
    {
        std::lock_guard lock(requeueMutex_);
        toRequeue_.push_back(index);
    }
    requeueWanted_.notify_one();
}

void LibcameraSource::Impl::runRequeueWorker() {
    std::unique_lock lock(requeueMutex_);
    for (;;) {
        requeueWanted_.wait(lock, [&] { return requeueStop_ || !toRequeue_.empty(); });
        if (requeueStop_) return;
        requeueBatch_.swap(toRequeue_);
        lock.unlock();
        for (std::size_t index : requeueBatch_) queueAgain(index);
        requeueBatch_.clear();
        lock.lock();
    }
}

void LibcameraSource::Impl::queueAgain(std::size_t index) {
    if (stopping_) return;
    lc::Request* request = slots_[index].request.get();
    request->reuse(lc::Request::ReuseBuffers);
    if (const int rc = camera_->queueRequest(request); rc < 0) {
        MARQ_LOG(Error) << "libcamera: cannot queue buffer " << index
                        << " again: " << std::strerror(-rc);
    }
}

void LibcameraSource::Impl::fillFrame(std::size_t index) {
    Slot& slot = slots_[index];
    Frame& frame = pool_->frameOf(index);
    const lc::FrameMetadata& meta = slot.request->buffers().begin()->second->metadata();
    const auto timestamp = static_cast<std::int64_t>(meta.timestamp);
    if (firstTimestampNs_ < 0) {
        firstTimestampNs_ = timestamp;
        firstSequence_ = meta.sequence;
    }
    frame.sequence = meta.sequence - firstSequence_;
    frame.timestampNs = timestamp - firstTimestampNs_;
    frame.dequeuedNs = slot.completedNs;
    frame.width = info.width;
    frame.height = info.height;
    frame.format = info.format;
    const int chromaStride = info.format == PixelFormat::Yuv420 ? stride_ / 2 : stride_;
    const int step = bytesPerPixel(info.format);
    frame.planes[0] = Plane{slot.planes[0], stride_, step, slot.fds[0], slot.offsets[0]};
    frame.planeCount = 1;
    if (info.format == PixelFormat::Nv12 || info.format == PixelFormat::Yuv420) {
        const int chromaPlanes = info.format == PixelFormat::Nv12 ? 1 : 2;
        const std::size_t lumaBytes = static_cast<std::size_t>(stride_) * info.height;
        const std::size_t chromaBytes =
            static_cast<std::size_t>(chromaStride) * ((info.height + 1) / 2);
        for (int p = 1; p <= chromaPlanes; ++p) {
            // libcamera may describe the chroma planes separately or not at all
            // (one plane holding everything).
            const std::uint8_t* data = slot.planes[p];
            std::uint32_t offset = slot.offsets[p];
            int fd = slot.fds[p];
            if (data == nullptr) {
                const std::size_t skip = lumaBytes + (p - 1) * chromaBytes;
                data = slot.planes[0] + skip;
                offset = slot.offsets[0] + static_cast<std::uint32_t>(skip);
                fd = slot.fds[0];
            }
            frame.planes[p] = Plane{data, chromaStride, 1, fd, offset};
        }
        frame.planeCount = 1 + chromaPlanes;
    }
}

NextResult LibcameraSource::Impl::next(FrameRef& out, std::chrono::milliseconds timeout) {
    if (lastFrameNs_ == 0) lastFrameNs_ = monotonicNs();
    std::size_t index = 0;
    {
        std::unique_lock lock(mutex_);
        if (ready_.empty()) {
            lock.unlock();
            pollfd p{readyEvent_.get(), POLLIN, 0};
            if (::poll(&p, 1, static_cast<int>(timeout.count())) < 0 && errno != EINTR)
                throw Error::fromErrno("libcamera: poll", errno);
            lock.lock();
        }
        std::uint64_t count = 0;
        [[maybe_unused]] const ssize_t n = ::read(readyEvent_.get(), &count, sizeof count);
        if (ready_.empty()) {
            const std::int64_t waitedNs = monotonicNs() - lastFrameNs_;
            if (waitedNs >= std::chrono::nanoseconds(config.frameTimeout).count())
                throw Error("libcamera: no frame from '" + cameraId + "' for " +
                            std::to_string(config.frameTimeout.count()) + " ms");
            return NextResult::NotYet;
        }
        index = ready_.back();
        stale_.assign(ready_.begin(), ready_.end() - 1);
        ready_.clear();
    }
    // Older completed frames are superseded: straight back to the camera.
    for (std::size_t stale : stale_) requeue(stale);
    counters.dropped += stale_.size();
    fillFrame(index);
    out = pool_->publish(index);
    ++counters.frames;
    lastFrameNs_ = monotonicNs();
    return NextResult::Frame;
}

LibcameraSource::LibcameraSource(LibcameraConfig config)
    : impl_(std::make_unique<Impl>(std::move(config), counters_)) {}

LibcameraSource::~LibcameraSource() = default;

const StreamInfo& LibcameraSource::info() const { return impl_->info; }

NextResult LibcameraSource::next(FrameRef& out, std::chrono::milliseconds timeout) {
    return impl_->next(out, timeout);
}

int LibcameraSource::waitFd() const { return impl_->readyFd(); }

std::string LibcameraSource::describe() const { return "libcamera:" + impl_->cameraId; }

std::string LibcameraSource::nativeFormat() const { return impl_->nativeFormat; }

std::vector<std::string> LibcameraSource::listCameras() {
    lc::CameraManager manager;
    if (const int rc = manager.start(); rc < 0)
        throw Error::fromErrno("libcamera: cannot start the camera manager", -rc);
    std::vector<std::string> ids;
    for (const auto& camera : manager.cameras()) ids.push_back(camera->id());
    manager.stop();
    return ids;
}

namespace {

CameraInfo describeLibcamera(lc::Camera& camera) {
    CameraInfo info;
    info.kind = SourceKind::Libcamera;
    info.id = camera.id();
    info.driver = "libcamera " + lc::CameraManager::version();
    info.card = camera.properties().get(lc::properties::Model).value_or(camera.id());
    if (const auto location = camera.properties().get(lc::properties::Location)) {
        switch (*location) {
            case lc::properties::CameraLocationFront: info.bus = "front"; break;
            case lc::properties::CameraLocationBack: info.bus = "back"; break;
            default: info.bus = "external"; break;
        }
    }
    info.capabilities = {"libcamera"};
    const auto configuration = compat::viewfinderConfiguration(camera);
    if (!configuration || configuration->empty()) {
        info.problem = "offers no viewfinder stream";
        return info;
    }
    const lc::StreamFormats& formats = configuration->at(0).formats();
    for (const lc::PixelFormat& pixelFormat : formats.pixelformats()) {
        CameraFormat format;
        format.name = pixelFormat.toString();
        format.readAs = marqFormatOf(pixelFormat);
        for (const lc::Size& size : formats.sizes(pixelFormat)) {
            CameraMode mode;
            mode.width = static_cast<int>(size.width);
            mode.height = static_cast<int>(size.height);
            format.modes.push_back(std::move(mode));
        }
        if (format.modes.empty()) {
            const lc::SizeRange range = formats.range(pixelFormat);
            CameraMode mode;
            mode.width = static_cast<int>(range.max.width);
            mode.height = static_cast<int>(range.max.height);
            mode.range = range.min.toString() + ".." + range.max.toString() + " step " +
                         std::to_string(range.hStep) + "x" + std::to_string(range.vStep);
            format.modes.push_back(std::move(mode));
        }
        info.formats.push_back(std::move(format));
    }
    const bool readable = std::any_of(info.formats.begin(), info.formats.end(),
                                      [](const CameraFormat& f) { return f.readAs.has_value(); });
    info.canStream = readable;
    if (!readable) info.problem = "offers no format marq reads";
    return info;
}

}  // namespace

std::vector<CameraInfo> listLibcameraCameras() {
    lc::CameraManager manager;
    if (const int rc = manager.start(); rc < 0)
        throw Error::fromErrno("libcamera: cannot start the camera manager", -rc);
    std::vector<CameraInfo> cameras;
    for (const auto& camera : manager.cameras()) cameras.push_back(describeLibcamera(*camera));
    manager.stop();
    return cameras;
}

}  // namespace marq::capture
