#pragma once
/// \file
/// Where finished pictures go when there is no display: a Y4M video (4:2:0,
/// BT.601 full range) or a PNG sequence (DIR/frame_000000.png ...); and one
/// picture as one PNG file.

#include <filesystem>
#include <memory>

#include "marq/gfx/framebuffer.h"

namespace marq::gfx {

class FrameSink {
public:
    virtual ~FrameSink() = default;
    virtual void write(const FramebufferView& picture) = 0;
    virtual void close() = 0;
};

/// A path ending in ".y4m" gives a Y4M sink; anything else is a directory for
/// PNGs (created if missing). Throws marq::Error if it cannot be created.
std::unique_ptr<FrameSink> createFrameSink(const std::filesystem::path& target, int width,
                                           int height, int fpsNumerator, int fpsDenominator);

/// Writes `picture` to `file` as an 8-bit RGB PNG, under a temporary name
/// (FILE.tmp) renamed when complete, so a reader never sees half a file.
/// Allocates a row and the names: for single pictures (`marq track
/// --annotate`), not per frame. Throws marq::Error naming the file.
void writePng(const std::filesystem::path& file, const FramebufferView& picture);

}  // namespace marq::gfx
