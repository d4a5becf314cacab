#pragma once
/// \file
/// The graphics room's compositor interface: it only draws. One frame is
/// drawn in the order of the main loop: the video background, meshes (draw
/// lists), the 2D layers (solid rectangles, then the widget layer), then
/// finish(). What to draw is content built by the caller: the marker cubes
/// and overlay (marq/gfx/marker_content.h), a scene graph, the widgets.
/// Backends, chosen by name (each in its own folder, the optional ones built
/// when their libraries are found):
/// - "software": the CPU renderer into memory (tests, `marq replay` output);
/// - "kms": the CPU renderer straight into DRM/KMS dumb scanout buffers,
///   atomic modesetting and page flips (MARQ_WITH_KMS);
/// - "egl": OpenGL ES 2 through headless EGL (surfaceless or pbuffer) into
///   memory (MARQ_WITH_EGL).
/// - "egl-kms": the same GLES2 renderer on the display through GBM and
///   EGL's GBM platform, atomic page flips (MARQ_WITH_EGL and MARQ_WITH_KMS).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "marq/base/camera_model.h"
#include "marq/capture/frame.h"
#include "marq/capture/frame_pool.h"
#include "marq/gfx/canvas.h"
#include "marq/gfx/draw_list.h"
#include "marq/gfx/framebuffer.h"

namespace marq::gfx {

struct CompositorConfig {
    std::string backend = "software";
    int width = 0;  ///< output size; the video is drawn 1:1 and must match
    int height = 0;
    /// The projection of draw lists that bring none (the marker cubes);
    /// without it such lists are not drawn, only the 2D layers.
    std::optional<CameraModel> camera;
    /// "kms": the DRM device (/dev/dri/cardN); empty = the first one with a
    /// connected display.
    std::string device;
    /// "kms": "auto" puts the video and the scene on two planes when the
    /// CRTC offers an overlay plane that can blend, "one" draws everything
    /// into the primary plane.
    std::string planes = "auto";
};

class Compositor {
public:
    virtual ~Compositor() = default;
    /// Video background in colour from the frame's own format (grey, NV12,
    /// I420, YUYV as BT.601 limited range; packed RGB as it is).
    virtual void drawVideo(const capture::Frame& frame) = 0;
    /// The same, for a frame the backend may go on reading after finish():
    /// `owner` is the FrameRef holding the buffer `frame` describes. A
    /// backend that scans the capture buffer out as it is ("kms" with a
    /// plane that takes its format) keeps a copy of `owner` until the
    /// display no longer reads the buffer; the others draw the frame and
    /// keep nothing. The owner's FramePool must outlive the compositor.
    virtual void drawVideo(const capture::Frame& frame, const capture::FrameRef& owner) {
        static_cast<void>(owner);
        drawVideo(frame);
    }
    /// 3D content (the marker cubes, a scene graph's draw list),
    /// depth-tested against every draw list drawn since drawVideo(). Needs
    /// the camera or list.projection (no-op without either). Keeps no
    /// pointer into the list after the call.
    virtual void drawMeshes(const DrawList& list) = 0;
    /// Opaque solid rectangles (the marker overlay) straight onto the
    /// picture, in the list's order.
    virtual void drawRects(const RectList& rects) = 0;
    /// The widget layer (marq/gfx/ui.h, docs/widgets.md) blended over
    /// everything drawn so far: premultiplied source-over, only the rows'
    /// ink spans; GL re-uploads only `layer.changed`.
    virtual void drawLayer(const LayerView& layer) = 0;
    /// The finished picture, valid until the next drawVideo().
    virtual FramebufferView finish() = 0;
};

/// The backend names this build offers, "software" first.
std::vector<std::string> compositorBackends();

/// Throws marq::Error for an unknown backend, a bad size, or a backend that
/// cannot start here (no DRM device, no EGL display) with the reason.
std::unique_ptr<Compositor> createCompositor(const CompositorConfig& config);

}  // namespace marq::gfx
