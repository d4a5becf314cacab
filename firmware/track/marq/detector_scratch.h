#pragma once
// Private to the tracking room: the memory the marq detector's stages
// share within a frame (quad_detector.h). Sized by resize() for a frame size
// and reused; the stages write and read it, nothing in it outlives a frame
// except the sizes.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fixed_point.h"

namespace marq::track {

/// A fitted quad waiting for the decoder: corners in contour order
/// (clockwise on screen), Q8.
struct QuadCandidate {
    std::array<fixed::PointQ8, 4> corners;
};

struct DetectorScratch {
    /// Quads found before the decoder runs; when full, the detector decodes
    /// them and carries on (256 quads: a cluttered 640x480 frame has ~90).
    static constexpr std::size_t kCandidateCapacity = 256;

    /// Sizes everything for frames of width x height and tiles of
    /// 2^tileShift pixels; allocates only when the size changes.
    void resize(int width, int height, int tileShift);

    int width = 0, height = 0;
    int tilesX = 0, tilesY = 0;
    std::vector<std::uint8_t> tileMin, tileMax;      // per tile
    std::vector<std::uint8_t> threshold;             // per tile, after the 3x3 window
    std::vector<std::uint8_t> spanMin, spanMax;      // per tile, over it and its row neighbours
    std::vector<std::uint8_t> columnMin, columnMax;  // per column, one tile row
    // One bit per pixel, set where it is darker than its tile's threshold:
    // pixel (x, y) at bit x + 8 of row y + 1, so the margins (one byte left,
    // at least one right, one row above and below) read light. Rows are
    // whole 64-bit words; only the searched windows are current.
    std::vector<std::uint8_t> darkBits;
    std::vector<std::uint8_t> visitedBits;  // same layout: pixels on contours traced this pass
    int darkBitsStride = 0;                 // bytes per row
    /// The byte of darkBits (and visitedBits) holding pixel (x, y), at bit (x + 8) & 7.
    std::size_t bitByteOf(int x, int y) const {
        return static_cast<std::size_t>(y + 1) * static_cast<std::size_t>(darkBitsStride) +
               static_cast<std::size_t>((x + 8) >> 3);
    }
    /// The contour being traced (contour.h), as long as the longest possible.
    std::vector<std::int16_t> contourX, contourY;
    /// The contour follower's step per (direction behind, neighbourhood),
    /// for this frame width's rows (buildContourSteps).
    std::vector<std::int32_t> stepTable;
    std::vector<std::int32_t> sampleLevels;  // decoder: grey of every sampled cell
    std::vector<QuadCandidate> candidates;   // reserved kCandidateCapacity
};

/// 16 and 64 bits of a bit row, bit 0 = the lowest pixel, whatever the
/// host's byte order.
inline int load16(const std::uint8_t* bytes) {
    std::uint16_t word = 0;
    std::memcpy(&word, bytes, sizeof word);
    if constexpr (std::endian::native == std::endian::big) word = __builtin_bswap16(word);
    return word;
}

inline std::uint64_t load64(const std::uint8_t* bytes) {
    std::uint64_t word = 0;
    std::memcpy(&word, bytes, sizeof word);
    if constexpr (std::endian::native == std::endian::big) word = __builtin_bswap64(word);
    return word;
}

}  // namespace marq::track
