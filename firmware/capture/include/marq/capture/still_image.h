#pragma once
/// \file
/// Single greyscale images (binary PGM, P5, 8-bit) for `marq track`. The image
/// owns its pixels; frame() views them as a one-frame Grey stream. Images with
/// maxval below 255 are scaled to 0..255; 16-bit images are rejected.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "marq/capture/frame.h"

namespace marq::capture {

class StillImage {
public:
    /// Throws marq::Error ("FILE: byte N: expected ...") on malformed input.
    static StillImage loadPgm(const std::filesystem::path& file);

    /// A Grey frame (sequence 0, timestamp 0) viewing this image's pixels;
    /// valid while the image lives.
    Frame frame() const;
    int width() const { return width_; }
    int height() const { return height_; }

private:
    int width_ = 0, height_ = 0;
    std::vector<std::uint8_t> pixels_;
};

}  // namespace marq::capture
