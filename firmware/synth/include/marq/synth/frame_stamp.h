#pragma once
/// \file
/// A frame number drawn into the picture, so a test that captures the video
/// back (through a virtual camera, an encoder, a display) can tell which
/// source frame it got and detect skipped or repeated frames.
///
/// Layout: a row of 18 square blocks along the top-left edge — a white start
/// block, 16 bits of the frame number (most significant first, white = 1,
/// black = 0), a black stop block — inside a white margin of half a block,
/// read from the centre of each block so it survives blur and mild scaling.

#include <cstdint>
#include <optional>

namespace marq::synth {

constexpr int kStampBits = 16;
constexpr int kStampBlocks = kStampBits + 2;

/// Block edge in pixels for a picture of this width (8 at 640).
int stampBlockSize(int width);

/// Draws `frameNumber` (mod 65536) into an 8-bit luminance plane.
void drawFrameStamp(std::uint8_t* luma, int width, int height, int stride,
                    std::uint32_t frameNumber);

/// Reads the stamp back; nullopt when the start/stop blocks are not where they
/// should be (no stamp, or a picture too damaged to trust).
std::optional<std::uint32_t> readFrameStamp(const std::uint8_t* luma, int width, int height,
                                            int stride, int pixelStep = 1);

}  // namespace marq::synth
