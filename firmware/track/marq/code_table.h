#pragma once
// Private to the tracking room: the codes of one square-marker family in the
// layout the marq decoder reads them (AprilTag's conventions: cells on a grid
// of widthAtBorder cells between the outer corners of the border, bit 0 is
// the most significant bit of the code, white reads as 1).

#include <cstdint>
#include <string>
#include <vector>

#include "marq/track/marker_family.h"

namespace marq::track {

struct CodeTable {
    MarkerFamily family = MarkerFamily::Tag36h11;
    int widthAtBorder = 8;        ///< cells from outer border corner to corner
    bool reversedBorder = false;  ///< border ring white and the ring outside it black
    int minHamming = 11;
    /// Cell (x, y) of every bit in reading order; may lie outside the border
    /// (negative or >= widthAtBorder) for families with bits outside it.
    std::vector<std::int16_t> bitX, bitY;
    std::vector<std::uint64_t> codes;  ///< index = marker id
    /// For rotation k (a quarter turn each, k = 0..3): rotatedBit[k][i] is the
    /// bit whose cell bit i's cell turns into.
    std::vector<std::uint8_t> rotatedBit[4];
    /// Codes sorted, with their ids, for the exact-match lookup.
    std::vector<std::uint64_t> sortedCodes;
    std::vector<std::int32_t> sortedIds;
};

/// The code table of a family: AprilTag ones read from libapriltag's family
/// objects, ARToolKitPlus ones generated from their codes' definitions.
/// Throws marq::Error if the family's bit layout is not rotation symmetric.
CodeTable codeTableFor(MarkerFamily family);

}  // namespace marq::track
