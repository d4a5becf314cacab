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
    int id = -1;
    /// Corners in the board frame, metres, in marq's corner order
    /// (bottom-left, bottom-right, top-right, top-left of the marker).
    std::array<Vec3, 4> corners{};
    /// When set, only detections of this family are this marker (YAML board
    /// files name one per marker; ARToolKit's name none).
    std::optional<MarkerFamily> family{};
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
/// Pattern names instead of ids are refused. Throws marq::Error with the
/// file, line and what was expected.
Board loadArtkMultiMarkerConfig(const std::filesystem::path& file, double metresPerUnit);

/// Reads a YAML board file (docs/tracker.md, "Board files"): an optional
/// `name` and default `family`, then `markers`, each with `id`, `family`
/// (unless the board has one), and either `center` ([x, y] or [x, y, z])
/// with `size_mm` (a marker in the board plane, edges along its axes) or
/// `corners` (four [x, y, z] in marq's corner order), in millimetres.
/// Throws marq::Error with the file, line and what was expected (missing or
/// unknown key, wrong type, unknown family, an id twice in one family).
Board loadYamlBoard(const std::filesystem::path& file);

/// A board file by its extension: `.yaml` / `.yml` are YAML board files
/// (millimetres), anything else ARToolKit's format scaled by
/// `artkMetresPerUnit`.
Board loadMarkerBoard(const std::filesystem::path& file, double artkMetresPerUnit);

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
