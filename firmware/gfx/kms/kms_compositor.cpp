#include "kms/kms_compositor.h"

#include <poll.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <memory>

#include "kms/dumb_buffer.h"
#include "kms/kms_device.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "software/software_renderer.h"

namespace marq::gfx {
namespace {

// A flip that takes longer than this means the display is gone.
constexpr int kFlipTimeoutMs = 1000;

/// Page-flip timing from the events' vblank timestamps.
struct FlipStats {
    long flips = 0;
    long intervals = 0;
    long onVblankGrid = 0;  ///< intervals within 1 ms of a whole number of periods
    double sumMs = 0, minMs = 1e9, maxMs = 0;
    double lastNs = -1;

    void record(double timestampNs, double periodNs) {
        ++flips;
        if (lastNs >= 0) {
            const double interval = timestampNs - lastNs;
            const double ms = interval / 1e6;
            ++intervals;
            sumMs += ms;
            minMs = std::min(minMs, ms);
            maxMs = std::max(maxMs, ms);
            if (periodNs > 0) {
                const double periods = std::round(interval / periodNs);
                if (periods >= 1 && std::abs(interval - periods * periodNs) < 1e6) ++onVblankGrid;
            }
        }
        lastNs = timestampNs;
    }
};

class KmsCompositor final : public Compositor {
public:
    explicit KmsCompositor(const CompositorConfig& config)
        : device_(config.device), renderer_(config) {
        const drmModeModeInfo& mode = device_.mode();
        if (config.width > mode.hdisplay || config.height > mode.vdisplay) {
            throw Error("kms: the " + std::to_string(config.width) + "x" +
                        std::to_string(config.height) + " picture does not fit the " +
                        std::to_string(mode.hdisplay) + "x" + std::to_string(mode.vdisplay) +
                        " mode of " + device_.connectorName() + " (" + device_.path() + ")");
        }
        for (auto& buffer : buffers_) {
            buffer = std::make_unique<kms::DumbBuffer>(device_.fd(), mode.hdisplay, mode.vdisplay);
            const FramebufferView whole = buffer->view();
            for (int y = 0; y < whole.height; ++y) {
                std::fill_n(&whole.at(0, y), whole.width, Xrgb{0});
            }
        }
        left_ = (mode.hdisplay - config.width) / 2;
        top_ = (mode.vdisplay - config.height) / 2;
        width_ = config.width;
        height_ = config.height;
        request_ = drmModeAtomicAlloc();
        modeset();
        MARQ_LOG(Notice) << "kms: " << device_.path() << " (" << device_.driver() << ") "
                         << device_.connectorName() << " " << mode.hdisplay << "x" << mode.vdisplay
                         << "@" << mode.vrefresh << " set, picture " << width_ << "x" << height_
                         << " at " << left_ << "," << top_ << ", " << device_.overlayPlaneCount()
                         << " overlay plane(s)";
    }

    ~KmsCompositor() override {
        try {
            waitForFlip();
        } catch (const Error& e) {
            MARQ_LOG(Warning) << e.what();
        }
        if (stats_.intervals > 0) {
            MARQ_LOG(Notice) << "kms: " << stats_.flips << " page flips, period "
                             << device_.framePeriodNs() / 1e6 << " ms; intervals mean "
                             << stats_.sumMs / static_cast<double>(stats_.intervals) << " min "
                             << stats_.minMs << " max " << stats_.maxMs << " ms; "
                             << stats_.onVblankGrid << " of " << stats_.intervals
                             << " on the vblank grid";
        }
        if (request_ != nullptr) drmModeAtomicFree(request_);
        if (modeBlob_ != 0) drmModeDestroyPropertyBlob(device_.fd(), modeBlob_);
    }

    void drawVideo(const capture::Frame& frame) override {
        // Never draw into the buffer being scanned out: the one committed
        // last becomes front only after its flip, the other one stays front
        // until then.
        waitForFlip();
        renderer_.drawVideo(picture(back_), frame);
    }
    void drawScene(std::span<const track::Detection> detections) override {
        renderer_.drawScene(picture(back_), detections);
    }
    void drawMeshes(const DrawList& list) override { renderer_.drawMeshes(picture(back_), list); }
    void drawOverlay(std::span<const track::Detection> detections) override {
        renderer_.drawOverlay(picture(back_), detections);
    }

    FramebufferView finish() override {
        // Callers may finish() without drawing; the flip must be done first.
        waitForFlip();
        commit(back_, DRM_MODE_ATOMIC_NONBLOCK | DRM_MODE_PAGE_FLIP_EVENT);
        flipPending_ = true;
        const int shown = back_;
        back_ = 1 - back_;
        // The committed buffer, read back from scanout memory.
        return picture(shown);
    }

private:
    FramebufferView picture(int index) const {
        FramebufferView whole = buffers_[static_cast<std::size_t>(index)]->view();
        return {&whole.at(left_, top_), width_, height_, whole.stridePixels};
    }

    void addPlane(int index) {
        const kms::PlaneProperties& p = device_.planeProperties();
        const std::uint32_t plane = device_.primaryPlaneId();
        const drmModeModeInfo& mode = device_.mode();
        drmModeAtomicAddProperty(request_, plane, p.fbId,
                                 buffers_[static_cast<std::size_t>(index)]->framebufferId());
        drmModeAtomicAddProperty(request_, plane, p.crtcId, device_.crtcId());
        drmModeAtomicAddProperty(request_, plane, p.srcX, 0);
        drmModeAtomicAddProperty(request_, plane, p.srcY, 0);
        drmModeAtomicAddProperty(request_, plane, p.srcW, std::uint64_t{mode.hdisplay} << 16);
        drmModeAtomicAddProperty(request_, plane, p.srcH, std::uint64_t{mode.vdisplay} << 16);
        drmModeAtomicAddProperty(request_, plane, p.crtcX, 0);
        drmModeAtomicAddProperty(request_, plane, p.crtcY, 0);
        drmModeAtomicAddProperty(request_, plane, p.crtcW, mode.hdisplay);
        drmModeAtomicAddProperty(request_, plane, p.crtcH, mode.vdisplay);
    }

    void modeset() {
        drmModeModeInfo mode = device_.mode();
        if (drmModeCreatePropertyBlob(device_.fd(), &mode, sizeof mode, &modeBlob_) != 0) {
            throw Error::fromErrno("kms: creating the mode blob", errno);
        }
        drmModeAtomicSetCursor(request_, 0);
        drmModeAtomicAddProperty(request_, device_.connectorId(), device_.connectorCrtcProperty(),
                                 device_.crtcId());
        drmModeAtomicAddProperty(request_, device_.crtcId(), device_.crtcModeProperty(), modeBlob_);
        drmModeAtomicAddProperty(request_, device_.crtcId(), device_.crtcActiveProperty(), 1);
        addPlane(1);
        const int result =
            drmModeAtomicCommit(device_.fd(), request_, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
        if (result != 0) throw Error::fromErrno("kms: the modesetting commit", -result);
        back_ = 0;
    }

    void commit(int index, std::uint32_t flags) {
        drmModeAtomicSetCursor(request_, 0);
        addPlane(index);
        const int result = drmModeAtomicCommit(device_.fd(), request_, flags, this);
        if (result != 0) throw Error::fromErrno("kms: the page-flip commit", -result);
    }

    void waitForFlip() {
        while (flipPending_) {
            pollfd pfd{device_.fd(), POLLIN, 0};
            const int ready = poll(&pfd, 1, kFlipTimeoutMs);
            if (ready < 0 && errno == EINTR) continue;
            if (ready <= 0) {
                flipPending_ = false;
                throw Error("kms: no page-flip event within " + std::to_string(kFlipTimeoutMs) +
                            " ms on " + device_.path());
            }
            drmEventContext events{};
            events.version = 3;
            events.page_flip_handler2 = &KmsCompositor::onFlip;
            drmHandleEvent(device_.fd(), &events);
        }
    }

    static void onFlip(int /*fd*/, unsigned int /*sequence*/, unsigned int seconds,
                       unsigned int microseconds, unsigned int /*crtc*/, void* self) {
        auto* compositor = static_cast<KmsCompositor*>(self);
        compositor->flipPending_ = false;
        compositor->stats_.record(seconds * 1e9 + microseconds * 1e3,
                                  compositor->device_.framePeriodNs());
    }

    kms::KmsDevice device_;
    SoftwareRenderer renderer_;
    std::array<std::unique_ptr<kms::DumbBuffer>, 2> buffers_;
    drmModeAtomicReq* request_ = nullptr;
    std::uint32_t modeBlob_ = 0;
    int back_ = 0;
    int left_ = 0, top_ = 0, width_ = 0, height_ = 0;
    bool flipPending_ = false;
    FlipStats stats_;
};

}  // namespace

std::unique_ptr<Compositor> createKmsCompositor(const CompositorConfig& config) {
    return std::make_unique<KmsCompositor>(config);
}

}  // namespace marq::gfx
