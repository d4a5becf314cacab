#pragma once
// Private to the tracking room: the marq detector's quad stage, from a
// traced contour to four corners, and the cheap tests that spare the
// refinement and the decoder most quads of clutter. Integer only;
// allocates nothing.

#include <array>
#include <cstdint>

#include "fixed_point.h"
#include "marq/track/luma_view.h"

namespace marq::track {

/// The thesis' farthest-point corner search on the closed contour
/// (x[i], y[i]), i < length, clockwise; farthestFromStart is its point
/// farthest from point 0 when known (-1: searched here). Then checks that
/// the four arcs between the corners are straight and the quad is convex
/// and not too thin. Corners in contour order, Q8.
bool fitQuad(const std::int16_t* x, const std::int16_t* y, int length, int farthestFromStart,
             std::array<fixed::PointQ8, 4>& corners);

/// True when the quad's data area (from `low` to `high` of its sides, Q8)
/// is one flat grey: the spread of its levels stays below `spread` on a
/// 16 x 16 grid of nearest pixels, more than two per cell. Every code of
/// every family has at least four bits of each colour there, so the solid
/// squares and bars of clutter are spared the refinement and the decoder.
/// Stops at the first pair of samples that differ enough.
bool flatInside(const LumaView& view, const std::array<fixed::PointQ8, 4>& quad, int low, int high,
                int spread);

/// Moves each corner 0.7 px (diagonally half a pixel on both sides) away
/// from the quad's centre.
void expandQuad(std::array<fixed::PointQ8, 4>& corners);

}  // namespace marq::track
