#pragma once
/// \file
/// The "software" backend: the CPU renderer into a MemoryFramebuffer. Also
/// the reference the GL backend is compared against.

#include "marq/gfx/compositor.h"
#include "paint/software_renderer.h"

namespace marq::gfx {

class SoftwareCompositor final : public Compositor {
public:
    /// Expects a validated config (positive size); see createCompositor().
    explicit SoftwareCompositor(const CompositorConfig& config)
        : framebuffer_(config.width, config.height),
          view_(framebuffer_.view()),
          renderer_(config) {}

    void drawVideo(const capture::Frame& frame) override { renderer_.drawVideo(view_, frame); }
    void drawMeshes(const DrawList& list) override { renderer_.drawMeshes(view_, list); }
    void drawRects(const RectList& rects) override { renderer_.drawRects(view_, rects); }
    void drawLayer(const LayerView& layer) override { renderer_.drawLayer(view_, layer); }
    FramebufferView finish() override { return view_; }

private:
    MemoryFramebuffer framebuffer_;
    FramebufferView view_;
    SoftwareRenderer renderer_;
};

}  // namespace marq::gfx
