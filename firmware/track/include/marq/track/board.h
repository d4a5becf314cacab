#pragma once
/// \file
/// Multi-marker boards: markers glued on one rigid object, whose pose is
/// refined as one from every visible corner (more corners, spread wider, give
/// a steadier pose than any single marker, and a partly hidden board still
/// has one).

#include <array>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "marq/base/camera_model.h"
#include "marq/base/geometry.h"
#include "marq/track/detection.h"
#include "marq/track/marker_family.h"
#include "marq/track/pose.h"

namespace marq::track {

struct BoardMarker {
    /// The detection id; for a template marker named by `patternFile`, -1
    /// until assignPatternIds gives it the tracker's id for that pattern.
    int id = -1;
    /// Corners in the board frame, metres, in marq's corner order
    /// (bottom-left, bottom-right, top-right, top-left of the marker).
    std::array<Vec3, 4> corners{};
    /// When set, only detections of this family are this marker (YAML board
    /// files name one per marker; ARToolKit's name none).
    std::optional<MarkerFamily> family{};
    /// A classic ARToolKit template marker named by its .patt file (family
    /// Template), as ARToolKit's multi-marker files name them; empty for id
    /// markers and for template markers given by id.
    std::string patternFile{};
};

struct Board {
    std::string name;
    /// When set, only detections of this family count; otherwise ids of any
    /// configured family (ARToolKit's files name none).
    std::optional<MarkerFamily> family{};
    std::vector<BoardMarker> markers;
};

/// Reads ARToolKit's multi-marker file (as ARToolKitPlus's
/// markerboard_480-499.cfg): `#` comments, the marker count, then per
/// marker its id, width, centre (x y) and a 3x4 marker-to-board transform,
/// in file units; `metresPerUnit` scales them (0.001 for millimetres).
/// A marker named by a pattern file instead of an id (ARToolKit's template
/// markers, e.g. `patt.hiro`, relative to the board file) is a template
/// marker whose id assignPatternIds sets. Throws marq::Error with the file,
/// line and what was expected (a pattern file that does not load included).
Board loadArtkMultiMarkerConfig(const std::filesystem::path& file, double metresPerUnit);

/// Reads a YAML board file (docs/tracker.md, "Board files"): an optional
/// `name` and default `family`, then `markers`, each with `id`, `family`
/// (unless the board has one), and either `center` ([x, y] or [x, y, z])
/// with `size_mm` (a marker in the board plane, edges along its axes) or
/// `corners` (four [x, y, z] in marq's corner order), in millimetres. A
/// template marker has family `template` and either `id` (its index in the
/// tracker's template list) or `pattern` (its .patt file, relative to the
/// board file; the id then comes from assignPatternIds).
/// Throws marq::Error with the file, line and what was expected (missing or
/// unknown key, wrong type, unknown family, an id or pattern twice, a
/// pattern file that does not load).
Board loadYamlBoard(const std::filesystem::path& file);

/// A board file by its extension: `.yaml` / `.yml` are YAML board files
/// (millimetres), anything else ARToolKit's format scaled by
/// `artkMetresPerUnit`.
Board loadMarkerBoard(const std::filesystem::path& file, double artkMetresPerUnit);

/// Gives every board marker named by a pattern file the id the tracker
/// reports for that pattern: its index in `templateFiles` (the same file,
/// compared by canonical path), after appending the boards' patterns not
/// listed yet, in board order. createTracker calls it, so a board can bring
/// its own patterns. Throws marq::Error when a template marker given by id
/// has no pattern in the list, or one board holds a pattern twice.
void assignPatternIds(std::vector<Board>& boards, std::vector<std::string>& templateFiles);

/// The pose of one board in one frame.
struct BoardPose {
    int board = -1;  ///< index in TrackerConfig::boards
    bool valid = false;
    Pose boardToCamera;
    int markersUsed = 0;             ///< visible board markers whose corners were used
    double reprojectionErrorPx = 0;  ///< RMS over those corners
};

class UndistortionMap;

/// Estimates one board's pose from a frame's detections: the corners of every
/// detected board marker, undistorted, go into one Gauss-Newton refinement
/// (the single-marker estimator's, over all points; fixed point or its
/// double reference), seeded with both planar solutions of the largest
/// visible marker. Allocates only in the constructor.
class BoardEstimator {
public:
    explicit BoardEstimator(Board board);

    const Board& board() const { return board_; }
    /// Undistorts the corners through this table (owned by the caller, which
    /// keeps it alive) instead of the calibration's iterative inverse.
    void setUndistortion(const UndistortionMap* map) { undistortion_ = map; }
    BoardPose estimate(std::span<const Detection> detections, const CameraModel& camera,
                       PoseArithmetic arithmetic);

private:
    struct MarkerFrame {
        Pose markerToBoard;
        double edgeM = 0;
    };
    Board board_;
    std::vector<MarkerFrame> frames_;
    double unitM_ = 1;
    const UndistortionMap* undistortion_ =
        nullptr;  ///< fixed point's length unit: the largest corner coordinate
    // Per frame: the used corners (board frame) and their ideal pixels.
    std::vector<Vec3> model_;
    std::vector<Vec2> pixels_;
};

}  // namespace marq::track
