// The marq backend: every family it reads, all four rotations, threshold
// modes, packed luminance read in place, and no allocation per frame.

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <vector>

#include "artk_samples.h"
#include "marq/capture/y4m_source.h"
#include "marq/synth/bench_scenes.h"
#include "marq/track/tracker.h"
#include "support/alloc_counter.h"
#include "support/ground_truth.h"

namespace {

using marq::testing::generated;
using marq::track::MarkerFamily;

struct Picture {
    int width = 0, height = 0;
    std::vector<std::uint8_t> luma;
    marq::track::LumaView view() const { return {luma.data(), width, height, width, 1}; }
};

/// A marker of `family` drawn axis-aligned with `cell` pixels per cell,
/// turned by `quarterTurns` x 90 degrees clockwise, on grey paper; the
/// black square's corners are returned in marq's order.
Picture drawMarker(apriltag_family_t* family, int id, int cell, int quarterTurns,
                   std::array<marq::Vec2, 4>& corners) {
    image_u8_t* tag = apriltag_to_image(family, id);
    const int total = tag->width;
    const int margin = 3 * cell;
    Picture p;
    p.width = p.height = total * cell + 2 * margin;
    p.luma.assign(static_cast<std::size_t>(p.width) * p.height, 200);
    const int n = total * cell;
    for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
            // Source pixel for a picture turned clockwise quarterTurns times.
            int sx = x, sy = y;
            for (int k = 0; k < quarterTurns; ++k) {
                const int t = sx;
                sx = sy;
                sy = n - 1 - t;
            }
            const std::uint8_t v = tag->buf[(sy / cell) * tag->stride + sx / cell] ? 220 : 30;
            p.luma[static_cast<std::size_t>(y + margin) * p.width + x + margin] = v;
        }
    }
    const int border = (total - family->width_at_border) / 2;
    // Unturned black-square corners (pixel centres at integers), marq order:
    // bottom-left, bottom-right, top-right, top-left.
    const double lo = margin + border * cell - 0.5, hi = margin + (total - border) * cell - 0.5;
    std::array<marq::Vec2, 4> upright = {marq::Vec2{lo, hi}, marq::Vec2{hi, hi}, marq::Vec2{hi, lo},
                                         marq::Vec2{lo, lo}};
    const double c = (p.width - 1) / 2.0;
    for (int i = 0; i < 4; ++i) {
        marq::Vec2 q = upright[i];
        for (int k = 0; k < quarterTurns; ++k) q = {2 * c - q.y(), q.x()};
        corners[i] = q;
    }
    image_u8_destroy(tag);
    return p;
}

void expectFindsEveryRotation(MarkerFamily family, apriltag_family_t* table, int id) {
    marq::track::TrackerConfig config;
    config.backend = "marq";
    config.families = {family};
    auto tracker = marq::track::createTracker(config);
    for (int turns = 0; turns < 4; ++turns) {
        std::array<marq::Vec2, 4> corners;
        const Picture p = drawMarker(table, id, 12, turns, corners);
        const auto found = tracker->detect(p.view());
        ASSERT_EQ(found.size(), 1u) << familyName(family) << " turned " << turns;
        EXPECT_EQ(found[0].id, id);
        EXPECT_EQ(found[0].family, family);
        EXPECT_EQ(found[0].bitErrors, 0);
        for (int c = 0; c < 4; ++c) {
            EXPECT_NEAR(found[0].corners[c].x(), corners[c].x(), 0.25) << "corner " << c;
            EXPECT_NEAR(found[0].corners[c].y(), corners[c].y(), 0.25) << "corner " << c;
        }
    }
}

TEST(MarqTracker, ReadsEveryClassicAprilTagFamilyInAllFourRotations) {
    apriltag_family_t* f36h11 = tag36h11_create();
    apriltag_family_t* f36h10 = tag36h10_create();
    apriltag_family_t* f25h9 = tag25h9_create();
    apriltag_family_t* f16h5 = tag16h5_create();
    expectFindsEveryRotation(MarkerFamily::Tag36h11, f36h11, 586);
    expectFindsEveryRotation(MarkerFamily::Tag36h10, f36h10, 1234);
    expectFindsEveryRotation(MarkerFamily::Tag25h9, f25h9, 17);
    expectFindsEveryRotation(MarkerFamily::Tag16h5, f16h5, 29);
    tag36h11_destroy(f36h11);
    tag36h10_destroy(f36h10);
    tag25h9_destroy(f25h9);
    tag16h5_destroy(f16h5);
}

TEST(MarqTracker, ReadsEveryCopyOfAMarkerThatAppearsTwice) {
    // One id printed twice, as on the faces of a cube: two markers, each
    // found once. Only readings on top of each other are one marker.
    std::array<marq::Vec2, 4> corners;
    apriltag_family_t* table = tag36h11_create();
    const Picture one = drawMarker(table, 7, 8, 0, corners);
    tag36h11_destroy(table);
    Picture two;
    two.width = 2 * one.width;
    two.height = one.height;
    two.luma.resize(static_cast<std::size_t>(two.width) * two.height);
    for (int y = 0; y < one.height; ++y) {
        const auto row = one.luma.begin() + static_cast<std::ptrdiff_t>(y) * one.width;
        auto out = two.luma.begin() + static_cast<std::ptrdiff_t>(y) * two.width;
        std::copy(row, row + one.width, out);
        std::copy(row, row + one.width, out + one.width);
    }
    marq::track::TrackerConfig config;
    config.backend = "marq";
    config.families = {MarkerFamily::Tag36h11};
    auto tracker = marq::track::createTracker(config);
    const auto found = tracker->detect(two.view());
    ASSERT_EQ(found.size(), 2u);
    std::vector<double> xs;
    for (const auto& d : found) {
        EXPECT_EQ(d.id, 7);
        xs.push_back(d.corners[0].x());
    }
    std::sort(xs.begin(), xs.end());
    EXPECT_NEAR(xs[0], corners[0].x(), 0.25);
    EXPECT_NEAR(xs[1], corners[0].x() + one.width, 0.25);
}

TEST(MarqTracker, CorrectsUpToTheConfiguredBitErrors) {
    apriltag_family_t* table = tag36h11_create();
    std::array<marq::Vec2, 4> corners;
    Picture p = drawMarker(table, 100, 10, 0, corners);
    tag36h11_destroy(table);
    // Paint over two data cells (second row, cells 3 and 4 inside the border)
    // with their inverse.
    const int cell = 10, origin = 3 * cell + 2 * cell;
    for (int k : {3, 4}) {
        for (int y = origin + cell; y < origin + 2 * cell; ++y) {
            for (int x = origin + k * cell; x < origin + (k + 1) * cell; ++x) {
                auto& v = p.luma[static_cast<std::size_t>(y) * p.width + x];
                v = v > 128 ? 30 : 220;
            }
        }
    }
    marq::track::TrackerConfig config;
    config.backend = "marq";
    config.maxBitErrors = 2;
    auto tracker = marq::track::createTracker(config);
    const auto found = tracker->detect(p.view());
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].id, 100);
    EXPECT_EQ(found[0].bitErrors, 2);
    config.maxBitErrors = 1;
    auto strict = marq::track::createTracker(config);
    EXPECT_TRUE(strict->detect(p.view()).empty());
}

std::vector<Picture> framesOf(const std::string& name) {
    marq::capture::Y4mSource source(generated(name + ".y4m"));
    marq::capture::FrameRef frame;
    std::vector<Picture> frames;
    while (nextFrame(source, frame)) {
        Picture p;
        p.width = frame->width;
        p.height = frame->height;
        p.luma.resize(static_cast<std::size_t>(p.width) * p.height);
        for (int y = 0; y < p.height; ++y) {
            for (int x = 0; x < p.width; ++x) {
                p.luma[static_cast<std::size_t>(y) * p.width + x] =
                    frame->luma().data[y * frame->luma().stride + x];
            }
        }
        frames.push_back(std::move(p));
    }
    return frames;
}

TEST(MarqTracker, AllocatesNothingPerFrameAfterTheFirst) {
    const auto frames = framesOf("hard");
    ASSERT_GT(frames.size(), 4u);
    const auto truth = marq::testing::loadGroundTruth(generated("hard.json"));
    marq::track::TrackerConfig config;
    config.backend = "marq";
    config.camera = marq::CameraModel{frames[0].width, frames[0].height, truth.fx, truth.fy,
                                      truth.cx,        truth.cy,         {}};
    config.markerSizeM = truth.markerSize;
    auto tracker = marq::track::createTracker(config);
    tracker->detect(frames[0].view());
    std::size_t found = 0;
    marq::test::startCountingAllocations();
    for (std::size_t i = 1; i < frames.size(); ++i)
        found += tracker->detect(frames[i].view()).size();
    const long allocations = marq::test::stopCountingAllocations();
    EXPECT_GT(found, frames.size());
    EXPECT_EQ(allocations, 0);
}

TEST(MarqTracker, ReadsPackedLuminanceInPlace) {
    const auto frames = framesOf("small");
    const Picture& planar = frames.at(0);
    // YUYV: luminance in every second byte, chroma noise in between that
    // would change the result if anything but luminance were read.
    std::vector<std::uint8_t> yuyv(planar.luma.size() * 2);
    std::mt19937 rng(3);
    for (std::size_t i = 0; i < planar.luma.size(); ++i) {
        yuyv[2 * i] = planar.luma[i];
        yuyv[2 * i + 1] = static_cast<std::uint8_t>(rng());
    }
    marq::track::TrackerConfig config;
    config.backend = "marq";
    auto planarTracker = marq::track::createTracker(config);
    auto packedTracker = marq::track::createTracker(config);
    const auto a = planarTracker->detect(planar.view());
    packedTracker->detect({yuyv.data(), planar.width, planar.height, 2 * planar.width, 2});
    marq::test::startCountingAllocations();
    const auto b =
        packedTracker->detect({yuyv.data(), planar.width, planar.height, 2 * planar.width, 2});
    EXPECT_EQ(marq::test::stopCountingAllocations(), 0);
    ASSERT_GE(a.size(), 2u);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].id, b[i].id);
        for (int c = 0; c < 4; ++c) EXPECT_EQ(a[i].corners[c], b[i].corners[c]);
    }
}

TEST(MarqTracker, FixedAndAutomaticThresholdsFindTheMarkersOfAWellLitVideo) {
    const auto frames = framesOf("small");
    for (auto mode : {marq::track::TrackerConfig::Threshold::Fixed,
                      marq::track::TrackerConfig::Threshold::Automatic}) {
        marq::track::TrackerConfig config;
        config.backend = "marq";
        config.threshold = mode;
        config.fixedThreshold = 128;
        auto tracker = marq::track::createTracker(config);
        int framesWithMarkers = 0;
        for (const Picture& p : frames)
            framesWithMarkers += tracker->detect(p.view()).empty() ? 0 : 1;
        EXPECT_GE(framesWithMarkers, static_cast<int>(frames.size()) - 2);
    }
}

/// Largest corner error (px) of each expected marker of a bench picture; a
/// missed marker counts as infinitely wrong.
std::vector<double> worstCornerErrors(marq::track::Tracker& tracker,
                                      const marq::synth::BenchPicture& picture) {
    const auto found =
        tracker.detect({picture.luma.data(), picture.width, picture.height, picture.width, 1});
    std::vector<double> worst;
    for (const auto& marker : picture.markers) {
        if (!marker.expected) continue;
        double error = INFINITY;
        for (const auto& d : found) {
            if (d.id != marker.id) continue;
            error = 0;
            for (int c = 0; c < 4; ++c)
                error = std::max(error, (d.corners[c] - marker.corners[c]).norm());
        }
        worst.push_back(error);
    }
    return worst;
}

TEST(MarqTracker, FindsSteeplyTiltedMarkersWithSubPixelCorners) {
    // Board tilted 55-70 degrees: foreshortened parallelograms whose
    // contour's second vertex is adjacent to the first, and border cells of
    // 3 px across the long sides.
    marq::track::TrackerConfig config;
    config.backend = "marq";
    auto tracker = marq::track::createTracker(config);
    for (int index = 0; index < 6; ++index) {
        const auto picture = marq::synth::renderBenchPicture(marq::synth::BenchCondition::SteepTilt,
                                                             640, 480, index);
        for (double error : worstCornerErrors(*tracker, picture))
            EXPECT_LT(error, 0.5) << "picture " << index;
    }
}

TEST(MarqTracker, LocatesMotionBlurredEdgesAtTheirMidLevel) {
    // 10-20 px of linear blur: the edge ramp is wider than a sharp edge's
    // profile; the corners still come out within half a pixel.
    marq::track::TrackerConfig config;
    config.backend = "marq";
    auto tracker = marq::track::createTracker(config);
    const auto picture =
        marq::synth::renderBenchPicture(marq::synth::BenchCondition::MotionBlur, 640, 480, 0);
    const auto worst = worstCornerErrors(*tracker, picture);
    ASSERT_EQ(worst.size(), 4u);
    for (double error : worst) EXPECT_LT(error, 0.5);
}

TEST(MarqTracker, NoiseAloneHasNoDetections) {
    Picture p;
    p.width = 640;
    p.height = 480;
    p.luma.resize(640 * 480);
    std::mt19937 rng(11);
    for (auto& v : p.luma) v = static_cast<std::uint8_t>(rng() & 0xff);
    marq::track::TrackerConfig config;
    config.backend = "marq";
    auto tracker = marq::track::createTracker(config);
    EXPECT_TRUE(tracker->detect(p.view()).empty());
}

}  // namespace

namespace {

/// A headerless 320x240 8-bit luminance image of ARToolKitPlus's samples.
std::optional<Picture> loadArtkRaw(const std::string& name) {
    std::optional<std::vector<std::uint8_t>> luma = marq::test::artkLuma(name);
    if (!luma || luma->size() != 320U * 240U) return std::nullopt;
    Picture p;
    p.width = 320;
    p.height = 240;
    p.luma = std::move(*luma);
    return p;
}

struct ArtkCase {
    const char* file;
    MarkerFamily family;
    int id;
    // ARToolKitPlus's corners for this image without undistortion (its pure
    // image-space line fit), in its model order: top-left, top-right,
    // bottom-right, bottom-left of the marker.
    std::array<std::array<double, 2>, 4> corners;
};

const ArtkCase kArtkCases[] = {
    {"image_320_240_8_marker_id_simple_nr031.raw",
     MarkerFamily::ArtkSimple,
     31,
     {{{215.899, 148.889}, {269.314, 190.847}, {186.251, 221.095}, {141.379, 171.073}}}},
    {"image_320_240_8_marker_id_simple_nr321.raw",
     MarkerFamily::ArtkSimple,
     321,
     {{{255.950, 139.024}, {119.342, 179.520}, {74.992, 106.739}, {185.735, 83.722}}}},
    {"image_320_240_8_marker_id_bch_nr0100.raw",
     MarkerFamily::ArtkBch,
     100,
     {{{198.919, 70.223}, {245.522, 134.691}, {117.863, 163.573}, {93.336, 89.900}}}},
};

TEST(MarqTracker, ReadsARToolKitPlusIdMarkersAsARToolKitPlusDoes) {
    for (const ArtkCase& c : kArtkCases) {
        const auto picture = loadArtkRaw(c.file);
        if (!picture)
            GTEST_SKIP() << "ARToolKitPlus samples not present at " << marq::test::artkSample("");
        marq::track::TrackerConfig config;
        config.backend = "marq";
        config.families = {c.family};
        auto tracker = marq::track::createTracker(config);
        const auto found = tracker->detect(picture->view());
        ASSERT_EQ(found.size(), 1u) << c.file;
        EXPECT_EQ(found[0].id, c.id) << c.file;
        EXPECT_EQ(found[0].family, c.family);
        // marq's corner order is bottom-left, bottom-right, top-right, top-left.
        // The corners agree to 2 px: both fit straight lines to sides that the
        // lens (k1 -0.42) bows, over different stretches, and ARToolKitPlus's
        // global threshold moves its lines.
        for (int k = 0; k < 4; ++k) {
            const auto& expected = c.corners[3 - k];
            EXPECT_NEAR(found[0].corners[k].x(), expected[0], 2.0) << c.file << " corner " << k;
            EXPECT_NEAR(found[0].corners[k].y(), expected[1], 2.0) << c.file << " corner " << k;
        }
    }
}

TEST(MarqTracker, RejectsARToolKitPlusMarkersOfAnotherKindOrBorder) {
    // As in ARToolKitPlus: the simple-id image read as BCH, or with the thin
    // border, yields no marker.
    const auto picture = loadArtkRaw("image_320_240_8_marker_id_simple_nr031.raw");
    if (!picture) GTEST_SKIP() << "ARToolKitPlus samples not present";
    for (MarkerFamily family : {MarkerFamily::ArtkBch, MarkerFamily::ArtkSimpleThin}) {
        marq::track::TrackerConfig config;
        config.backend = "marq";
        config.families = {family};
        auto tracker = marq::track::createTracker(config);
        EXPECT_TRUE(tracker->detect(picture->view()).empty()) << familyName(family);
    }
}

}  // namespace

namespace {

bool sameDetection(const marq::track::Detection& a, const marq::track::Detection& b) {
    if (a.family != b.family || a.id != b.id) return false;
    for (int c = 0; c < 4; ++c) {
        if ((a.corners[c] - b.corners[c]).norm() > 0.01) return false;
    }
    return true;
}

}  // namespace

// Region-of-interest frames give exactly the full pass's detections, and a
// marker the windows do not cover (it entered the picture) is found by the
// next full pass, at most fullFrameInterval frames later.
TEST(MarqTracker, RegionOfInterestTrackingMatchesTheFullPass) {
    const auto frames = framesOf("small");
    ASSERT_GT(frames.size(), 10u);
    marq::track::TrackerConfig full;
    marq::track::TrackerConfig windows;
    windows.fullFrameInterval = 4;
    auto reference = marq::track::createTracker(full);
    auto tracked = marq::track::createTracker(windows);
    std::vector<std::vector<marq::track::Detection>> expected, got;
    for (const auto& frame : frames) {
        const auto a = reference->detect(frame.view());
        expected.emplace_back(a.begin(), a.end());
        const auto b = tracked->detect(frame.view());
        got.emplace_back(b.begin(), b.end());
    }
    int missedThenFound = 0, total = 0;
    for (std::size_t f = 0; f < frames.size(); ++f) {
        for (const auto& d : got[f]) {
            EXPECT_TRUE(std::any_of(expected[f].begin(), expected[f].end(),
                                    [&](const auto& e) { return sameDetection(d, e); }))
                << "frame " << f << " id " << d.id;
        }
        for (const auto& e : expected[f]) {
            ++total;
            if (std::any_of(got[f].begin(), got[f].end(),
                            [&](const auto& d) { return sameDetection(d, e); }))
                continue;
            // Missed: a marker new to the windows; found within 4 frames.
            bool later = false;
            for (std::size_t g = f + 1; g < std::min(frames.size(), f + 4); ++g) {
                later = later || std::any_of(got[g].begin(), got[g].end(),
                                             [&](const auto& d) { return d.id == e.id; });
            }
            EXPECT_TRUE(later || f + 4 > frames.size()) << "frame " << f << " id " << e.id;
            ++missedThenFound;
        }
    }
    EXPECT_GT(total, 20);
    EXPECT_LT(missedThenFound * 4, total);
}
