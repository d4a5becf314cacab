#pragma once
// Private to the tracking room: the marq detector's region-of-interest
// search. Windows around the markers of the last frame, and whether a
// window search found them all again. Allocates nothing (the vectors are
// reserved by the caller).

#include <span>
#include <vector>

#include "quad_detection.h"

namespace marq::track {

/// A marker of the last frame.
struct SeenMarker {
    int table = 0, id = 0;
    PixelWindow box;  ///< bounding box of its corners, pixels
};

/// The markers of this frame, for the next one's windows.
void rememberMarkers(std::span<const QuadDetection> detections, std::vector<SeenMarker>& seen);

/// Windows around the seen markers: each box grown by marginPx or half the
/// marker, whichever is more, snapped to tiles of 2^tileShift pixels and
/// clipped to the frame; overlapping windows are merged, so every pixel is
/// searched once and a marker spanning two windows is not cut by either.
void planWindows(std::span<const SeenMarker> seen, int marginPx, int tileShift, int width,
                 int height, std::vector<PixelWindow>& windows);

/// True when every seen marker is among the detections (else it may have
/// moved farther than the margin, and the full pass looks for it).
bool allFoundAgain(std::span<const SeenMarker> seen, std::span<const QuadDetection> detections);

}  // namespace marq::track
