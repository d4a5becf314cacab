// The `tracker:` section of the pipeline configuration, read from one table.

#include <algorithm>
#include <string>
#include <vector>

#include "marq/base/config_table.h"
#include "marq/track/tracker.h"

namespace marq::track {
namespace {

using config::Field;
using config::Range;
using Keys = config::Keys<TrackerConfig>;

// ARToolKit's board files are in millimetres.
constexpr double kDefaultBoardUnitM = 0.001;
const Range kBoardUnit = Range::positive();

const config::Section<OneEuroConfig>& poseFilterSection() {
    using F = config::Keys<OneEuroConfig>;
    static const config::Section<OneEuroConfig> section(
        "pose_filter",
        "One Euro smoothing of marker and board poses; off unless the section is present.",
        {F::boolean("enabled", &OneEuroConfig::enabled,
                    "true when the section is present; false turns it off again."),
         F::number("min_cutoff", &OneEuroConfig::minCutoffHz, Range::positive(), "Hz",
                   "Cut-off at rest: lower = less jitter."),
         F::number("beta", &OneEuroConfig::beta, Range::atLeast(0), "per m/s",
                   "Cut-off rise with speed: higher = less lag (about 1/(2 pi beta) m on "
                   "steady motion)."),
         F::number("d_cutoff", &OneEuroConfig::derivativeCutoffHz, Range::positive(), "Hz",
                   "Smoothing of the speed estimate.")},
        [](const YamlReader&, const YAML::Node&, OneEuroConfig& f) { f.enabled = true; });
    return section;
}

// board_unit is read where boards are loaded (below it in the table, so it
// has been checked by then); its own row only checks it.
void checkBoardUnit(const Field& f, TrackerConfig&) {
    const double unit = f.reader.scalar<double>(f.node, f.name, "a number (metres per unit)");
    Keys::checkRange(f, unit, kBoardUnit, "metres per unit");
}

void readBoards(const Field& f, TrackerConfig& t) {
    if (!f.node.IsSequence())
        f.fail(f.name + " must be a list of board files (.yaml, or ARToolKit .cfg)");
    const YAML::Node unitNode = f.section["board_unit"];
    const double unit = unitNode ? unitNode.as<double>() : kDefaultBoardUnitM;
    for (const auto& b : f.node)
        t.boards.push_back(loadMarkerBoard(f.reader.path(b, f.name), unit));
}

// Template files bring their family along: listing patterns is enough.
void addTemplateFamily(const YamlReader&, const YAML::Node&, TrackerConfig& t) {
    if (!t.templateFiles.empty() &&
        std::find(t.families.begin(), t.families.end(), MarkerFamily::Template) == t.families.end())
        t.families.push_back(MarkerFamily::Template);
}

std::vector<config::Key<TrackerConfig>> trackerKeys() {
    return {
        Keys::choice("backend", &TrackerConfig::backend,
                     {{"marq", std::string("marq")}, {"apriltag", std::string("apriltag")}},
                     "marq: the project's fixed-point tracker; apriltag: libapriltag "
                     "(docs/tracker.md)."),
        Keys::list(
            "families", &TrackerConfig::families, "family names",
            [](const Field& f) {
                return parseFamily(f.reader.scalar<std::string>(f.node, f.name, "a family name"));
            },
            "Marker families to detect.",
            [](const MarkerFamily& m) { return std::string(familyName(m)); }),
        Keys::number("marker_size", &TrackerConfig::markerSizeM, Range::positive(), "metres",
                     "Edge of the black square; poses need it (and a calibration)."),
        Keys::integer("max_bit_errors", &TrackerConfig::maxBitErrors, Range::between(0, 3), "",
                      "Bit errors corrected when decoding."),
        Keys::number("decimate", &TrackerConfig::decimate, Range::between(1, 8), "",
                     "Quad search on an image decimated by this factor (speed vs. small "
                     "markers)."),
        Keys::integer("threads", &TrackerConfig::threads, Range::between(1, 64), "",
                      "Detection threads."),
        Keys::custom("board_unit", "number", kBoardUnit.text(), "metres per unit",
                     "Unit of ARToolKit board files.", checkBoardUnit,
                     [](const TrackerConfig&) { return config::formatNumber(kDefaultBoardUnitM); }),
        Keys::custom("boards", "list of paths", "", "",
                     "Multi-marker boards: YAML board files (.yaml/.yml, mm) or ARToolKit "
                     "multi-marker files (docs/tracker.md); need a calibration; patterns they "
                     "name join the templates.",
                     readBoards),
        Keys::section("pose_filter", &TrackerConfig::poseFilter, poseFilterSection()),
        Keys::number("frame_rate", &TrackerConfig::frameRateHz, Range::aboveUpTo(0, 10000),
                     "frames per second",
                     "The pose filter's time step for frames without a capture time."),
        Keys::choice("undistortion", &TrackerConfig::undistortionLut,
                     {{"lut", true}, {"iterative", false}},
                     "marq backend: corners undistorted through a cached table (lut) or "
                     "iteratively."),
        Keys::path("undistortion_cache", &TrackerConfig::undistortionCacheDirectory,
                   "The table's directory; none: $CACHE_DIRECTORY (marqd: CacheDirectory=marq), "
                   "$XDG_CACHE_HOME/marq, ~/.cache/marq."),
        Keys::list(
            "templates", &TrackerConfig::templateFiles, "pattern files (.patt)",
            [](const Field& f) { return f.reader.path(f.node, f.name).string(); },
            "marq backend: classic ARToolKit template markers (family \"template\", id = index "
            "here, as `marq synth --templates` numbers them)."),
        Keys::number("template_min_confidence", &TrackerConfig::templateMinConfidence,
                     Range::aboveUpTo(0, 1), "correlation", "Correlation a template must reach."),
        Keys::integer("full_frame_interval", &TrackerConfig::fullFrameInterval,
                      Range::between(1, 1000), "frames",
                      "marq backend: search windows around the last frame's markers, the whole "
                      "frame every N frames (and when one is lost); 1: always the whole frame."),
        Keys::integer("roi_margin", &TrackerConfig::roiMarginPx, Range::between(0, 4096), "pixels",
                      "How far the windows reach beyond a marker (at least; half the marker's "
                      "size if larger)."),
    };
}

}  // namespace

const config::Section<TrackerConfig>& trackerSection() {
    static const config::Section<TrackerConfig> section(
        "tracker", "Marker detection and poses (docs/tracker.md).", trackerKeys(), {},
        addTemplateFamily);
    return section;
}

}  // namespace marq::track
