// Classic ARToolKit template markers through the marq tracker: pictures drawn
// here from a known homography, .patt files written here, and the corners,
// ids, rejections, parse errors and allocations that follow from them.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/track/tracker.h"
#include "support/alloc_counter.h"

namespace {

using marq::Vec2;
using marq::track::MarkerFamily;

constexpr int kSide = 16;
constexpr int kDark = 30, kLight = 220, kInk = 25, kPaper = 235;

/// Grey levels of a pattern, rows from the top.
using Pattern = std::array<std::array<std::uint8_t, kSide>, kSide>;

Pattern blankPattern() {
    Pattern p;
    for (auto& row : p) row.fill(kLight);
    return p;
}

void fillCells(Pattern& p, int row0, int row1, int col0, int col1, int level) {
    for (int y = row0; y < row1; ++y)
        for (int x = col0; x < col1; ++x) p[y][x] = static_cast<std::uint8_t>(level);
}

/// A bold letter F with a dot bottom right: no rotation or mirror of it
/// resembles another.
Pattern patternF() {
    Pattern p = blankPattern();
    fillCells(p, 2, 14, 2, 6, kDark);     // stem
    fillCells(p, 2, 6, 6, 14, kDark);     // top bar
    fillCells(p, 8, 11, 6, 11, kDark);    // middle bar
    fillCells(p, 11, 14, 11, 14, kDark);  // dot
    return p;
}

/// A dark triangle below the diagonal from top-left to bottom-right, with a
/// light notch in it.
Pattern patternTriangle() {
    Pattern p = blankPattern();
    for (int y = 0; y < kSide; ++y)
        for (int x = 0; x <= y; ++x) p[y][x] = kDark;
    fillCells(p, 9, 13, 2, 5, kLight);
    return p;
}

/// Two dark bars crossing off-centre: a structure neither of the others has.
Pattern patternCross() {
    Pattern p = blankPattern();
    fillCells(p, 0, kSide, 9, 13, kDark);
    fillCells(p, 3, 7, 0, kSide, kDark);
    return p;
}

/// The pattern turned a quarter turn counter-clockwise: its top-left cell
/// goes to the bottom-left.
Pattern turnedCounterClockwise(const Pattern& p) {
    Pattern t;
    for (int y = 0; y < kSide; ++y)
        for (int x = 0; x < kSide; ++x) t[y][x] = p[x][kSide - 1 - y];
    return t;
}

/// .patt text as ARToolKit's mk_patt writes it: rotation k (k quarter turns
/// counter-clockwise) as three colour planes of 16 rows, a blank line after
/// each rotation. The planes differ but their mean is the pattern.
std::string pattText(const Pattern& pattern) {
    std::ostringstream text;
    Pattern turned = pattern;
    for (int k = 0; k < 4; ++k) {
        for (int plane = 0; plane < 3; ++plane) {
            for (int y = 0; y < kSide; ++y) {
                for (int x = 0; x < kSide; ++x)
                    text << (x ? " " : "") << turned[y][x] + (plane - 1) * 6;
                text << '\n';
            }
        }
        text << '\n';
        turned = turnedCounterClockwise(turned);
    }
    return text.str();
}

/// Test processes run in parallel (one per test under ctest, and other build
/// directories' too), so each writes its own files.
std::string tempPath(const std::string& name) {
    return ::testing::TempDir() + "marq_template_" + std::to_string(::getpid()) + "_" + name;
}

/// Removes the files this process wrote when it exits.
struct WrittenFiles {
    std::vector<std::string> paths;
    ~WrittenFiles() {
        for (const std::string& path : paths) std::filesystem::remove(path);
    }
};

std::string writeFile(const std::string& name, const std::string& text) {
    static WrittenFiles written;
    const std::string path = tempPath(name);
    written.paths.push_back(path);
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

struct Picture {
    int width = 640, height = 480;
    std::vector<std::uint8_t> luma = std::vector<std::uint8_t>(640 * 480, kPaper);
    marq::track::LumaView view() const { return {luma.data(), width, height, width, 1}; }
};

/// The image corners of the marker's black square: where its top-left,
/// top-right, bottom-right and bottom-left land (pixel centres at integers).
using Placement = std::array<Vec2, 4>;

/// Homography from the marker's unit square (s right, t down from its
/// top-left corner) to the image.
Eigen::Matrix3d squareToImage(const Placement& at) {
    const double s[4] = {0, 1, 1, 0}, t[4] = {0, 0, 1, 1};
    Eigen::Matrix<double, 8, 8> A;
    Eigen::Matrix<double, 8, 1> b;
    for (int i = 0; i < 4; ++i) {
        const double x = at[i].x(), y = at[i].y();
        A.row(2 * i) << s[i], t[i], 1, 0, 0, 0, -x * s[i], -x * t[i];
        A.row(2 * i + 1) << 0, 0, 0, s[i], t[i], 1, -y * s[i], -y * t[i];
        b(2 * i) = x;
        b(2 * i + 1) = y;
    }
    const Eigen::Matrix<double, 8, 1> h = A.fullPivLu().solve(b);
    Eigen::Matrix3d H;
    H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1;
    return H;
}

/// Draws a template marker (black border a quarter of its side wide, the
/// pattern in the inner half) on the picture: each pixel is the mean of 4x4
/// samples of the ideal marker over its area.
void drawMarker(Picture& picture, const Pattern& pattern, const Placement& at) {
    const Eigen::Matrix3d toSquare = squareToImage(at).inverse();
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const Vec2& c : at) {
        x0 = std::min(x0, c.x());
        y0 = std::min(y0, c.y());
        x1 = std::max(x1, c.x());
        y1 = std::max(y1, c.y());
    }
    for (int y = static_cast<int>(y0) - 2; y <= static_cast<int>(y1) + 2; ++y) {
        for (int x = static_cast<int>(x0) - 2; x <= static_cast<int>(x1) + 2; ++x) {
            int sum = 0;
            for (int j = 0; j < 4; ++j) {
                for (int i = 0; i < 4; ++i) {
                    const Eigen::Vector3d q =
                        toSquare * Eigen::Vector3d(x - 0.375 + 0.25 * i, y - 0.375 + 0.25 * j, 1);
                    const double s = q.x() / q.z(), t = q.y() / q.z();
                    int level = kPaper;
                    if (s >= 0 && s < 1 && t >= 0 && t < 1) {
                        level = kInk;
                        if (s >= 0.25 && s < 0.75 && t >= 0.25 && t < 0.75)
                            level = pattern[static_cast<int>((t - 0.25) * 2 * kSide)]
                                           [static_cast<int>((s - 0.25) * 2 * kSide)];
                    }
                    sum += level;
                }
            }
            picture.luma[static_cast<std::size_t>(y) * picture.width + x] =
                static_cast<std::uint8_t>((sum + 8) / 16);
        }
    }
}

/// The placement turned `quarterTurns` quarter turns clockwise (as seen on
/// screen, y down) about `centre`.
Placement turnedClockwise(Placement at, int quarterTurns, const Vec2& centre) {
    for (Vec2& c : at) {
        for (int k = 0; k < quarterTurns; ++k) {
            const Vec2 d = c - centre;
            c = centre + Vec2{-d.y(), d.x()};
        }
    }
    return at;
}

/// marq's corner order (geometry.h) for a placement: the marker's
/// bottom-left, bottom-right, top-right, top-left.
marq::Quad marqCorners(const Placement& at) { return {at[3], at[2], at[1], at[0]}; }

Placement square(const Vec2& centre, double side) {
    const double h = side / 2;
    return {centre + Vec2{-h, -h}, centre + Vec2{h, -h}, centre + Vec2{h, h}, centre + Vec2{-h, h}};
}

const Vec2 kCentre{319.5, 239.5};

/// A moderate tilt: the top edge is further away (shorter) and the marker
/// leans to the right.
Placement tilted() {
    return {Vec2{262.3, 171.6}, Vec2{384.9, 166.2}, Vec2{414.1, 318.7}, Vec2{228.4, 327.5}};
}

struct PatternFiles {
    std::string f = writeFile("f.patt", pattText(patternF()));
    std::string triangle = writeFile("triangle.patt", pattText(patternTriangle()));
};

const PatternFiles& files() {
    static const PatternFiles written;
    return written;
}

marq::track::TrackerConfig templateConfig(std::vector<std::string> patterns) {
    marq::track::TrackerConfig config;
    config.backend = "marq";
    config.families = {MarkerFamily::Template};
    config.templateFiles = std::move(patterns);
    return config;
}

void expectCorners(const marq::track::Detection& found, const Placement& at, double tolerancePx,
                   const std::string& what) {
    const marq::Quad expected = marqCorners(at);
    for (int c = 0; c < 4; ++c) {
        EXPECT_NEAR(found.corners[c].x(), expected[c].x(), tolerancePx) << what << " corner " << c;
        EXPECT_NEAR(found.corners[c].y(), expected[c].y(), tolerancePx) << what << " corner " << c;
    }
}

void expectFoundInEveryRotation(const Placement& upright, double tolerancePx) {
    auto tracker = marq::track::createTracker(templateConfig({files().f}));
    for (int turns = 0; turns < 4; ++turns) {
        const Placement at = turnedClockwise(upright, turns, kCentre);
        Picture picture;
        drawMarker(picture, patternF(), at);
        const auto found = tracker->detect(picture.view());
        const std::string what = "turned " + std::to_string(turns);
        ASSERT_EQ(found.size(), 1u) << what;
        EXPECT_EQ(found[0].family, MarkerFamily::Template) << what;
        EXPECT_EQ(found[0].id, 0) << what;
        EXPECT_GT(found[0].decisionMargin, 0.9) << what;
        EXPECT_LE(found[0].decisionMargin, 1.0) << what;
        expectCorners(found[0], at, tolerancePx, what);
    }
}

TEST(TemplateMarkers, FindsAnUprightMarkerInAllFourRotationsWithItsCorners) {
    expectFoundInEveryRotation(square(kCentre, 160), 0.1);
}

TEST(TemplateMarkers, FindsAPerspectiveTiltedMarkerInAllFourRotations) {
    expectFoundInEveryRotation(tilted(), 0.25);
}

TEST(TemplateMarkers, MatchesEachMarkerToItsOwnPattern) {
    const Placement left = square({169.5, 239.5}, 150), right = square({469.5, 239.5}, 150);
    Picture picture;
    drawMarker(picture, patternF(), left);
    drawMarker(picture, patternTriangle(), right);
    auto tracker = marq::track::createTracker(templateConfig({files().f, files().triangle}));
    auto found = tracker->detect(picture.view());
    ASSERT_EQ(found.size(), 2u);
    EXPECT_EQ(found[0].id, 0);
    expectCorners(found[0], left, 0.1, "F");
    EXPECT_EQ(found[1].id, 1);
    expectCorners(found[1], right, 0.1, "triangle");

    // The id is the pattern's place in the list.
    auto swapped = marq::track::createTracker(templateConfig({files().triangle, files().f}));
    found = swapped->detect(picture.view());
    ASSERT_EQ(found.size(), 2u);
    EXPECT_EQ(found[0].id, 0);
    expectCorners(found[0], right, 0.1, "triangle");
    EXPECT_EQ(found[1].id, 1);
    expectCorners(found[1], left, 0.1, "F");
}

TEST(TemplateMarkers, RejectsAPatternThatIsNotLoaded) {
    auto tracker = marq::track::createTracker(templateConfig({files().f, files().triangle}));
    for (int turns = 0; turns < 4; ++turns) {
        Picture picture;
        drawMarker(picture, patternCross(), turnedClockwise(square(kCentre, 160), turns, kCentre));
        EXPECT_TRUE(tracker->detect(picture.view()).empty()) << "turned " << turns;
    }
    // Its border is read; it is the correlation that rejects it: its best
    // match is positive but far below the default minimum (0.75).
    auto config = templateConfig({files().f, files().triangle});
    config.templateMinConfidence = 0.01;
    auto lenient = marq::track::createTracker(config);
    {
        Picture picture;
        drawMarker(picture, patternCross(), square(kCentre, 160));
        const auto found = lenient->detect(picture.view());
        ASSERT_EQ(found.size(), 1u);
        EXPECT_GT(found[0].decisionMargin, 0.0);
        EXPECT_LT(found[0].decisionMargin, 0.5);
    }
    // Beside a loaded one, only the loaded one is found.
    Picture picture;
    drawMarker(picture, patternCross(), square({169.5, 239.5}, 150));
    drawMarker(picture, patternTriangle(), square({469.5, 239.5}, 150));
    const auto found = tracker->detect(picture.view());
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].id, 1);
}

/// The text of a valid .patt file as lines, to break one of them.
std::vector<std::string> pattLines() {
    std::vector<std::string> lines;
    std::istringstream text(pattText(patternF()));
    for (std::string line; std::getline(text, line);) lines.push_back(line);
    return lines;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string text;
    for (const std::string& line : lines) text += line + '\n';
    return text;
}

/// Loading `text` fails with a marq::Error at FILE:LINE saying `expected`.
void expectLoadFails(const std::string& name, const std::string& text, int line,
                     const std::string& expected) {
    const std::string path = writeFile(name, text);
    try {
        marq::track::createTracker(templateConfig({path}));
        ADD_FAILURE() << name << " was accepted";
    } catch (const marq::Error& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.rfind(path + ":" + std::to_string(line) + ": ", 0), 0u)
            << name << ": " << message;
        EXPECT_NE(message.find(expected), std::string::npos) << name << ": " << message;
    }
}

TEST(TemplateMarkers, ReportsTheFileAndLineOfABrokenPattFile) {
    const std::vector<std::string> valid = pattLines();
    // 4 rotations of 48 rows, each followed by a blank line.
    ASSERT_EQ(valid.size(), 4u * 49u);
    ASSERT_NO_THROW(
        marq::track::createTracker(templateConfig({writeFile("valid.patt", joined(valid))})));

    std::vector<std::string> lines = valid;
    lines.resize(100);  // two rotations with their blank lines, two rows of the third
    expectLoadFails("truncated.patt", joined(lines), 100, "the file ends after 98");

    lines = valid;
    lines[56] = "30 30 x 30 30 30 30 30 30 30 30 30 30 30 30 30";
    expectLoadFails("not_a_number.patt", joined(lines), 57, "got 'x'");

    lines = valid;
    lines[3] = "30 30 30 256 30 30 30 30 30 30 30 30 30 30 30 30";
    expectLoadFails("out_of_range.patt", joined(lines), 4, "got '256'");

    lines = valid;
    lines[10] = "30 30 30 -1 30 30 30 30 30 30 30 30 30 30 30 30";
    expectLoadFails("negative.patt", joined(lines), 11, "got '-1'");

    lines = valid;
    lines[150] += " 30";
    expectLoadFails("too_many_values.patt", joined(lines), 151, "got 17");

    lines = valid;
    lines[20] = lines[20].substr(0, lines[20].rfind(' '));
    expectLoadFails("too_few_values.patt", joined(lines), 21, "got 15");

    lines = valid;
    lines.push_back(valid[0]);
    expectLoadFails("extra_row.patt", joined(lines), 197, "unexpected data");

    // The last line without its newline is still that line: three rotations
    // with their blank lines and 47 rows of the fourth.
    lines = valid;
    lines.resize(194);
    const std::string text = joined(lines);
    expectLoadFails("truncated_no_newline.patt", text.substr(0, text.size() - 1), 194,
                    "the file ends after 191");

    expectLoadFails("empty.patt", "", 1, "the file ends after 0");

    EXPECT_THROW(marq::track::createTracker(templateConfig({tempPath("missing.patt")})),
                 marq::Error);
}

TEST(TemplateMarkers, AllocatesNothingPerFrameAfterTheFirst) {
    auto tracker = marq::track::createTracker(templateConfig({files().f, files().triangle}));
    std::vector<Picture> frames;
    for (int turns = 0; turns < 4; ++turns) {
        Picture picture;
        drawMarker(picture, patternF(), turnedClockwise(tilted(), turns, kCentre));
        frames.push_back(picture);
        drawMarker(picture, patternCross(), square({100.5, 100.5}, 120));
        frames.push_back(picture);
    }
    tracker->detect(frames[0].view());
    std::size_t found = 0;
    marq::test::startCountingAllocations();
    for (std::size_t i = 1; i < frames.size(); ++i)
        found += tracker->detect(frames[i].view()).size();
    const long allocations = marq::test::stopCountingAllocations();
    EXPECT_EQ(found, frames.size() - 1);
    EXPECT_EQ(allocations, 0);
}

}  // namespace
