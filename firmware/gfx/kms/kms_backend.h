#pragma once
/// \file
/// The "kms" backend's class (kms/kms_compositor.h says what it does): the
/// DRM device and its mode, the two scanout buffers of each plane, the
/// capture buffers made framebuffers, the CPU renderer and the page flips.
/// Everything runs on the thread that draws.

#include <xf86drmMode.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "kms/capture_framebuffers.h"
#include "kms/dumb_buffer.h"
#include "kms/kms_compositor.h"
#include "kms/kms_device.h"
#include "kms/page_flip.h"
#include "paint/software_renderer.h"

namespace marq::gfx::kms {

/// What the video plane scans out for one commit: a dumb buffer the CPU drew
/// into (no owner) or a capture buffer, held by `owner` while the display
/// may read it.
struct VideoScanout {
    std::uint32_t framebuffer = 0;
    capture::FrameRef owner;
};

/// One plane's scanout: two buffers and where they go on the CRTC.
struct PlaneLayer {
    const Plane* plane = nullptr;
    std::array<std::unique_ptr<DumbBuffer>, 2> buffers;
    int x = 0, y = 0, width = 0, height = 0;  ///< CRTC rectangle = buffer size
};

/// A frame: drawVideo() waits for the last page flip and draws (or scans
/// out) the video into the back buffers, the draws go into the back scene
/// buffer (two planes) or the back video buffer (one), finish() commits
/// them with a nonblocking atomic page flip.
class KmsBackend final : public KmsCompositor {
public:
    explicit KmsBackend(const CompositorConfig& config);
    ~KmsBackend() override;

    void drawVideo(const capture::Frame& frame) override { startFrame(frame, nullptr); }
    void drawVideo(const capture::Frame& frame, const capture::FrameRef& owner) override;
    void drawMeshes(const DrawList& list) override { renderer_.drawMeshes(drawTarget(), list); }
    void drawRects(const RectList& rects) override { renderer_.drawRects(drawTarget(), rects); }
    void drawLayer(const LayerView& layer) override;
    FramebufferView finish() override;

    bool twoPlanes() const override { return scene_.plane != nullptr; }
    KmsVideoCounters videoCounters() const override;
    const std::string& videoPath() const override { return videoPath_; }
    FramebufferView readWriteback() override;

private:
    // The video (drawn, or the capture buffer when `owner` lets it be held)
    // and a cleared scene plane.
    void startFrame(const capture::Frame& frame, const capture::FrameRef* owner);

    // An overlay plane for the scene: ARGB8888 and above the primary (no
    // zpos property: overlays are stacked above the primary). Empty when
    // found, else why not.
    std::string chooseOverlay();

    void makeLayer(PlaneLayer& layer, const Plane* plane, std::uint32_t format, int x, int y,
                   int width, int height, Xrgb clear);

    FramebufferView videoPicture(int index) const;
    FramebufferView scenePicture(int index) const;
    FramebufferView drawTarget() const;

    // Premultiplied source-over, all four channels: src + dst * (1 - a).
    static std::uint32_t over(std::uint32_t src, std::uint32_t dst, std::uint32_t alpha);

    // Undrawn scene pixels become transparent, drawn ones opaque: the
    // scene plane as the display blends it.
    void resolveScene(int index);

    // What finish() returns: the picture the display shows, the scene plane
    // blended over the video plane. One pass over the picture.
    FramebufferView composeShown(int index);

    // The video plane scans out `videoFramebuffer` (a dumb buffer of the
    // mode's size, or a capture buffer over the picture), the scene plane
    // its buffer `sceneIndex`.
    void addLayers(std::uint32_t videoFramebuffer, int sceneIndex);

    // Waits for the flip in flight; once it is done the display reads the
    // buffers it queued, and the capture buffer shown before goes back to
    // its source.
    void waitForFlip();

    void choosePath(const std::string& why);

    // The framebuffer over the frame's capture buffer, 0 when the video is
    // drawn by the CPU. The first frame decides (and the log says) whether
    // capture buffers are scanned out at all.
    std::uint32_t captureFramebuffer(const capture::Frame& frame);

    void modeset();

    KmsDevice device_;
    CaptureFramebuffers captureFramebuffers_;  ///< after device_: removed before it closes
    SoftwareRenderer renderer_;
    PlaneLayer video_;  ///< the primary plane, the whole mode
    PlaneLayer scene_;  ///< the overlay plane over the picture; no plane: one-plane path
    std::optional<MemoryFramebuffer> composed_;  ///< two planes: what the display shows
    std::unique_ptr<DumbBuffer> writebackBuffer_;
    drmModeAtomicReq* request_ = nullptr;
    std::uint32_t modeBlob_ = 0;
    int back_ = 0;
    int shown_ = -1;
    bool resolved_ = false;  ///< the back scene buffer holds ARGB already (after a layer)
    /// The video plane: on screen, queued by the last finish(), and what the
    /// frame being drawn will put there.
    VideoScanout shownVideo_, queuedVideo_, nextVideo_;
    std::string noZeroCopy_;  ///< set when the layout rules zero-copy out
    std::string videoPath_;   ///< decided by the first drawVideo(), logged once
    bool zeroCopy_ = false;
    bool warnedFallback_ = false;
    KmsVideoCounters counters_;
    int left_ = 0, top_ = 0, width_ = 0, height_ = 0;
    PageFlips flips_;
};

}  // namespace marq::gfx::kms
