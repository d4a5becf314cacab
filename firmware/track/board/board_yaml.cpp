// Board files in YAML (board.h): markers by centre and size in the board
// plane, or by their four corners anywhere in space, in millimetres; id
// markers by family and id, template markers by id or by pattern file.

#include <array>
#include <cmath>
#include <string>

#include "marq/base/yaml_reader.h"
#include "marq/track/board.h"
#include "marq/track/template_pattern.h"

namespace marq::track {
namespace {

constexpr double kMetresPerMm = 0.001;

/// A list of `count` finite numbers.
template <std::size_t count>
std::array<double, count> numbers(const YamlReader& r, const YAML::Node& node,
                                  const std::string& key) {
    const std::string expected = "a list of " + std::to_string(count) + " numbers";
    if (!node.IsSequence() || node.size() != count)
        r.fail(node, "'" + key + "' must be " + expected);
    std::array<double, count> out{};
    for (std::size_t i = 0; i < count; ++i) {
        out[i] = r.scalar<double>(node[i], key, expected);
        if (!std::isfinite(out[i])) r.fail(node[i], "'" + key + "' must be " + expected);
    }
    return out;
}

MarkerFamily family(const YamlReader& r, const YAML::Node& node, const std::string& key) {
    const std::string name = r.scalar<std::string>(node, key, "a marker family name");
    try {
        return parseFamily(name);
    } catch (const Error& e) {
        r.fail(node, e.what());
    }
}

BoardMarker marker(const YamlReader& r, const YAML::Node& node, const std::string& where,
                   const std::optional<MarkerFamily>& boardFamily) {
    r.onlyKeys(node, where, {"id", "pattern", "family", "size_mm", "center", "corners"});
    BoardMarker m;
    if (const YAML::Node pattern = node["pattern"]) {
        // A template marker by its .patt file; the tracker gives it its id.
        if (node["id"]) r.fail(node["id"], where + " has both 'id' and 'pattern'; give one");
        if (node["family"] &&
            family(r, node["family"], where + ".family") != MarkerFamily::Template)
            r.fail(node["family"], where + " has a 'pattern', so its family is 'template'");
        const std::filesystem::path path = r.path(pattern, where + ".pattern");
        try {
            loadTemplatePattern(path.string());
        } catch (const Error& e) {
            r.fail(pattern, "'" + where + ".pattern': " + e.what());
        }
        m.patternFile = path.string();
        m.family = MarkerFamily::Template;
    } else {
        m.id =
            static_cast<int>(r.integer(r.required(node, "id", where), where + ".id", 0, 1 << 20));
        if (node["family"]) {
            m.family = family(r, node["family"], where + ".family");
        } else if (boardFamily) {
            m.family = boardFamily;
        } else {
            r.fail(node, where + " needs 'family' (or the board a default 'family')");
        }
    }
    const YAML::Node center = node["center"];
    const YAML::Node corners = node["corners"];
    if (center && corners) r.fail(corners, where + " has both 'center' and 'corners'; give one");
    if (center) {
        const YAML::Node sizeNode = r.required(node, "size_mm", where);
        const double size = r.scalar<double>(sizeNode, where + ".size_mm", "a number");
        if (!(size > 0) || !std::isfinite(size))
            r.fail(sizeNode, "'" + where + ".size_mm' must be positive");
        Vec3 c;
        if (center.IsSequence() && center.size() == 2) {
            const auto xy = numbers<2>(r, center, where + ".center");
            c = {xy[0], xy[1], 0};
        } else {
            const auto xyz = numbers<3>(r, center, where + ".center");
            c = {xyz[0], xyz[1], xyz[2]};
        }
        // In the board plane, facing +z, edges along the board's axes.
        const double h = size / 2;
        const double offset[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
        for (int i = 0; i < 4; ++i)
            m.corners[i] = (c + Vec3(offset[i][0], offset[i][1], 0)) * kMetresPerMm;
    } else if (corners) {
        const std::string key = where + ".corners";
        if (!corners.IsSequence() || corners.size() != 4)
            r.fail(corners, "'" + key + "' must be a list of 4 corners [x, y, z]");
        for (std::size_t i = 0; i < 4; ++i) {
            const auto xyz = numbers<3>(r, corners[i], key + "[" + std::to_string(i) + "]");
            m.corners[i] = Vec3(xyz[0], xyz[1], xyz[2]) * kMetresPerMm;
        }
        const Vec3 x = m.corners[1] - m.corners[0];
        const Vec3 y = m.corners[3] - m.corners[0];
        if (x.cross(y).norm() < 1e-12)
            r.fail(corners, "'" + key + "' spans no area (the corners are in a line)");
        if (node["size_mm"]) {
            const double size = r.scalar<double>(node["size_mm"], where + ".size_mm", "a number");
            const double edge = x.norm() / kMetresPerMm;
            if (!(std::abs(size - edge) <= 0.01 * size))
                r.fail(node["size_mm"], "'" + where + ".size_mm' is " + std::to_string(size) +
                                            " but the corners' bottom edge is " +
                                            std::to_string(edge) + " mm");
        }
    } else {
        r.fail(node, where + " needs 'center' (with 'size_mm') or 'corners'");
    }
    return m;
}

}  // namespace

Board loadYamlBoard(const std::filesystem::path& file) {
    const YamlReader r(file);
    const YAML::Node root = r.load();
    if (!root || root.IsNull())
        throw Error::atLine(file, 1, "empty board file, expected 'markers'");
    r.onlyKeys(root, "the board", {"name", "family", "markers"});
    Board board;
    board.name = root["name"] ? r.scalar<std::string>(root["name"], "name", "a string")
                              : file.stem().string();
    std::optional<MarkerFamily> boardFamily;
    if (root["family"]) boardFamily = family(r, root["family"], "family");
    const YAML::Node markers = r.required(root, "markers", "the board");
    if (!markers.IsSequence() || markers.size() == 0)
        r.fail(markers, "'markers' must be a non-empty list");
    if (markers.size() > 256) r.fail(markers, "a board holds at most 256 markers");
    std::vector<YAML::Node> idNodes;
    for (std::size_t i = 0; i < markers.size(); ++i) {
        const YAML::Node node = markers[i];
        BoardMarker m = marker(r, node, "markers[" + std::to_string(i) + "]", boardFamily);
        for (std::size_t j = 0; j < board.markers.size(); ++j) {
            const BoardMarker& other = board.markers[j];
            const std::string firstLine = std::to_string(idNodes[j].Mark().line + 1);
            if (!m.patternFile.empty() && other.patternFile == m.patternFile) {
                r.fail(node["pattern"], "pattern " + node["pattern"].as<std::string>() +
                                            " appears twice (first on line " + firstLine + ")");
            }
            if (m.patternFile.empty() && other.patternFile.empty() && other.id == m.id &&
                other.family == m.family) {
                r.fail(node["id"], "marker " + std::string(familyName(*m.family)) + " " +
                                       std::to_string(m.id) + " appears twice (first on line " +
                                       firstLine + ")");
            }
        }
        idNodes.push_back(m.patternFile.empty() ? node["id"] : node["pattern"]);
        board.markers.push_back(m);
    }
    // One family for the whole board lets the estimator skip the others quickly.
    board.family = board.markers.front().family;
    for (const BoardMarker& m : board.markers) {
        if (m.family != board.family) board.family.reset();
    }
    return board;
}

Board loadMarkerBoard(const std::filesystem::path& file, double artkMetresPerUnit) {
    const std::string extension = file.extension().string();
    if (extension == ".yaml" || extension == ".yml") return loadYamlBoard(file);
    return loadArtkMultiMarkerConfig(file, artkMetresPerUnit);
}

}  // namespace marq::track
