#include "detector_scratch.h"

namespace marq::track {

void DetectorScratch::resize(int frameWidth, int frameHeight, int tileShift) {
    width = frameWidth;
    height = frameHeight;
    const int tile = 1 << tileShift;
    tilesX = (width + tile - 1) / tile;
    tilesY = (height + tile - 1) / tile;
    const auto tiles = static_cast<std::size_t>(tilesX) * tilesY;
    tileMin.assign(tiles, 0);
    tileMax.assign(tiles, 0);
    threshold.assign(tiles, 0);
    spanMin.assign(tiles, 0);
    spanMax.assign(tiles, 0);
    darkBitsStride = (width + 16 + 63) / 64 * 8;
    darkBits.assign(static_cast<std::size_t>(darkBitsStride) * (height + 2), 0);
    visitedBits.assign(darkBits.size(), 0);
    columnMin.assign(static_cast<std::size_t>(width), 0);
    columnMax.assign(static_cast<std::size_t>(width), 0);
    const std::size_t longest = 4 * static_cast<std::size_t>(width + height) + 16;
    contourX.resize(longest);
    contourY.resize(longest);
    candidates.reserve(kCandidateCapacity);
}

}  // namespace marq::track
