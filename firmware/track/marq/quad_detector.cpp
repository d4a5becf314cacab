// The marq tracker's hot path, stage by stage. This translation unit must
// stay free of floating point: tests compile it for aarch64 with
// -mgeneral-regs-only.

#include "quad_detector.h"

#include <algorithm>
#include <utility>

#include "corner_refine.h"
#include "marq/base/clock.h"
#include "quad_fit.h"

namespace marq::track {
namespace {

using fixed::PointQ8;

constexpr std::size_t kMaxDetections = 256;

/// Bits [lo, hi) of a 64-bit word (bounds clamped to 0..64).
inline std::uint64_t bitRange(int lo, int hi) {
    lo = std::clamp(lo, 0, 64);
    hi = std::clamp(hi, 0, 64);
    if (lo >= hi) return 0;
    const std::uint64_t upTo = hi == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << hi) - 1;
    return upTo & ~((std::uint64_t{1} << lo) - 1);
}

/// Adds the time since `clock` to `stage` and moves the clock on: one
/// monotonic clock read (vDSO, ~25 ns) per stage and window.
void lap(std::int64_t& clock, std::int64_t& stage) {
    const std::int64_t now = monotonicNs();
    stage += now - clock;
    clock = now;
}

QuadDetectorConfig withTileShiftInRange(QuadDetectorConfig config) {
    // Row scans keep a tile's dark pixels in a 32-bit mask.
    config.tileShift = std::clamp(config.tileShift, 2, 5);
    return config;
}

}  // namespace

QuadDetector::QuadDetector(QuadDetectorConfig config, std::vector<CodeTable> tables,
                           TemplateMatcher templates)
    : config_(withTileShiftInRange(config)),
      book_(std::move(tables), config_.maxBitErrors),
      templates_(std::move(templates)),
      globalThreshold_(config_.fixedThreshold, config_.randomSeed) {
    thresholdParams_.mode = config_.threshold;
    thresholdParams_.tileShift = config_.tileShift;
    thresholdParams_.minContrast = config_.minContrast;
    thresholdParams_.darkEighths = config_.darkEighths;
    contourRules_.minPerimeterPx = config_.minPerimeterPx;
    contourRules_.keepHoles = book_.anyReversedBorder;
    scratch_.sampleLevels.resize(book_.maxSampledCells);
    detections_.reserve(kMaxDetections);
    seen_.reserve(kMaxDetections);
    windows_.reserve(kMaxDetections);
}

void QuadDetector::prepare(int width, int height) {
    if (width == scratch_.width && height == scratch_.height) return;
    seen_.clear();  // windows of another size mean nothing here
    scratch_.resize(width, height, config_.tileShift);
    buildContourSteps(scratch_.darkBitsStride * 8, scratch_.stepTable);
}

void QuadDetector::startPass() {
    detections_.clear();
    // A bit per pixel: clearing it costs less than the cache misses of a
    // byte per pixel while tracing.
    std::fill(scratch_.visitedBits.begin(), scratch_.visitedBits.end(), std::uint8_t{0});
}

std::span<const QuadDetection> QuadDetector::detect(const LumaView& view) {
    const std::int64_t start = monotonicNs();
    std::int64_t clock = start;
    prepare(view.width, view.height);
    counters_ = {};
    StageTimes& time = counters_.time;
    thresholdParams_.globalThreshold = globalThreshold_.level();
    const bool windowsFirst = config_.fullFrameInterval > 1 && !seen_.empty() &&
                              framesSinceFullPass_ + 1 < config_.fullFrameInterval;
    if (windowsFirst && searchWindows(view, clock)) {
        ++framesSinceFullPass_;
    } else {
        lap(clock, time.bookkeepingNs);
        startPass();
        lap(clock, time.contoursNs);
        searchWindow(view, {0, 0, scratch_.width, scratch_.height}, clock);
        removeDuplicates(detections_);
        lap(clock, time.decodeNs);
        counters_.fullPass = true;
        framesSinceFullPass_ = 0;
    }
    rememberMarkers(detections_, seen_);
    globalThreshold_.afterFrame(config_.threshold, config_.fixedThreshold, detections_);
    lap(clock, time.bookkeepingNs);
    time.totalNs = clock - start;
    return detections_;
}

bool QuadDetector::searchWindows(const LumaView& view, std::int64_t& clock) {
    StageTimes& time = counters_.time;
    planWindows(seen_, config_.roiMarginPx, config_.tileShift, scratch_.width, scratch_.height,
                windows_);
    lap(clock, time.bookkeepingNs);
    startPass();
    lap(clock, time.contoursNs);
    counters_.windows = static_cast<int>(windows_.size());
    for (const PixelWindow& w : windows_) searchWindow(view, w, clock);
    removeDuplicates(detections_);
    lap(clock, time.decodeNs);
    const bool complete = allFoundAgain(seen_, detections_);
    lap(clock, time.bookkeepingNs);
    return complete;
}

void QuadDetector::searchWindow(const LumaView& view, const PixelWindow& window,
                                std::int64_t& clock) {
    StageTimes& time = counters_.time;
    computeTileThresholds(view, window, thresholdParams_, scratch_);
    lap(clock, time.thresholdNs);
    binarizeWindow(view, window, thresholdParams_, scratch_);
    lap(clock, time.binarizeNs);
    findQuads(view, window, clock);
    lap(clock, time.contoursNs);
    decodeCandidates(view);
    lap(clock, time.decodeNs);
}

void QuadDetector::findQuads(const LumaView& view, const PixelWindow& window, std::int64_t& clock) {
    const int width = scratch_.width, height = scratch_.height;
    const int yBegin = std::max(1, window.y0), yEnd = std::min(height - 1, window.y1);
    const int xBegin = std::max(1, window.x0), xLimit = std::min(width - 1, window.x1);
    if (xBegin >= xLimit) return;
    // Bit positions in darkBits rows (pixel x at bit x + 8).
    const int darkBegin = window.x0 + 8, startBegin = xBegin + 8, end = xLimit + 8;
    for (int y = yBegin; y < yEnd; ++y) {
        const std::uint8_t* bitRow =
            &scratch_.darkBits[static_cast<std::size_t>(y + 1) * scratch_.darkBitsStride];
        const std::uint8_t* visitedRow =
            &scratch_.visitedBits[static_cast<std::size_t>(y + 1) * scratch_.darkBitsStride];
        // Contours start where a dark pixel follows a light one, 64 pixels
        // per step; left of the window counts as light (a contour reaching
        // it is dropped).
        std::uint64_t carry = 0;
        for (int word = darkBegin >> 6; word <= (end - 1) >> 6; ++word) {
            const int base = word * 64;
            const std::uint64_t dark = load64(bitRow + static_cast<std::ptrdiff_t>(word) * 8) &
                                       bitRange(darkBegin - base, end - base);
            std::uint64_t starts =
                dark & ~((dark << 1) | carry) & bitRange(startBegin - base, end - base);
            carry = dark >> 63;
            // Starts on boundaries traced before are skipped a word at a
            // time (and again after each trace, which may pass later ones).
            const std::uint8_t* visitedWord = visitedRow + static_cast<std::ptrdiff_t>(word) * 8;
            starts &= ~load64(visitedWord);
            while (starts != 0) {
                const int x = base + __builtin_ctzll(starts) - 8;
                starts &= starts - 1;
                ++counters_.contours;
                const TracedContour traced = traceContour(scratch_, window, contourRules_, x, y);
                starts &= ~load64(visitedWord);
                if (traced.length <= 0) continue;
                QuadCandidate quad;
                if (!fitQuad(scratch_.contourX.data(), scratch_.contourY.data(), traced.length,
                             traced.farthestFromStart, quad.corners))
                    continue;
                ++counters_.quads;
                if (scratch_.candidates.size() == DetectorScratch::kCandidateCapacity) {
                    lap(clock, counters_.time.contoursNs);
                    decodeCandidates(view);
                    lap(clock, counters_.time.decodeNs);
                }
                scratch_.candidates.push_back(quad);
            }
        }
    }
}

void QuadDetector::decodeCandidates(const LumaView& view) {
    for (QuadCandidate& quad : scratch_.candidates) {
        std::array<PointQ8, 4>& corners = quad.corners;
        // (A template pattern may be dark all over.)
        if (templates_.empty() && !book_.tables.empty() &&
            flatInside(view, corners, book_.dataLowQ8, book_.dataHighQ8, config_.minContrast / 4))
            continue;
        // The contour runs through the outermost dark pixels; the edge is
        // about half a pixel further out. Start there and refine once; a
        // marker the decoder reads is refined again, centred on this fit
        // and at its own grey levels (addDetection), so the many quads of
        // clutter pay one pass.
        expandQuad(corners);
        refineCorners(view, corners, config_.minContrast);
        const bool full = detections_.size() >= kMaxDetections;
        DecodedQuad decoded;
        if (decodeQuad(view, corners, book_, config_.minContrast, scratch_.sampleLevels,
                       counters_.decoded, decoded)) {
            if (!full) addDetection(view, decoded, corners);
        } else if (!templates_.empty() && !full &&
                   readTemplate(view, corners, templates_, static_cast<int>(book_.tables.size()),
                                config_.minContrast, counters_.decoded, decoded)) {
            addDetection(view, decoded, corners);
        }
    }
    scratch_.candidates.clear();
}

void QuadDetector::addDetection(const LumaView& view, DecodedQuad& decoded,
                                std::array<PointQ8, 4>& corners) {
    // Once the marker's black and white are known, its edges are where
    // the grey is halfway between them: exact for a blurred edge too,
    // whose ramp may be wider than any profile's plateaus.
    // (Per corner of the quad, so a gradient across the marker is followed.)
    std::array<PointQ8, 4> refined = corners;
    for (int pass = 0;
         pass < 2 && refineCorners(view, refined, config_.minContrast, decoded.cornerLevelQ8);
         ++pass)
        corners = refined;
    for (int c = 0; c < 4; ++c) decoded.found.corners[c] = corners[decoded.quadCornerOf[c]];
    detections_.push_back(decoded.found);
}

}  // namespace marq::track
