#include "kms/kms_compositor.h"

#include <drm_fourcc.h>
#include <poll.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "kms/dumb_buffer.h"
#include "kms/kms_device.h"
#include "kms/page_flip.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "software/software_renderer.h"

namespace marq::gfx {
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

/// One plane's scanout: two buffers and where they go on the CRTC.
struct Layer {
    const kms::Plane* plane = nullptr;
    std::array<std::unique_ptr<kms::DumbBuffer>, 2> buffers;
    int x = 0, y = 0, width = 0, height = 0;  ///< CRTC rectangle = buffer size
};

class KmsBackend final : public KmsCompositor {
public:
    explicit KmsBackend(const CompositorConfig& config)
        : device_(config.device),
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
                         << "@" << mode.vrefresh << " set, picture " << width_ << "x" << height_
                         << " at " << left_ << "," << top_ << ", " << device_.overlayPlaneCount()
                         << " overlay plane(s)";
        for (const kms::Plane& plane : device_.planes()) {
            MARQ_LOG(Info) << "kms: plane " << plane.id << " ("
                           << (plane.type == DRM_PLANE_TYPE_PRIMARY   ? "primary"
                               : plane.type == DRM_PLANE_TYPE_OVERLAY ? "overlay"
                                                                      : "cursor")
                           << (plane.zpos ? ", zpos " + std::to_string(*plane.zpos) : "")
                           << "): " << formatList(plane);
        }
        if (twoPlanes()) {
            MARQ_LOG(Notice) << "kms: two planes: video on primary plane " << video_.plane->id
                             << " (XRGB8888 from the luma), scene and overlay on overlay plane "
                             << scene_.plane->id << " (ARGB8888 " << width_ << "x" << height_
                             << " at " << left_ << "," << top_ << ", blended by the display)";
        } else {
            MARQ_LOG(Notice) << "kms: one plane: everything drawn into primary plane "
                             << video_.plane->id << " (" << why << ")";
        }
    }

    ~KmsBackend() override {
        try {
            flips_.wait();
        } catch (const Error& e) {
            MARQ_LOG(Warning) << e.what();
        }
        if (const std::string summary = flips_.summary(); !summary.empty()) {
            MARQ_LOG(Notice) << "kms: " << summary;
        }
        if (request_ != nullptr) drmModeAtomicFree(request_);
        if (modeBlob_ != 0) drmModeDestroyPropertyBlob(device_.fd(), modeBlob_);
    }

    bool twoPlanes() const override { return scene_.plane != nullptr; }

    void drawVideo(const capture::Frame& frame) override {
        // Never draw into a buffer being scanned out: the ones committed
        // last become front only after their flip, the others stay front
        // until then.
        flips_.wait();
        renderer_.drawVideo(videoPicture(back_), frame);
        if (twoPlanes()) {
            const FramebufferView scene = scenePicture(back_);
            for (int y = 0; y < scene.height; ++y) {
                std::fill_n(&scene.at(0, y), scene.width, kUndrawn);
            }
        }
    }
    void drawScene(std::span<const track::Detection> detections) override {
        renderer_.drawScene(drawTarget(), detections);
    }
    void drawMeshes(const DrawList& list) override { renderer_.drawMeshes(drawTarget(), list); }
    void drawOverlay(std::span<const track::Detection> detections) override {
        renderer_.drawOverlay(drawTarget(), detections);
    }
    void drawLayer(const LayerView& layer) override {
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

    FramebufferView finish() override {
        // Callers may finish() without drawing; the flip must be done first.
        flips_.wait();
        FramebufferView picture = videoPicture(back_);
        if (twoPlanes()) {
            if (!resolved_) resolveScene(back_);
            picture = composeShown(back_);
            resolved_ = false;
        }
        commit(back_, DRM_MODE_ATOMIC_NONBLOCK | DRM_MODE_PAGE_FLIP_EVENT);
        flips_.queued();
        shown_ = back_;
        back_ = 1 - back_;
        return picture;
    }

    FramebufferView readWriteback() override {
        const auto& writeback = device_.writeback();
        if (!writeback) {
            throw Error("kms: " + device_.path() + " (" + device_.driver() +
                        ") has no writeback connector for CRTC " +
                        std::to_string(device_.crtcId()));
        }
        if (shown_ < 0) throw Error("kms: readWriteback() before the first finish()");
        flips_.wait();
        const drmModeModeInfo& mode = device_.mode();
        if (!writebackBuffer_) {
            // The writeback encoder takes only a buffer of the mode's size
            // (vkms_wb_encoder_atomic_check) in a format it lists.
            writebackBuffer_ = std::make_unique<kms::DumbBuffer>(
                device_.fd(), mode.hdisplay, mode.vdisplay, DRM_FORMAT_XRGB8888);
            MARQ_LOG(Info) << "kms: writeback connector " << writeback->connectorId
                           << (writeback->clonesDisplay
                                   ? " clones the display's encoder"
                                   : " cannot clone the display's encoder (possible_clones): "
                                     "the display leaves the CRTC while it writes back");
        }
        std::int32_t fence = -1;
        drmModeAtomicSetCursor(request_, 0);
        addLayers(shown_);
        if (!writeback->clonesDisplay) {
            drmModeAtomicAddProperty(request_, device_.connectorId(),
                                     device_.connectorCrtcProperty(), 0);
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
        addLayers(shown_);
        drmModeAtomicAddProperty(request_, writeback->connectorId, writeback->crtcIdProperty, 0);
        if (!writeback->clonesDisplay) {
            drmModeAtomicAddProperty(request_, device_.connectorId(),
                                     device_.connectorCrtcProperty(), device_.crtcId());
        }
        result =
            drmModeAtomicCommit(device_.fd(), request_, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
        if (result != 0) {
            throw Error::fromErrno(
                "kms: restoring " + device_.connectorName() + " after the writeback", -result);
        }
        if (!written) {
            throw Error("kms: the writeback did not complete within " +
                        std::to_string(kWritebackTimeoutMs) + " ms");
        }
        const FramebufferView whole = writebackBuffer_->view();
        return {&whole.at(left_, top_), width_, height_, whole.stridePixels};
    }

private:
    // An overlay plane for the scene: ARGB8888 and above the primary (no
    // zpos property: overlays are stacked above the primary). Empty when
    // found, else why not.
    std::string chooseOverlay() {
        const kms::Plane& primary = device_.planes().front();
        std::string why = "no overlay plane on CRTC " + std::to_string(device_.crtcId());
        for (const kms::Plane& plane : device_.planes()) {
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

    void makeLayer(Layer& layer, const kms::Plane* plane, std::uint32_t format, int x, int y,
                   int width, int height, Xrgb clear) {
        layer.plane = plane;
        layer.x = x;
        layer.y = y;
        layer.width = width;
        layer.height = height;
        for (auto& buffer : layer.buffers) {
            buffer = std::make_unique<kms::DumbBuffer>(device_.fd(), width, height, format);
            const FramebufferView whole = buffer->view();
            for (int row = 0; row < whole.height; ++row) {
                std::fill_n(&whole.at(0, row), whole.width, clear);
            }
        }
    }

    FramebufferView videoPicture(int index) const {
        const FramebufferView whole = video_.buffers[static_cast<std::size_t>(index)]->view();
        return {&whole.at(left_, top_), width_, height_, whole.stridePixels};
    }
    FramebufferView scenePicture(int index) const {
        return scene_.buffers[static_cast<std::size_t>(index)]->view();
    }
    FramebufferView drawTarget() const {
        return twoPlanes() ? scenePicture(back_) : videoPicture(back_);
    }

    // Premultiplied source-over, all four channels: src + dst * (1 - a).
    static std::uint32_t over(std::uint32_t src, std::uint32_t dst, std::uint32_t alpha) {
        std::uint32_t out = 0;
        for (int shift = 0; shift < 32; shift += 8) {
            const std::uint32_t d = (dst >> shift) & 0xFFU;
            const std::uint32_t c = ((src >> shift) & 0xFFU) + (d * (255 - alpha) + 127) / 255;
            out |= std::min(c, 255U) << shift;
        }
        return out;
    }

    // Undrawn scene pixels become transparent, drawn ones opaque: the
    // scene plane as the display blends it.
    void resolveScene(int index) {
        const FramebufferView scene = scenePicture(index);
        for (int y = 0; y < scene.height; ++y) {
            Xrgb* s = &scene.at(0, y);
            for (int x = 0; x < scene.width; ++x) s[x] = s[x] < kUndrawn ? (s[x] | kUndrawn) : 0;
        }
        resolved_ = true;
    }

    // What finish() returns: the picture the display shows, the scene plane
    // blended over the video plane. One pass over the picture.
    FramebufferView composeShown(int index) {
        const FramebufferView scene = scenePicture(index);
        const FramebufferView video = videoPicture(index);
        const FramebufferView out = composed_->view();
        for (int y = 0; y < height_; ++y) {
            const Xrgb* s = &scene.at(0, y);
            const Xrgb* v = &video.at(0, y);
            Xrgb* o = &out.at(0, y);
            for (int x = 0; x < width_; ++x) {
                const std::uint32_t a = s[x] >> 24;
                o[x] = a == 255 ? (s[x] & 0xFFFFFFU)
                       : a == 0 ? v[x]
                                : over(s[x], v[x], a) & 0xFFFFFFU;
            }
        }
        return out;
    }

    void addPlane(const Layer& layer, int index) {
        kms::addPlane(request_, *layer.plane, device_.crtcId(),
                      layer.buffers[static_cast<std::size_t>(index)]->framebufferId(), layer.x,
                      layer.y, layer.width, layer.height);
    }
    void addLayers(int index) {
        addPlane(video_, index);
        if (twoPlanes()) addPlane(scene_, index);
    }

    void modeset() {
        drmModeModeInfo mode = device_.mode();
        if (drmModeCreatePropertyBlob(device_.fd(), &mode, sizeof mode, &modeBlob_) != 0) {
            throw Error::fromErrno("kms: creating the mode blob", errno);
        }
        drmModeAtomicSetCursor(request_, 0);
        kms::addModeset(request_, device_, modeBlob_);
        addLayers(1);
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

    void commit(int index, std::uint32_t flags) {
        drmModeAtomicSetCursor(request_, 0);
        addLayers(index);
        const int result = drmModeAtomicCommit(device_.fd(), request_, flags, flips_.userData());
        if (result != 0) throw Error::fromErrno("kms: the page-flip commit", -result);
    }

    kms::KmsDevice device_;
    SoftwareRenderer renderer_;
    Layer video_;  ///< the primary plane, the whole mode
    Layer scene_;  ///< the overlay plane over the picture; no plane: one-plane path
    std::optional<MemoryFramebuffer> composed_;  ///< two planes: what the display shows
    std::unique_ptr<kms::DumbBuffer> writebackBuffer_;
    drmModeAtomicReq* request_ = nullptr;
    std::uint32_t modeBlob_ = 0;
    int back_ = 0;
    int shown_ = -1;
    bool resolved_ = false;  ///< the back scene buffer holds ARGB already (after a layer)
    int left_ = 0, top_ = 0, width_ = 0, height_ = 0;
    kms::PageFlips flips_;
};

}  // namespace

std::unique_ptr<KmsCompositor> createKmsCompositor(const CompositorConfig& config) {
    if (config.planes != "auto" && config.planes != "one") {
        throw Error("kms: compositor.planes is \"" + config.planes +
                    "\"; expected auto (an overlay plane when the display has one) or one");
    }
    return std::make_unique<KmsBackend>(config);
}

}  // namespace marq::gfx
