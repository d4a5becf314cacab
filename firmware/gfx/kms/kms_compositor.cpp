#include "kms/kms_compositor.h"

#include <drm_fourcc.h>
#include <poll.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

#include "kms/kms_backend.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::gfx::kms {
namespace {

// The writeback of one frame takes a vblank or two.
constexpr int kWritebackTimeoutMs = 1000;

// The scene plane is cleared to this before a frame: the renderer writes
// 0x00RRGGBB, so a pixel that still has alpha 0xFF was not drawn. finish()
// turns it into transparent black and everything drawn into opaque.
constexpr Xrgb kUndrawn = 0xFF000000U;

std::string fourcc(std::uint32_t format) {
    std::string name;
    for (int shift = 0; shift < 32; shift += 8) {
        const auto c = static_cast<char>((format >> shift) & 0xFFU);
        if (c != ' ') name += c;
    }
    return name;
}

std::string formatList(const kms::Plane& plane) {
    std::string list;
    for (const std::uint32_t f : plane.formats) list += (list.empty() ? "" : " ") + fourcc(f);
    return list;
}

}  // namespace

KmsBackend::KmsBackend(const CompositorConfig& config)
    : device_(config.device, config.width, config.height),
      captureFramebuffers_(device_.fd()),
      renderer_(config),
      flips_(device_.fd(), device_.framePeriodNs(), device_.path()) {
    const drmModeModeInfo& mode = device_.mode();
    if (config.width > mode.hdisplay || config.height > mode.vdisplay) {
        throw Error("kms: the " + std::to_string(config.width) + "x" +
                    std::to_string(config.height) + " picture does not fit the " +
                    std::to_string(mode.hdisplay) + "x" + std::to_string(mode.vdisplay) +
                    " mode of " + device_.connectorName() + " (" + device_.path() + ")");
    }
    left_ = (mode.hdisplay - config.width) / 2;
    top_ = (mode.vdisplay - config.height) / 2;
    width_ = config.width;
    height_ = config.height;
    const std::string why = config.planes == "one" ? "compositor.planes: one" : chooseOverlay();
    if (!twoPlanes()) noZeroCopy_ = "everything is drawn into one plane (" + why + ")";
    makeLayer(video_, &device_.planes().front(), DRM_FORMAT_XRGB8888, 0, 0, mode.hdisplay,
              mode.vdisplay, 0);
    if (scene_.plane != nullptr) {
        makeLayer(scene_, scene_.plane, DRM_FORMAT_ARGB8888, left_, top_, width_, height_,
                  kUndrawn);
        composed_.emplace(width_, height_);
    }
    request_ = drmModeAtomicAlloc();
    modeset();
    MARQ_LOG(Notice) << "kms: " << device_.path() << " (" << device_.driver() << ") "
                     << device_.connectorName() << " " << mode.hdisplay << "x" << mode.vdisplay
                     << "@" << mode.vrefresh
                     << (device_.modeFitsPicture() ? " (the picture's size)" : " (preferred)")
                     << " set, picture " << width_ << "x" << height_ << " at " << left_ << ","
                     << top_ << ", " << device_.overlayPlaneCount() << " overlay plane(s)";
    for (const Plane& plane : device_.planes()) {
        MARQ_LOG(Info) << "kms: plane " << plane.id << " ("
                       << (plane.type == DRM_PLANE_TYPE_PRIMARY   ? "primary"
                           : plane.type == DRM_PLANE_TYPE_OVERLAY ? "overlay"
                                                                  : "cursor")
                       << (plane.zpos ? ", zpos " + std::to_string(*plane.zpos) : "")
                       << "): " << formatList(plane);
    }
    if (twoPlanes()) {
        MARQ_LOG(Notice) << "kms: two planes: video on primary plane " << video_.plane->id
                         << " (XRGB8888 drawn from the frame), scene and overlay on overlay plane "
                         << scene_.plane->id << " (ARGB8888 " << width_ << "x" << height_ << " at "
                         << left_ << "," << top_ << ", blended by the display)";
    } else {
        MARQ_LOG(Notice) << "kms: one plane: everything drawn into primary plane "
                         << video_.plane->id << " (" << why << ")";
    }
}

KmsBackend::~KmsBackend() {
    try {
        waitForFlip();
        // The display must stop reading a capture buffer before it goes
        // back to its source: a blocking commit of a dumb buffer returns
        // once the capture buffer is off the plane.
        if (shownVideo_.owner) {
            drmModeAtomicSetCursor(request_, 0);
            addLayers(video_.buffers[static_cast<std::size_t>(back_)]->framebufferId(), back_);
            const int result = drmModeAtomicCommit(device_.fd(), request_, 0, nullptr);
            if (result != 0) {
                MARQ_LOG(Warning) << "kms: taking the capture buffer off the video plane: "
                                  << std::strerror(-result);
            }
        }
    } catch (const Error& e) {
        MARQ_LOG(Warning) << e.what();
    }
    shownVideo_ = {};
    queuedVideo_ = {};
    nextVideo_ = {};
    if (const std::string summary = flips_.summary(); !summary.empty()) {
        MARQ_LOG(Notice) << "kms: " << summary;
    }
    if (request_ != nullptr) drmModeAtomicFree(request_);
    if (modeBlob_ != 0) drmModeDestroyPropertyBlob(device_.fd(), modeBlob_);
}

KmsVideoCounters KmsBackend::videoCounters() const {
    KmsVideoCounters counters = counters_;
    counters.framebuffersAdded = captureFramebuffers_.added();
    counters.buffersHeld =
        (shownVideo_.owner ? 1 : 0) + (queuedVideo_.owner ? 1 : 0) + (nextVideo_.owner ? 1 : 0);
    return counters;
}

void KmsBackend::drawVideo(const capture::Frame& frame, const capture::FrameRef& owner) {
    startFrame(frame, &owner);
}

void KmsBackend::startFrame(const capture::Frame& frame, const capture::FrameRef* owner) {
    // Never draw into a buffer being scanned out: the ones committed
    // last become front only after their flip, the others stay front
    // until then.
    waitForFlip();
    const std::uint32_t captured = owner != nullptr && *owner ? captureFramebuffer(frame) : 0;
    if (captured != 0) {
        nextVideo_.framebuffer = captured;
        nextVideo_.owner = *owner;
        ++counters_.scannedOut;
        renderer_.beginFrame();
    } else {
        if (videoPath_.empty()) {
            choosePath(noZeroCopy_.empty() ? "the caller hands over no FrameRef (the frame's "
                                             "owner), so its buffer cannot be held"
                                           : noZeroCopy_);
        }
        nextVideo_.framebuffer = video_.buffers[static_cast<std::size_t>(back_)]->framebufferId();
        nextVideo_.owner.reset();
        ++counters_.drawn;
        renderer_.drawVideo(videoPicture(back_), frame);
    }
    if (twoPlanes()) {
        const FramebufferView scene = scenePicture(back_);
        for (int y = 0; y < scene.height; ++y) {
            std::fill_n(&scene.at(0, y), scene.width, kUndrawn);
        }
    }
}

void KmsBackend::drawLayer(const LayerView& layer) {
    if (!twoPlanes()) {
        renderer_.drawLayer(drawTarget(), layer);
        return;
    }
    // The layer's partly transparent pixels (text edges) keep their
    // alpha on the scene plane, so the display blends them over the
    // video as the software backend does. The layer comes last in a
    // frame; what is drawn after it would not be resolved.
    if (!resolved_) resolveScene(back_);
    const FramebufferView scene = scenePicture(back_);
    const int rows = std::min(layer.height, scene.height);
    for (int y = 0; y < rows && y < static_cast<int>(layer.rows.size()); ++y) {
        const RowSpan span = layer.rows[static_cast<std::size_t>(y)];
        const std::uint32_t* src =
            layer.pixels + static_cast<std::ptrdiff_t>(y) * layer.stridePixels;
        Xrgb* dst = &scene.at(0, y);
        for (int x = std::max(0, span.begin); x < std::min(span.end, scene.width); ++x) {
            const std::uint32_t a = src[x] >> 24;
            if (a != 0) dst[x] = over(src[x], dst[x], a);
        }
    }
}

FramebufferView KmsBackend::finish() {
    // Callers may finish() without drawing; the flip must be done first.
    waitForFlip();
    if (nextVideo_.framebuffer == 0) {
        nextVideo_.framebuffer = video_.buffers[static_cast<std::size_t>(back_)]->framebufferId();
    }
    FramebufferView picture = videoPicture(back_);
    if (twoPlanes()) {
        if (!resolved_) resolveScene(back_);
        // A scanned-out capture buffer is never read by the CPU: the
        // picture is then the scene plane alone (transparent black where
        // the video shows); readWriteback() has the display's blend.
        picture = nextVideo_.owner ? scenePicture(back_) : composeShown(back_);
        resolved_ = false;
    }
    drmModeAtomicSetCursor(request_, 0);
    addLayers(nextVideo_.framebuffer, back_);
    const int result =
        drmModeAtomicCommit(device_.fd(), request_,
                            DRM_MODE_ATOMIC_NONBLOCK | DRM_MODE_PAGE_FLIP_EVENT, flips_.userData());
    if (result != 0) throw Error::fromErrno("kms: the page-flip commit", -result);
    flips_.queued();
    queuedVideo_ = std::move(nextVideo_);
    nextVideo_ = {};
    shown_ = back_;
    back_ = 1 - back_;
    return picture;
}

FramebufferView KmsBackend::readWriteback() {
    const auto& writeback = device_.writeback();
    if (!writeback) {
        throw Error("kms: " + device_.path() + " (" + device_.driver() +
                    ") has no writeback connector for CRTC " + std::to_string(device_.crtcId()));
    }
    if (shown_ < 0) throw Error("kms: readWriteback() before the first finish()");
    waitForFlip();
    const drmModeModeInfo& mode = device_.mode();
    if (!writebackBuffer_) {
        // The writeback encoder takes only a buffer of the mode's size
        // (vkms_wb_encoder_atomic_check) in a format it lists.
        writebackBuffer_ = std::make_unique<DumbBuffer>(device_.fd(), mode.hdisplay, mode.vdisplay,
                                                        DRM_FORMAT_XRGB8888);
        MARQ_LOG(Info) << "kms: writeback connector " << writeback->connectorId
                       << (writeback->clonesDisplay
                               ? " clones the display's encoder"
                               : " cannot clone the display's encoder (possible_clones): "
                                 "the display leaves the CRTC while it writes back");
    }
    std::int32_t fence = -1;
    drmModeAtomicSetCursor(request_, 0);
    addLayers(shownVideo_.framebuffer, shown_);
    if (!writeback->clonesDisplay) {
        drmModeAtomicAddProperty(request_, device_.connectorId(), device_.connectorCrtcProperty(),
                                 0);
    }
    drmModeAtomicAddProperty(request_, writeback->connectorId, writeback->crtcIdProperty,
                             device_.crtcId());
    drmModeAtomicAddProperty(request_, writeback->connectorId, writeback->fbIdProperty,
                             writebackBuffer_->framebufferId());
    drmModeAtomicAddProperty(request_, writeback->connectorId, writeback->outFencePtrProperty,
                             reinterpret_cast<std::uintptr_t>(&fence));
    // Attaching the writeback connector changes the CRTC's connectors:
    // a modeset as far as atomic is concerned.
    int result =
        drmModeAtomicCommit(device_.fd(), request_, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
    if (result != 0) throw Error::fromErrno("kms: the writeback commit", -result);
    bool written = true;
    if (fence >= 0) {
        pollfd pfd{fence, POLLIN, 0};
        written = poll(&pfd, 1, kWritebackTimeoutMs) > 0;
        ::close(fence);
    }
    // The display back on the CRTC and the writeback connector off it,
    // as the page flips expect, before any error is reported.
    drmModeAtomicSetCursor(request_, 0);
    addLayers(shownVideo_.framebuffer, shown_);
    drmModeAtomicAddProperty(request_, writeback->connectorId, writeback->crtcIdProperty, 0);
    if (!writeback->clonesDisplay) {
        drmModeAtomicAddProperty(request_, device_.connectorId(), device_.connectorCrtcProperty(),
                                 device_.crtcId());
    }
    result = drmModeAtomicCommit(device_.fd(), request_, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
    if (result != 0) {
        throw Error::fromErrno("kms: restoring " + device_.connectorName() + " after the writeback",
                               -result);
    }
    if (!written) {
        throw Error("kms: the writeback did not complete within " +
                    std::to_string(kWritebackTimeoutMs) + " ms");
    }
    const FramebufferView whole = writebackBuffer_->view();
    return {&whole.at(left_, top_), width_, height_, whole.stridePixels};
}

std::string KmsBackend::chooseOverlay() {
    const Plane& primary = device_.planes().front();
    std::string why = "no overlay plane on CRTC " + std::to_string(device_.crtcId());
    for (const Plane& plane : device_.planes()) {
        if (plane.type != DRM_PLANE_TYPE_OVERLAY) continue;
        if (!plane.supports(DRM_FORMAT_ARGB8888)) {
            why = "overlay plane " + std::to_string(plane.id) + " has no ARGB8888 (" +
                  formatList(plane) + ")";
            continue;
        }
        if (plane.zpos && primary.zpos && *plane.zpos <= *primary.zpos) {
            why = "overlay plane " + std::to_string(plane.id) + " lies below the primary";
            continue;
        }
        scene_.plane = &plane;
        return {};
    }
    return why;
}

void KmsBackend::makeLayer(PlaneLayer& layer, const Plane* plane, std::uint32_t format, int x,
                           int y, int width, int height, Xrgb clear) {
    layer.plane = plane;
    layer.x = x;
    layer.y = y;
    layer.width = width;
    layer.height = height;
    for (auto& buffer : layer.buffers) {
        buffer = std::make_unique<DumbBuffer>(device_.fd(), width, height, format);
        const FramebufferView whole = buffer->view();
        for (int row = 0; row < whole.height; ++row) {
            std::fill_n(&whole.at(0, row), whole.width, clear);
        }
    }
}

FramebufferView KmsBackend::videoPicture(int index) const {
    const FramebufferView whole = video_.buffers[static_cast<std::size_t>(index)]->view();
    return {&whole.at(left_, top_), width_, height_, whole.stridePixels};
}

FramebufferView KmsBackend::scenePicture(int index) const {
    return scene_.buffers[static_cast<std::size_t>(index)]->view();
}

FramebufferView KmsBackend::drawTarget() const {
    return twoPlanes() ? scenePicture(back_) : videoPicture(back_);
}

std::uint32_t KmsBackend::over(std::uint32_t src, std::uint32_t dst, std::uint32_t alpha) {
    std::uint32_t out = 0;
    for (int shift = 0; shift < 32; shift += 8) {
        const std::uint32_t d = (dst >> shift) & 0xFFU;
        const std::uint32_t c = ((src >> shift) & 0xFFU) + (d * (255 - alpha) + 127) / 255;
        out |= std::min(c, 255U) << shift;
    }
    return out;
}

void KmsBackend::resolveScene(int index) {
    const FramebufferView scene = scenePicture(index);
    for (int y = 0; y < scene.height; ++y) {
        Xrgb* s = &scene.at(0, y);
        for (int x = 0; x < scene.width; ++x) s[x] = s[x] < kUndrawn ? (s[x] | kUndrawn) : 0;
    }
    resolved_ = true;
}

FramebufferView KmsBackend::composeShown(int index) {
    const FramebufferView scene = scenePicture(index);
    const FramebufferView video = videoPicture(index);
    const FramebufferView out = composed_->view();
    for (int y = 0; y < height_; ++y) {
        const Xrgb* s = &scene.at(0, y);
        const Xrgb* v = &video.at(0, y);
        Xrgb* o = &out.at(0, y);
        for (int x = 0; x < width_; ++x) {
            const std::uint32_t a = s[x] >> 24;
            o[x] = a == 255 ? (s[x] & 0xFFFFFFU) : a == 0 ? v[x] : over(s[x], v[x], a) & 0xFFFFFFU;
        }
    }
    return out;
}

void KmsBackend::addLayers(std::uint32_t videoFramebuffer, int sceneIndex) {
    const bool dumb = videoFramebuffer == video_.buffers[0]->framebufferId() ||
                      videoFramebuffer == video_.buffers[1]->framebufferId();
    if (dumb) {
        addPlane(request_, *video_.plane, device_.crtcId(), videoFramebuffer, video_.x, video_.y,
                 video_.width, video_.height);
    } else {
        addPlane(request_, *video_.plane, device_.crtcId(), videoFramebuffer, left_, top_, width_,
                 height_);
    }
    if (twoPlanes()) {
        addPlane(request_, *scene_.plane, device_.crtcId(),
                 scene_.buffers[static_cast<std::size_t>(sceneIndex)]->framebufferId(), scene_.x,
                 scene_.y, scene_.width, scene_.height);
    }
}

void KmsBackend::waitForFlip() {
    const bool pending = flips_.pending();
    flips_.wait();
    if (pending) shownVideo_ = std::move(queuedVideo_);
}

void KmsBackend::choosePath(const std::string& why) {
    videoPath_ = "video drawn by the CPU into primary plane " + std::to_string(video_.plane->id) +
                 ": " + why;
    MARQ_LOG(Info) << "kms: " << videoPath_;
}

std::uint32_t KmsBackend::captureFramebuffer(const capture::Frame& frame) {
    std::string whyNot;
    if (zeroCopy_) {
        const std::uint32_t framebuffer = captureFramebuffers_.framebufferFor(
            frame, shownVideo_.framebuffer, queuedVideo_.framebuffer, whyNot);
        if (framebuffer == 0 && !warnedFallback_) {
            warnedFallback_ = true;
            MARQ_LOG(Warning) << "kms: frame " << frame.sequence
                              << " drawn by the CPU: its capture buffer cannot be scanned out ("
                              << whyNot << ")";
        }
        return framebuffer;
    }
    if (!videoPath_.empty()) return 0;
    // The first frame decides the path.
    const std::uint32_t format = drmFormatOf(frame.format);
    const std::string name(capture::pixelFormatName(frame.format));
    if (!noZeroCopy_.empty()) {
        choosePath(noZeroCopy_);
    } else if (format == 0) {
        choosePath(name + " frames: no display format shows them as the CPU draws them");
    } else if (frame.planes[0].dmabufFd < 0) {
        choosePath("the " + name + " frames carry no dma-buf (the source exports none)");
    } else if (!video_.plane->supports(format)) {
        choosePath("primary plane " + std::to_string(video_.plane->id) + " takes no " + name +
                   " (" + formatList(*video_.plane) + ")");
    }
    if (!videoPath_.empty()) return 0;
    const std::uint32_t framebuffer = captureFramebuffers_.framebufferFor(
        frame, shownVideo_.framebuffer, queuedVideo_.framebuffer, whyNot);
    if (framebuffer == 0) {
        choosePath("the " + name + " capture buffer cannot be scanned out: " + whyNot);
        return 0;
    }
    // The driver's own verdict on this layout before the first flip.
    drmModeAtomicSetCursor(request_, 0);
    addLayers(framebuffer, back_);
    const int result = drmModeAtomicCommit(
        device_.fd(), request_, DRM_MODE_ATOMIC_TEST_ONLY | DRM_MODE_ATOMIC_NONBLOCK, nullptr);
    if (result != 0) {
        choosePath("the atomic check refuses " + name + " " + std::to_string(frame.width) + "x" +
                   std::to_string(frame.height) + " capture buffers on primary plane " +
                   std::to_string(video_.plane->id) + " at " + std::to_string(left_) + "," +
                   std::to_string(top_) + ": " + std::strerror(-result) + " (errno " +
                   std::to_string(-result) + "; drm.debug bit 0x01 logs the reason)");
        return 0;
    }
    zeroCopy_ = true;
    videoPath_ = "video zero-copy: " + name + " " + std::to_string(frame.width) + "x" +
                 std::to_string(frame.height) +
                 " capture buffers (dma-buf) scanned out on primary plane " +
                 std::to_string(video_.plane->id) + ", scene and overlay on overlay plane " +
                 std::to_string(scene_.plane->id) + "; no CPU pass over the video";
    MARQ_LOG(Info) << "kms: " << videoPath_;
    return framebuffer;
}

void KmsBackend::modeset() {
    drmModeModeInfo mode = device_.mode();
    if (drmModeCreatePropertyBlob(device_.fd(), &mode, sizeof mode, &modeBlob_) != 0) {
        throw Error::fromErrno("kms: creating the mode blob", errno);
    }
    drmModeAtomicSetCursor(request_, 0);
    addModeset(request_, device_, modeBlob_);
    addLayers(video_.buffers[1]->framebufferId(), 1);
    const int result =
        drmModeAtomicCommit(device_.fd(), request_, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
    if (result != 0) {
        std::ostringstream what;
        what << "kms: the modesetting commit (" << (twoPlanes() ? "two planes" : "one plane")
             << ")";
        throw Error::fromErrno(what.str(), -result);
    }
    back_ = 0;
}

}  // namespace marq::gfx::kms

namespace marq::gfx {

std::unique_ptr<KmsCompositor> createKmsCompositor(const CompositorConfig& config) {
    if (config.planes != "auto" && config.planes != "one") {
        throw Error("kms: compositor.planes is \"" + config.planes +
                    "\"; expected auto (an overlay plane when the display has one) or one");
    }
    return std::make_unique<kms::KmsBackend>(config);
}

}  // namespace marq::gfx
