#pragma once
/// \file
/// The "software" backend: draws into a MemoryFramebuffer on the CPU. Also
/// the reference the GPU backends are compared against.

#include "marq/gfx/compositor.h"

namespace marq::gfx {

/// Colours of the drawing, public so tests and other backends agree on them.
namespace palette {
constexpr Xrgb kCubeBase = rgb(0x00, 0xFF, 0xFF);  ///< bottom face and verticals
constexpr Xrgb kCubeTop = rgb(0xFF, 0xFF, 0x00);
constexpr Xrgb kOutline = rgb(0x00, 0xFF, 0x00);
constexpr Xrgb kCorner = rgb(0xFF, 0x00, 0x00);
constexpr Xrgb kFirstCorner = rgb(0xFF, 0x00, 0xFF);  ///< corner 0, bottom-left
constexpr Xrgb kLabel = rgb(0xFF, 0xFF, 0xFF);
constexpr Xrgb kLabelShadow = rgb(0x00, 0x00, 0x00);
}  // namespace palette

constexpr int kLineThickness = 2;
constexpr int kCornerDotSize = 5;

class SoftwareCompositor final : public Compositor {
public:
    /// Expects a validated config (positive size); see createCompositor().
    explicit SoftwareCompositor(const CompositorConfig& config);

    void drawVideo(const capture::Frame& frame) override;
    void drawScene(std::span<const track::Detection> detections) override;
    void drawOverlay(std::span<const track::Detection> detections) override;
    FramebufferView finish() override;

private:
    void drawCube(const track::Detection& detection);
    void drawLabel(const track::Detection& detection);

    int width_;
    int height_;
    std::optional<CameraModel> camera_;
    double markerSizeM_;
    MemoryFramebuffer framebuffer_;
    FramebufferView view_;
};

}  // namespace marq::gfx
