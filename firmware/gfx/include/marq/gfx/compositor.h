#pragma once
/// \file
/// The graphics room's compositor interface. One frame is drawn in the order
/// of the main loop: video background, 3D scene, 2D overlay, then finish().
/// Backends: "software" (memory framebuffer) now; KMS and EGL later.

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "marq/base/camera_model.h"
#include "marq/capture/frame.h"
#include "marq/gfx/framebuffer.h"
#include "marq/track/detection.h"

namespace marq::gfx {

struct CompositorConfig {
    std::string backend = "software";
    int width = 0;  ///< output size; the video is drawn 1:1 and must match
    int height = 0;
    /// Needed for the 3D scene (cubes on markers); without it only the 2D
    /// overlay is drawn.
    std::optional<CameraModel> camera;
    double markerSizeM = 0;  ///< cube edge = marker edge
};

class Compositor {
public:
    virtual ~Compositor() = default;
    /// Video background from the frame's luminance plane.
    virtual void drawVideo(const capture::Frame& frame) = 0;
    /// A wireframe cube standing on each posed marker.
    virtual void drawScene(std::span<const track::Detection> detections) = 0;
    /// Marker outlines, corner dots and ids.
    virtual void drawOverlay(std::span<const track::Detection> detections) = 0;
    /// The finished picture, valid until the next drawVideo().
    virtual FramebufferView finish() = 0;
};

/// Throws marq::Error for an unknown backend or a bad size.
std::unique_ptr<Compositor> createCompositor(const CompositorConfig& config);

}  // namespace marq::gfx
