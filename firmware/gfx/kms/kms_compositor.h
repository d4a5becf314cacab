#pragma once
/// \file
/// The "kms" backend: the CPU renderer draws straight into one of two dumb
/// scanout buffers (the video from the luma plane, then the scene and the
/// overlay), finish() queues it with a nonblocking atomic commit and the
/// next frame waits for that page flip before drawing into the other one.
/// A picture smaller than the mode is centred on black.

#include <memory>

#include "marq/gfx/compositor.h"

namespace marq::gfx {

/// Throws marq::Error when no usable DRM device or mode is found.
std::unique_ptr<Compositor> createKmsCompositor(const CompositorConfig& config);

}  // namespace marq::gfx
