#pragma once
/// \file
/// KMS framebuffers made from capture buffers, so a plane scans the camera's
/// own memory out: the frame's dma-buf(s) imported (drmPrimeFDToHandle), a
/// framebuffer added over them with the frame's pitches, offsets and DRM
/// fourcc (drmModeAddFB2). One per capture buffer, made the first time the
/// buffer comes round and kept until shutdown, so after the first round of
/// buffers nothing is imported or added per frame. Buffers are told apart by
/// dma-buf fd and inode (a source that reopens its device may get the same
/// fd number for a new buffer), as egl/dmabuf_import.cpp does.

#include <array>
#include <cstdint>
#include <string>

#include "marq/capture/frame.h"

namespace marq::gfx::kms {

/// The DRM fourcc that scans out `format` as it lies in memory, 0 for none
/// (grey: a one-channel format would be shown red, not grey).
std::uint32_t drmFormatOf(capture::PixelFormat format);

class CaptureFramebuffers {
public:
    /// As many capture buffers as a V4L2 source ever streams with.
    static constexpr std::size_t kCapacity = 8;

    explicit CaptureFramebuffers(int fd) : fd_(fd) {}
    /// Removes every framebuffer; the caller must have taken them off the
    /// planes first.
    ~CaptureFramebuffers();
    CaptureFramebuffers(const CaptureFramebuffers&) = delete;
    CaptureFramebuffers& operator=(const CaptureFramebuffers&) = delete;

    /// The framebuffer over `frame`'s buffer, made the first time this
    /// buffer is seen. 0 when it cannot be made: `whyNot` then names the
    /// call and errno (the only case that allocates). A full cache replaces
    /// the entry used longest ago, never `keepA` or `keepB` (the ones on
    /// screen and queued).
    std::uint32_t framebufferFor(const capture::Frame& frame, std::uint32_t keepA,
                                 std::uint32_t keepB, std::string& whyNot);

    /// Framebuffers added so far (drmModeAddFB2 calls that succeeded).
    std::uint64_t added() const { return added_; }

private:
    struct Entry {
        int fd = -1;  ///< planes[0].dmabufFd; -1 = empty
        std::uint64_t inode = 0;
        std::uint32_t offset = 0;
        int stride = 0, width = 0, height = 0;
        capture::PixelFormat format = capture::PixelFormat::Grey;
        std::uint32_t framebuffer = 0;
        std::uint64_t lastUse = 0;
    };

    bool make(Entry& entry, const capture::Frame& frame, std::string& whyNot);
    void release(Entry& entry);

    int fd_;
    std::array<Entry, kCapacity> entries_{};
    std::uint64_t uses_ = 0, added_ = 0;
};

}  // namespace marq::gfx::kms
