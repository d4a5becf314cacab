// Multi-marker boards: ARToolKit's file format and the board pose, in fixed
// point (through fixed::refinePointPoseQ) or its double reference.

#include "marq/track/board.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "marq/base/error.h"
#include "marq/track/template_pattern.h"
#include "marq/track/undistortion_map.h"
#include "pose/fixed_pose.h"
#include "pose/point_pose.h"

namespace marq::track {
namespace {

/// Tokens of a text file with the line each starts on; `#` starts a comment.
struct Tokens {
    std::filesystem::path file;
    std::vector<std::pair<std::string, int>> items;
    std::size_t next = 0;

    const std::pair<std::string, int>& take(const char* what) {
        if (next >= items.size())
            throw Error::atLine(file, items.empty() ? 1 : items.back().second,
                                std::string("unexpected end of file, expected ") + what);
        return items[next++];
    }
    double number(const char* what) {
        const auto& [text, line] = take(what);
        std::size_t used = 0;
        double value = 0;
        try {
            value = std::stod(text, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != text.size() || !std::isfinite(value))
            throw Error::atLine(file, line,
                                "expected " + std::string(what) + ", got '" + text + "'");
        return value;
    }
};

Tokens tokenize(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw Error::inFile(file, "cannot open");
    Tokens tokens{file, {}, 0};
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        std::istringstream words(line);
        for (std::string word; words >> word;) tokens.items.emplace_back(word, number);
    }
    return tokens;
}

using detail::orthonormalized;

/// A pattern file named on `line` of a board file, relative to it, checked
/// to load so a broken one is reported where the board names it.
std::string patternPath(const std::filesystem::path& boardFile, const std::string& name, int line) {
    const std::filesystem::path given(name);
    const std::filesystem::path path =
        given.is_absolute() ? given : boardFile.parent_path() / given;
    try {
        loadTemplatePattern(path.string());
    } catch (const Error& e) {
        throw Error::atLine(
            boardFile, line,
            "expected a marker id or a pattern file, got '" + name + "': " + e.what());
    }
    return path.string();
}

/// The key a pattern file is known by: the same file reached by another
/// relative path is the same pattern.
std::filesystem::path patternKey(const std::string& file) {
    std::error_code failed;
    std::filesystem::path key = std::filesystem::weakly_canonical(file, failed);
    if (failed) key = std::filesystem::path(file).lexically_normal();
    return key;
}

/// The double reference: the square's Gauss-Newton (point_pose.h) over every
/// used corner, in metres. Returns the squared error or -1.
double refineDouble(const CameraModel& k, std::span<const Vec3> model, std::span<const Vec2> pixels,
                    Pose& pose) {
    return detail::refinePointPose({k.fx, k.fy, k.cx, k.cy}, model, pixels, {1e-6, 1e-9}, pose);
}

/// The fixed-point path: lengths in units of `unitM` so the model stays
/// within +-1 and t within a few hundred units, Q30; pixels Q16.
double refineFixed(const CameraModel& k, std::span<const Vec3> model, std::span<const Vec2> pixels,
                   double unitM, Pose& pose) {
    constexpr std::size_t kMaxPoints = 4 * 256;
    std::int64_t modelQ30[kMaxPoints][3];
    std::int64_t pixelQ16[kMaxPoints][2];
    const std::size_t n = std::min(model.size(), kMaxPoints);
    for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c)
            modelQ30[i][c] = std::llround(std::ldexp(model[i][c] / unitM, 30));
        pixelQ16[i][0] = std::llround(std::ldexp(pixels[i].x(), 16));
        pixelQ16[i][1] = std::llround(std::ldexp(pixels[i].y(), 16));
    }
    fixed::PoseQ30 initial;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) initial.R[i][j] = std::llround(std::ldexp(pose.R(i, j), 30));
        initial.t[i] = std::llround(std::ldexp(pose.t(i) / unitM, 30));
    }
    const fixed::IntrinsicsQ16 intrinsics{std::llround(k.fx * 65536), std::llround(k.fy * 65536),
                                          std::llround(k.cx * 65536), std::llround(k.cy * 65536)};
    const fixed::PointPoseQ result =
        fixed::refinePointPoseQ(modelQ30, pixelQ16, static_cast<int>(n), intrinsics, initial);
    if (!result.valid) return -1;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            pose.R(i, j) = std::ldexp(static_cast<double>(result.pose.R[i][j]), -30);
        pose.t(i) = std::ldexp(static_cast<double>(result.pose.t[i]), -30) * unitM;
    }
    const double rms = std::ldexp(static_cast<double>(result.rmsErrorQ16), -16);
    return rms * rms * static_cast<double>(n);
}

double quadArea(const Quad& q) {
    double twice = 0;
    for (int i = 0; i < 4; ++i)
        twice += q[i].x() * q[(i + 1) % 4].y() - q[(i + 1) % 4].x() * q[i].y();
    return std::abs(twice) / 2;
}

}  // namespace

Board loadArtkMultiMarkerConfig(const std::filesystem::path& file, double metresPerUnit) {
    if (!(metresPerUnit > 0)) throw Error::inFile(file, "board unit must be positive");
    Tokens tokens = tokenize(file);
    Board board;
    board.name = file.stem().string();
    const auto& [countText, countLine] = tokens.take("the marker count");
    int count = 0;
    try {
        std::size_t used = 0;
        count = std::stoi(countText, &used);
        if (used != countText.size()) count = 0;
    } catch (const std::exception&) {
        count = 0;
    }
    if (count < 1 || count > 1024)
        throw Error::atLine(file, countLine,
                            "expected the marker count (1..1024), got '" + countText + "'");
    board.markers.reserve(static_cast<std::size_t>(count));
    for (int m = 0; m < count; ++m) {
        const auto& [idText, idLine] = tokens.take("a marker id or pattern file");
        BoardMarker marker;
        bool isNumber = false;
        try {
            std::size_t used = 0;
            marker.id = std::stoi(idText, &used);
            isNumber = used == idText.size();
        } catch (const std::exception&) {
            isNumber = false;
        }
        if (isNumber && marker.id < 0) {
            throw Error::atLine(
                file, idLine,
                "expected a marker id (0 or more) or a pattern file, got '" + idText + "'");
        }
        if (!isNumber) {
            // ARToolKit names a template marker by its pattern file.
            marker.id = -1;
            marker.family = MarkerFamily::Template;
            marker.patternFile = patternPath(file, idText, idLine);
        }
        for (const BoardMarker& other : board.markers) {
            if (isNumber && other.patternFile.empty() && other.id == marker.id)
                throw Error::atLine(file, idLine, "marker id " + idText + " appears twice");
            if (!isNumber && !other.patternFile.empty() &&
                patternKey(other.patternFile) == patternKey(marker.patternFile))
                throw Error::atLine(file, idLine, "pattern " + idText + " appears twice");
        }
        const double width = tokens.number("the marker width");
        if (!(width > 0)) throw Error::atLine(file, idLine, "marker width must be positive");
        const double centreX = tokens.number("the centre x");
        const double centreY = tokens.number("the centre y");
        Eigen::Matrix<double, 3, 4> T;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 4; ++c) T(r, c) = tokens.number("a transform entry (3 rows of 4)");
        }
        const double h = width / 2;
        // marq's corner order in the marker's own frame (x right, y up).
        const double corner[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
        for (int c = 0; c < 4; ++c) {
            const Eigen::Vector4d local(centreX + corner[c][0], centreY + corner[c][1], 0, 1);
            marker.corners[c] = T * local * metresPerUnit;
        }
        board.markers.push_back(marker);
    }
    if (tokens.next != tokens.items.size()) {
        throw Error::atLine(file, tokens.items[tokens.next].second,
                            "unexpected '" + tokens.items[tokens.next].first + "' after " +
                                std::to_string(count) + " markers");
    }
    return board;
}

void assignPatternIds(std::vector<Board>& boards, std::vector<std::string>& templateFiles) {
    std::vector<std::filesystem::path> known;
    known.reserve(templateFiles.size());
    for (const std::string& file : templateFiles) known.push_back(patternKey(file));
    for (Board& board : boards) {
        for (BoardMarker& m : board.markers) {
            if (m.patternFile.empty()) continue;
            const std::filesystem::path key = patternKey(m.patternFile);
            auto found = std::find(known.begin(), known.end(), key);
            if (found == known.end()) {
                templateFiles.push_back(m.patternFile);
                known.push_back(key);
                found = known.end() - 1;
            }
            m.id = static_cast<int>(found - known.begin());
            m.family = MarkerFamily::Template;
        }
    }
    // Checked once every board added its patterns: a later board may supply
    // the pattern an earlier one names by id.
    for (const Board& board : boards) {
        for (std::size_t i = 0; i < board.markers.size(); ++i) {
            const BoardMarker& m = board.markers[i];
            if (m.family != MarkerFamily::Template) continue;
            if (m.id < 0 || static_cast<std::size_t>(m.id) >= templateFiles.size()) {
                throw Error("board '" + board.name + "': template marker " + std::to_string(m.id) +
                            " has no pattern (the tracker has " +
                            std::to_string(templateFiles.size()) +
                            " template files, tracker.templates)");
            }
            for (std::size_t j = 0; j < i; ++j) {
                if (board.markers[j].family == MarkerFamily::Template &&
                    board.markers[j].id == m.id) {
                    throw Error("board '" + board.name + "': template marker " +
                                std::to_string(m.id) + " (" +
                                templateFiles[static_cast<std::size_t>(m.id)] + ") appears twice");
                }
            }
        }
    }
}

BoardEstimator::BoardEstimator(Board board) : board_(std::move(board)) {
    if (board_.markers.empty()) throw Error("board '" + board_.name + "' has no markers");
    if (board_.markers.size() > 256)
        throw Error("board '" + board_.name + "' has more than 256 markers");
    double largest = 0;
    for (const BoardMarker& m : board_.markers) {
        if (m.id < 0) {
            throw Error("board '" + board_.name + "': marker " + m.patternFile +
                        " has no id (assignPatternIds gives pattern markers theirs)");
        }
        const auto& c = m.corners;
        const Vec3 x = (c[1] - c[0]) + (c[2] - c[3]);
        const Vec3 y = (c[3] - c[0]) + (c[2] - c[1]);
        Mat3 R;
        R.col(0) = x;
        R.col(1) = y;
        R.col(2) = x.cross(y);
        const Vec3 centre = (c[0] + c[1] + c[2] + c[3]) / 4;
        frames_.push_back({Pose{orthonormalized(R), centre}, (c[1] - c[0]).norm()});
        for (const Vec3& p : c) largest = std::max(largest, p.cwiseAbs().maxCoeff());
    }
    unitM_ = largest > 0 ? largest : 1;
    model_.reserve(board_.markers.size() * 4);
    pixels_.reserve(board_.markers.size() * 4);
}

BoardPose BoardEstimator::estimate(std::span<const Detection> detections, const CameraModel& camera,
                                   PoseArithmetic arithmetic) {
    BoardPose out;
    model_.clear();
    pixels_.clear();
    int largestMarker = -1;
    const Detection* largestDetection = nullptr;
    double largestArea = 0;
    for (const Detection& d : detections) {
        if (board_.family && d.family != *board_.family) continue;
        for (std::size_t m = 0; m < board_.markers.size(); ++m) {
            if (board_.markers[m].id != d.id) continue;
            if (board_.markers[m].family && d.family != *board_.markers[m].family) continue;
            // A template's id is its pattern's index, no code: only a marker
            // of the template family is one.
            if (!board_.markers[m].family && d.family == MarkerFamily::Template) continue;
            ++out.markersUsed;
            for (int c = 0; c < 4; ++c) {
                model_.push_back(board_.markers[m].corners[c]);
                if (undistortion_ != nullptr) {
                    pixels_.push_back(undistortion_->ideal(d.corners[c]));
                } else {
                    const Vec2 n = camera.pixelToNormalized(d.corners[c]);
                    pixels_.emplace_back(camera.fx * n.x() + camera.cx,
                                         camera.fy * n.y() + camera.cy);
                }
            }
            if (const double area = quadArea(d.corners); area > largestArea) {
                largestArea = area;
                largestMarker = static_cast<int>(m);
                largestDetection = &d;
            }
            break;
        }
    }
    if (largestDetection == nullptr) {
        out.markersUsed = 0;
        return out;
    }
    // Seeds: both solutions of the planar ambiguity of the largest marker.
    const MarkerFrame& frame = frames_[static_cast<std::size_t>(largestMarker)];
    PoseEstimate alternative;
    const PoseEstimate single = estimateSquarePose(largestDetection->corners, frame.edgeM, camera,
                                                   arithmetic, &alternative);
    const Pose boardToMarker = frame.markerToBoard.inverse();
    double bestCost = -1;
    for (const PoseEstimate* seed : std::array<const PoseEstimate*, 2>{&single, &alternative}) {
        if (!seed->valid) continue;
        Pose pose = seed->markerToCamera * boardToMarker;
        const double cost = arithmetic == PoseArithmetic::FixedPoint
                                ? refineFixed(camera, model_, pixels_, unitM_, pose)
                                : refineDouble(camera, model_, pixels_, pose);
        if (cost >= 0 && pose.t.z() > 0 && (bestCost < 0 || cost < bestCost)) {
            bestCost = cost;
            out.boardToCamera = pose;
        }
    }
    if (bestCost < 0) return out;
    out.valid = true;
    out.reprojectionErrorPx = std::sqrt(bestCost / static_cast<double>(model_.size()));
    return out;
}

}  // namespace marq::track
