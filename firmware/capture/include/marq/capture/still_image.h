#pragma once
/// \file
/// Single greyscale images (binary PGM, P5, 8-bit) for `marq track`. The image
/// owns its pixels; frame() views them as a one-frame Grey stream.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "marq/capture/frame.h"

namespace marq::capture {

class StillImage {
public:
    /// Throws marq::Error ("FILE: byte N: expected ...") on malformed input.
    static StillImage loadPgm(const std::filesystem::path& file);

    Frame frame() const;
    int width() const { return width_; }
    int height() const { return height_; }

private:
    int width_ = 0, height_ = 0;
    std::vector<std::uint8_t> pixels_;
};

}  // namespace marq::capture
