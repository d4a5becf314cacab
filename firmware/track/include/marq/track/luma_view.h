#pragma once
/// \file
/// The tracker's only input: luminance samples read in place from a frame.

#include <cstdint>

namespace marq::track {

struct LumaView {
    const std::uint8_t* pixels = nullptr;  ///< sample (0,0)
    int width = 0;
    int height = 0;
    int stride = 0;     ///< bytes between rows
    int pixelStep = 1;  ///< bytes between horizontally adjacent samples (2 for YUYV)
    /// The frame's capture time (capture::Frame::timestampNs), which paces
    /// the pose filter; kNoTimestamp for a picture without one (the filter
    /// then assumes TrackerConfig::frameRateHz).
    std::int64_t timestampNs = kNoTimestamp;

    static constexpr std::int64_t kNoTimestamp = INT64_MIN;

    std::uint8_t at(int x, int y) const { return pixels[y * stride + x * pixelStep]; }
};

}  // namespace marq::track
