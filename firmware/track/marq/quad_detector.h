#pragma once
// Private to the tracking room: the integer hot path of the marq tracker.
// Thresholding, contour following, quad fitting, sub-pixel edge refinement
// and decoding, all on the luminance view in place and in integer /
// fixed-point arithmetic. Everything it needs per frame is allocated by
// prepare(); detect() allocates nothing.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "code_table.h"
#include "fixed_point.h"
#include "marq/track/luma_view.h"
#include "template_matcher.h"

namespace marq::track {

enum class ThresholdMode {
    Adaptive,  ///< per-tile midpoint of the local minimum and maximum
    Fixed,     ///< one grey level for the whole picture
    Automatic  ///< the thesis' heuristic: from the last marker, random while lost
};

struct QuadDetectorConfig {
    ThresholdMode threshold = ThresholdMode::Adaptive;
    int fixedThreshold = 100;  ///< grey level for ThresholdMode::Fixed
    int tileShift = 3;         ///< adaptive tiles are 2^tileShift pixels square
    int minContrast = 20;      ///< grey levels of local contrast below which nothing is dark
    /// Adaptive threshold at min + (max - min) * darkEighths / 8: below the
    /// midpoint, so sensor noise on flat areas does not percolate into
    /// large dark clusters (the edges are found again by the refinement).
    int darkEighths = 3;
    int minPerimeterPx = 24;  ///< contour length of the smallest marker searched
    int maxBitErrors = 2;
    std::uint32_t randomSeed = 0x6d617271;  ///< threshold search while lost (Automatic)
    /// Region-of-interest tracking: a frame after one with markers searches
    /// only windows around them (grown by roiMarginPx, at least, and half the
    /// marker), and the whole frame at least every fullFrameInterval frames
    /// and whenever a window lost its marker. 1 = every frame is a full pass.
    int fullFrameInterval = 1;
    int roiMarginPx = 16;
};

/// One decoded marker. Corners in marq's order (bottom-left, bottom-right,
/// top-right, top-left of the marker) and pixel convention (geometry.h).
struct QuadDetection {
    /// Index into the code tables given to the detector; the number of
    /// tables for a template marker (id = pattern index).
    int table = 0;
    int id = -1;
    int bitErrors = 0;
    int decisionMargin = 0;     ///< grey levels between the bits and their threshold
    int confidenceQ16 = 65536;  ///< template correlation (id markers: 1)
    int blackLevel = 0;         ///< mean grey of the border and the quiet zone
    int whiteLevel = 0;
    std::array<fixed::PointQ8, 4> corners{};
};

class QuadDetector {
public:
    QuadDetector(QuadDetectorConfig config, std::vector<CodeTable> tables,
                 TemplateMatcher templates = {});

    /// Sizes the scratch memory for frames of this size; detect() calls it
    /// when the size changes, so only the first frame (of a size) allocates.
    void prepare(int width, int height);

    /// Markers in the view, valid until the next call. The view must be valid
    /// (non-null, positive size, stride and pixel step that fit).
    std::span<const QuadDetection> detect(const LumaView& view);

    /// Work counters of the last detect(), for tests and benchmarks.
    struct Counters {
        int contours = 0;
        int quads = 0;
        int decoded = 0;
        int windows = 0;        ///< region-of-interest windows searched (0: none)
        bool fullPass = false;  ///< the whole frame was searched
    };
    const Counters& counters() const { return counters_; }
    /// The grey level the next frame thresholds at (Fixed and Automatic).
    int globalThreshold() const { return globalThreshold_; }

private:
    /// Pixels [x0, x1) x [y0, y1), on tile boundaries.
    struct Window {
        int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    };
    /// A marker of the last frame, for the region-of-interest pass.
    struct Seen {
        int table = 0, id = 0;
        Window box;  ///< bounding box of its corners, pixels
    };
    void startPass();
    /// Thresholds of the window's tiles, from the tiles' min and max over it
    /// grown by a tile (so they equal a full pass's).
    void computeTileThresholds(const LumaView& view, const Window& window);
    /// Dark-pixel bits of the window's pixels (darkBits_), from its tile thresholds.
    void binarizeWindow(const LumaView& view, const Window& window);
    void scanWindow(const LumaView& view, const Window& window);
    void removeDuplicates();
    bool searchWindows(const LumaView& view);
    void remember();
    int traceContour(int startX, int startY);
    bool fitQuad(int length, std::array<fixed::PointQ8, 4>& corners) const;
    /// Edge fit at the grey level interpolated between the quad corners'
    /// levels (Q8, quad order), or without them at the midpoint of each
    /// profile's extremes.
    bool refineCorners(const LumaView& view, std::array<fixed::PointQ8, 4>& corners,
                       const int* cornerLevelQ8 = nullptr) const;
    /// True when the quad read as one of the code tables' markers.
    bool decodeQuad(const LumaView& view, std::array<fixed::PointQ8, 4>& corners);
    /// True when the quad's interior matched a template pattern.
    bool matchTemplate(const LumaView& view, std::array<fixed::PointQ8, 4>& corners);
    /// Refines the corners at the marker's own grey levels and stores the
    /// detection; quadCornerOf[c] is the quad corner of marq corner c.
    void addDetection(const LumaView& view, QuadDetection& found,
                      std::array<fixed::PointQ8, 4>& corners, const int* cornerLevelQ8,
                      const int* quadCornerOf);
    void updateGlobalThreshold();

    /// Nearest-code search for up to `allowed` bit errors: the code is cut
    /// into allowed + 1 chunks, so a reading with that many errors matches
    /// its code exactly in at least one chunk (pigeonhole); buckets list the
    /// ids per chunk value, and only those are compared bit by bit.
    struct ChunkIndex {
        int allowed = 0;
        int chunks = 0;
        int chunkLow[4] = {};                       ///< first bit of each chunk
        int chunkBits[4] = {};                      ///< width of each chunk
        std::vector<std::uint32_t> bucketStart[4];  ///< 2^chunkBits + 1 offsets into ids
        std::vector<std::uint16_t> ids[4];
    };
    void buildChunkIndex(const CodeTable& table, ChunkIndex& index) const;

    QuadDetectorConfig config_;
    std::vector<CodeTable> tables_;
    TemplateMatcher templates_;
    std::vector<ChunkIndex> chunkIndex_;  // per table
    int width_ = 0, height_ = 0;
    int tilesX_ = 0, tilesY_ = 0;
    std::vector<std::uint8_t> tileMin_, tileMax_;      // per tile
    std::vector<std::uint8_t> threshold_;              // per tile, after the 3x3 window
    std::vector<std::uint8_t> spanMin_, spanMax_;      // per tile, over it and its row neighbours
    std::vector<std::uint8_t> columnMin_, columnMax_;  // per column, one tile row
    // One bit per pixel, set where it is darker than its tile's threshold:
    // pixel (x, y) at bit x + 8 of row y + 1, so the margins (one byte left,
    // at least one right, one row above and below) read light. Rows are
    // whole 64-bit words; only the searched windows are current.
    std::vector<std::uint8_t> darkBits_;
    std::vector<std::uint8_t> visitedBits_;  // same layout: pixels on contours traced this pass
    int darkBitsStride_ = 0;                 // bytes per row
    /// The byte of darkBits_ (and visitedBits_) holding pixel (x, y), at bit (x + 8) & 7.
    std::size_t bitByteOf(int x, int y) const {
        return static_cast<std::size_t>(y + 1) * static_cast<std::size_t>(darkBitsStride_) +
               static_cast<std::size_t>((x + 8) >> 3);
    }
    std::vector<std::int16_t> contourX_, contourY_;
    /// The contour follower's step per (direction behind, neighbourhood),
    /// for this frame width's rows (prepare()).
    std::vector<std::int32_t> stepTable_;
    int farthestFromStart_ = -1;  // last traced contour's point farthest from point 0 (-1: unknown)
    std::vector<std::int32_t> sampleLevels_;  // decoder: grey of every sampled cell
    std::vector<QuadDetection> detections_;
    std::vector<Seen> seen_;       // markers of the last frame
    std::vector<Window> windows_;  // this frame's search windows
    Window clip_;                  // contours leaving it are dropped
    bool clipped_ = false;         // the last trace touched the clip rectangle
    int framesSinceFullPass_ = 0;
    Counters counters_;
    int globalThreshold_ = 100;
    std::uint32_t random_ = 1;
    bool anyReversedBorder_ = false;
    // Where the tables' bit cells lie across a quad, Q8 of its side (the flat-inside test).
    int dataLowQ8_ = 256, dataHighQ8_ = 0;
};

}  // namespace marq::track
