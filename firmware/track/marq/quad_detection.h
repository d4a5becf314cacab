#pragma once
// Private to the tracking room: the vocabulary of the marq detector's
// stages (quad_detector.h runs them): its configuration, the pixel windows
// it searches and the markers it reports.

#include <array>
#include <cstdint>

#include "fixed_point.h"

namespace marq::track {

enum class ThresholdMode {
    Adaptive,  ///< per-tile midpoint of the local minimum and maximum
    Fixed,     ///< one grey level for the whole picture
    Automatic  ///< the thesis' heuristic: from the last marker, random while lost
};

struct QuadDetectorConfig {
    ThresholdMode threshold = ThresholdMode::Adaptive;
    int fixedThreshold = 100;  ///< grey level for ThresholdMode::Fixed
    int tileShift = 3;         ///< adaptive tiles are 2^tileShift pixels square
    int minContrast = 20;      ///< grey levels of local contrast below which nothing is dark
    /// Adaptive threshold at min + (max - min) * darkEighths / 8: below the
    /// midpoint, so sensor noise on flat areas does not percolate into
    /// large dark clusters (the edges are found again by the refinement).
    int darkEighths = 3;
    int minPerimeterPx = 24;  ///< contour length of the smallest marker searched
    int maxBitErrors = 2;
    std::uint32_t randomSeed = 0x6d617271;  ///< threshold search while lost (Automatic)
    /// Region-of-interest tracking: a frame after one with markers searches
    /// only windows around them (grown by roiMarginPx, at least, and half the
    /// marker), and the whole frame at least every fullFrameInterval frames
    /// and whenever a window lost its marker. 1 = every frame is a full pass.
    int fullFrameInterval = 1;
    int roiMarginPx = 16;
};

/// Pixels [x0, x1) x [y0, y1).
struct PixelWindow {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// One decoded marker. Corners in marq's order (bottom-left, bottom-right,
/// top-right, top-left of the marker) and pixel convention (geometry.h).
struct QuadDetection {
    /// Index into the code tables given to the detector; the number of
    /// tables for a template marker (id = pattern index).
    int table = 0;
    int id = -1;
    int bitErrors = 0;
    int decisionMargin = 0;     ///< grey levels between the bits and their threshold
    int confidenceQ16 = 65536;  ///< template correlation (id markers: 1)
    int blackLevel = 0;         ///< mean grey of the border and the quiet zone
    int whiteLevel = 0;
    std::array<fixed::PointQ8, 4> corners{};
};

}  // namespace marq::track
