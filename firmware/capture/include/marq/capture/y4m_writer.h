#pragma once
/// \file
/// Writes YUV4MPEG2 video (mono or 4:2:0). Frames are written whole with one
/// write per plane; the file is fsync'ed and closed by close() or the destructor.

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

    /// Planes as in Frame: luma, then (for Yuv420) Cb and Cr of (w+1)/2 x (h+1)/2.
    void write(const Frame& frame);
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
