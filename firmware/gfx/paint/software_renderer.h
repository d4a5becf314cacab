#pragma once
/// \file
/// Everything the CPU draws for one frame, into a target it is handed each
/// time: the memory picture of the "software" backend or the back scanout
/// buffer of "kms".

#include <optional>

#include "marq/gfx/compositor.h"
#include "paint/mesh_renderer.h"

namespace marq::gfx {

class SoftwareRenderer {
public:
    explicit SoftwareRenderer(const CompositorConfig& config);

    /// The video background, then beginFrame().
    void drawVideo(const FramebufferView& target, const capture::Frame& frame);
    /// Starts a frame without drawing the video (a display scanning the
    /// capture buffer out shows it): the depth buffer is cleared by the
    /// frame's first 3D draw.
    void beginFrame() { meshes_.beginFrame(); }
    void drawMeshes(const FramebufferView& target, const DrawList& list);
    void drawRects(const FramebufferView& target, const RectList& rects);
    void drawLayer(const FramebufferView& target, const LayerView& layer) {
        blendLayer(target, layer);
    }

private:
    std::optional<Mat4f> projection_;  ///< none without a calibration
    raster::MeshRenderer meshes_;
};

}  // namespace marq::gfx
