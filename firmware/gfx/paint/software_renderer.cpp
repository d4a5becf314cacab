#include "paint/software_renderer.h"

#include "paint/raster.h"
#include "paint/video.h"

namespace marq::gfx {

SoftwareRenderer::SoftwareRenderer(const CompositorConfig& config)
    : meshes_(config.width, config.height) {
    if (config.camera) projection_ = projectionFor(*config.camera, config.width, config.height);
}

void SoftwareRenderer::drawVideo(const FramebufferView& target, const capture::Frame& frame) {
    raster::drawVideo(target, frame);
    beginFrame();
}

void SoftwareRenderer::drawMeshes(const FramebufferView& target, const DrawList& list) {
    if (list.projection) {
        meshes_.draw(target, list, *list.projection);
    } else if (projection_) {
        meshes_.draw(target, list, *projection_);
    }
}

void SoftwareRenderer::drawRects(const FramebufferView& target, const RectList& rects) {
    for (const SolidRect& r : rects.rects()) raster::fillRect(target, r.x, r.y, r.w, r.h, r.color);
}

}  // namespace marq::gfx
