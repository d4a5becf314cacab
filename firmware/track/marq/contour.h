#pragma once
// Private to the tracking room: the marq detector's contour stage. Moore
// boundary following over the dark-pixel bits of DetectorScratch, with
// the step of every (direction behind, 3x3 neighbourhood) from a table.
// Integer only; allocates nothing.

#include <cstdint>
#include <vector>

#include "detector_scratch.h"
#include "quad_detection.h"

namespace marq::track {

/// The contour follower's steps for rows of rowBits bits (DetectorScratch::
/// stepTable): per direction of the light neighbour behind and 3x3
/// neighbourhood, the offset of the next pixel's bit (a multiple of 64
/// above the move and the new direction behind, 3 bits each), 0 when no
/// neighbour is dark. Allocates; called when the frame width changes.
void buildContourSteps(int rowBits, std::vector<std::int32_t>& steps);

struct ContourRules {
    int minPerimeterPx = 24;
    /// Holes are kept too (reversed-border families: a light square inside
    /// a dark ring), walked clockwise like outer boundaries.
    bool keepHoles = false;
};

/// A traced contour in scratch.contourX/Y, points 0..length-1, clockwise.
struct TracedContour {
    int length = 0;  ///< 0: not a closed boundary the quad fit wants
    /// The point farthest from point 0 (the quad fit's first vertex); -1
    /// when not known (a hole, whose points were reversed).
    int farthestFromStart = -1;
};

/// Traces the 8-connected boundary through (startX, startY), whose left
/// neighbour is light, inside `clip` (a contour touching its edge inside
/// the picture is dropped), and marks it in scratch.visitedBits. A trace
/// stops at a boundary traced before in this pass.
TracedContour traceContour(DetectorScratch& scratch, const PixelWindow& clip,
                           const ContourRules& rules, int startX, int startY);

}  // namespace marq::track
