#pragma once
/// \file
/// Writes YUV4MPEG2 video (mono or 4:2:0). Frames are written whole (gathered
/// writes, no copy, no allocation); data goes to FILE.partial, which close()
/// or the destructor fsyncs and renames to FILE, so FILE is never half written.

#include <cstdint>
#include <filesystem>

#include "marq/capture/frame.h"

namespace marq::capture {

class Y4mWriter {
public:
    /// Throws marq::Error if the file cannot be created.
    Y4mWriter(const std::filesystem::path& file, int width, int height, PixelFormat format,
              int fpsNumerator, int fpsDenominator);
    ~Y4mWriter();
    Y4mWriter(const Y4mWriter&) = delete;
    Y4mWriter& operator=(const Y4mWriter&) = delete;

    /// Planes as in Frame: luma, then (for Yuv420) Cb and Cr of (w+1)/2 x (h+1)/2,
    /// each with any stride >= its width. Throws marq::Error if the frame's size
    /// or format differs from the stream's, or on a write error (the partial
    /// frame is then cut off again).
    void write(const Frame& frame);
    /// fsync, close and rename into place; throws marq::Error on failure (the
    /// data is then left in FILE.partial). Idempotent. The destructor calls it
    /// and logs a warning instead of throwing.
    void close();
    std::uint64_t framesWritten() const { return frames_; }

private:
    std::filesystem::path path_;
    int fd_ = -1;
    int width_, height_;
    PixelFormat format_;
    std::uint64_t frames_ = 0;
};

}  // namespace marq::capture
