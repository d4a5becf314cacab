#pragma once
// Private to the tracking room: the marq detector's sub-pixel corners.
// Edge fitting across each side of a quad and the intersection of the
// fitted lines (the crossings themselves: edge_refine.h). Integer only;
// allocates nothing.

#include <array>

#include "fixed_point.h"
#include "marq/track/luma_view.h"

namespace marq::track {

/// Moves the quad's corners (clockwise, Q8) onto the lines fitted through
/// the edge crossings of its sides; false (corners unchanged) when a side
/// is too short, too faint (below minContrast grey levels) or its line
/// lands far from the corner. The crossing level is the one interpolated
/// between the quad corners' levels (cornerLevelQ8, Q8, quad order), or
/// without them the midpoint of each profile's extremes.
bool refineCorners(const LumaView& view, std::array<fixed::PointQ8, 4>& corners, int minContrast,
                   const int* cornerLevelQ8 = nullptr);

}  // namespace marq::track
