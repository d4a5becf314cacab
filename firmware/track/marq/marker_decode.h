#pragma once
// Private to the tracking room: the marq detector's decode stage. A quad's
// interior read through its homography as one of the code tables' markers
// (or a template marker), its grey levels for the final refinement, and
// the detections of one frame reconciled. Integer only; allocates nothing
// per quad (the code book is built once, at construction).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "code_table.h"
#include "fixed_point.h"
#include "marq/track/luma_view.h"
#include "quad_detection.h"
#include "template_matcher.h"

namespace marq::track {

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

/// The code tables and what the detector derives from them once.
struct CodeBook {
    /// Allocates: the chunk index of every table.
    CodeBook(std::vector<CodeTable> tables, int maxBitErrors);

    std::vector<CodeTable> tables;
    std::vector<ChunkIndex> chunkIndex;  // per table
    bool anyReversedBorder = false;
    /// Where the tables' bit cells lie across a quad, Q8 of its side (the flat-inside test).
    int dataLowQ8 = fixed::kOne, dataHighQ8 = 0;
    /// Cells the decoder samples per table at most (DetectorScratch::sampleLevels).
    std::size_t maxSampledCells = 0;
};

/// A quad read as a marker: the detection without its corners, and what
/// the final refinement needs.
struct DecodedQuad {
    QuadDetection found;
    /// Grey level of the marker's edge at each quad corner (Q8, quad order).
    int cornerLevelQ8[4] = {};
    /// quadCornerOf[c]: the quad corner of marq corner c.
    int quadCornerOf[4] = {};
};

/// True when the quad (contour order, corners Q8) reads as one of the code
/// book's markers. `readings` counts the tables whose every bit was read;
/// sampleLevels holds at least book.maxSampledCells.
bool decodeQuad(const LumaView& view, const std::array<fixed::PointQ8, 4>& corners,
                const CodeBook& book, int minContrast, std::span<std::int32_t> sampleLevels,
                int& readings, DecodedQuad& decoded);

/// True when the quad has a classic ARToolKit border and its interior
/// matched one of the templates; its table is `templateTable`. `readings`
/// counts a pattern that was read.
bool readTemplate(const LumaView& view, const std::array<fixed::PointQ8, 4>& corners,
                  const TemplateMatcher& templates, int templateTable, int minContrast,
                  int& readings, DecodedQuad& decoded);

/// The same marker can be reached twice (e.g. through its outer edge and a
/// cut in it); keeps the more confident of two readings with one id that lie
/// on top of each other, in the order found. Readings of one id elsewhere in
/// the frame are other markers and stay.
void removeDuplicates(std::vector<QuadDetection>& detections);

}  // namespace marq::track
