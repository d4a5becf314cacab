#pragma once
/// \file
/// The square-marker families the tracking room can read: part of the
/// detection message (marq/base/detection.h) that track produces and gfx
/// draws, so both rooms name a family the same way.

#include <string_view>

namespace marq {

/// AprilTag families with a black border on white (the codes come from
/// libapriltag's tables) and ARToolKitPlus's id markers: simple id (9 bits,
/// four-fold redundancy) with the standard border (1/4 of the marker width)
/// or the thin one (1/8), and BCH id (12 bits, thin border).
enum class MarkerFamily {
    Tag36h11,
    Tag36h10,
    Tag25h9,
    Tag16h5,
    ArtkSimple,
    ArtkSimpleThin,
    ArtkBch,
    /// Classic ARToolKit template (.patt) markers, matched by correlation;
    /// the id is the pattern's index in TrackerConfig::templateFiles (after
    /// the patterns boards name are appended, board.h assignPatternIds).
    Template
};

std::string_view familyName(MarkerFamily family);
/// "tag36h11" -> Tag36h11, "template" -> Template; throws marq::Error naming
/// the known families otherwise.
MarkerFamily parseFamily(std::string_view name);

}  // namespace marq
