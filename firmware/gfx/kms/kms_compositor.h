#pragma once
/// \file
/// The "kms" backend: the CPU renderer draws straight into dumb scanout
/// buffers, two of each, finish() queues them with a nonblocking atomic
/// commit and the next frame waits for that page flip before drawing into
/// the others. A picture smaller than the mode is centred on black.
///
/// Planes: where the CRTC offers an overlay plane with ARGB8888 above the
/// primary (vkms with enable_overlay=1), the video goes to the primary plane
/// and the scene and overlay to the overlay plane, transparent where nothing
/// was drawn, and the display blends them; otherwise (or with
/// `compositor.planes: one`) everything is drawn into the primary plane's
/// buffer. The log says which.

#include <memory>

#include "marq/gfx/compositor.h"

namespace marq::gfx {

class KmsCompositor : public Compositor {
public:
    /// Whether the video and the scene are on two planes.
    virtual bool twoPlanes() const = 0;
    /// The CRTC's writeback connector's copy of what the display shows now
    /// (the planes as the hardware blended them), the picture's area of it.
    /// One blocking commit; for tests on a display that has writeback
    /// (vkms). Throws marq::Error without a writeback connector.
    virtual FramebufferView readWriteback() = 0;
};

/// Throws marq::Error when no usable DRM device or mode is found, or for a
/// bad `planes` value.
std::unique_ptr<KmsCompositor> createKmsCompositor(const CompositorConfig& config);

}  // namespace marq::gfx
