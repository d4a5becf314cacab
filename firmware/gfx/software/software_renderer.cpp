#include "software/software_renderer.h"

#include "overlay/marker_overlay.h"
#include "raster/video.h"

namespace marq::gfx {

SoftwareRenderer::SoftwareRenderer(const CompositorConfig& config)
    : markers_(config.markerSizeM), meshes_(config.width, config.height) {
    if (config.camera) projection_ = projectionFor(*config.camera, config.width, config.height);
    markerList_.items.reserve(markers_.capacity());
}

void SoftwareRenderer::drawVideo(const FramebufferView& target, const capture::Frame& frame) {
    raster::drawVideo(target, frame);
    beginFrame();
}

void SoftwareRenderer::drawScene(const FramebufferView& target,
                                 std::span<const Detection> detections) {
    if (!projection_) return;
    markers_.build(detections, markerList_);
    meshes_.draw(target, markerList_, *projection_);
}

void SoftwareRenderer::drawMeshes(const FramebufferView& target, const DrawList& list) {
    if (list.projection) {
        meshes_.draw(target, list, *list.projection);
    } else if (projection_) {
        meshes_.draw(target, list, *projection_);
    }
}

void SoftwareRenderer::drawOverlay(const FramebufferView& target,
                                   std::span<const Detection> detections) {
    FramebufferCanvas canvas(target);
    drawMarkerOverlay(canvas, detections);
}

}  // namespace marq::gfx
