#pragma once
/// \file
/// The video background on the CPU: the frame's luminance as grey XRGB,
/// written straight into the target (a memory picture or a mapped scanout
/// buffer), one pass, no intermediate copy.

#include "marq/capture/frame.h"
#include "marq/gfx/framebuffer.h"

namespace marq::gfx::raster {

/// Throws marq::Error when the frame's size differs from the target's or its
/// luminance plane is missing or narrower than the width.
void drawLumaAsGray(const FramebufferView& target, const capture::Frame& frame);

/// The checks drawLumaAsGray makes, for backends that draw the video
/// elsewhere (a GL texture).
void checkVideoFrame(const capture::Frame& frame, int width, int height);

}  // namespace marq::gfx::raster
