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
///
/// Zero-copy video: with two planes, a frame handed over with its owner
/// (drawVideo(frame, owner)) whose format and size the primary plane takes
/// is not drawn at all: its capture buffer's dma-buf becomes a framebuffer
/// (made once per buffer) that the primary plane scans out, and the backend
/// holds the FrameRef until the flip that replaces it has completed. The
/// first frame decides; the log says which path and why, once, at info.

#include <cstdint>
#include <memory>
#include <string>

#include "marq/gfx/compositor.h"

namespace marq::gfx {

struct KmsVideoCounters {
    std::uint64_t scannedOut = 0;  ///< frames whose capture buffer the video plane scanned out
    std::uint64_t drawn = 0;       ///< frames the CPU drew into the video plane's buffer
    std::uint64_t framebuffersAdded = 0;  ///< capture buffers made framebuffers so far
    int buffersHeld = 0;  ///< capture buffers held now (on screen, queued, being drawn)
};

class KmsCompositor : public Compositor {
public:
    /// Whether the video and the scene are on two planes.
    virtual bool twoPlanes() const = 0;
    virtual KmsVideoCounters videoCounters() const = 0;
    /// How the video reaches the display and why (the line logged); empty
    /// before the first drawVideo().
    virtual const std::string& videoPath() const = 0;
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
