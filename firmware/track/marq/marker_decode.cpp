// Integer only: tests compile this file for aarch64 with -mgeneral-regs-only.

#include "marker_decode.h"

#include <algorithm>
#include <utility>

#include "luma_sampling.h"

namespace marq::track {
namespace {

using fixed::kOne;
using fixed::PointQ8;

/// Square-to-quad homography (Heckbert) with integer homogeneous
/// coefficients: unit square corners (0,0) (1,0) (1,1) (0,1) map to q0..q3.
struct HomographyQ {
    std::int64_t a, b, c, d, e, f, g, h, w;

    /// Image position (Q4) of marker-plane point (u, v) in Q8 units of the square.
    bool project(std::int32_t uQ8, std::int32_t vQ8, std::int32_t& xQ4, std::int32_t& yQ4) const {
        const std::int64_t den = g * uQ8 + h * vQ8 + w * kOne;
        if (den == 0) return false;
        xQ4 = static_cast<std::int32_t>(fixed::divRound(a * uQ8 + b * vQ8 + c * kOne, den));
        yQ4 = static_cast<std::int32_t>(fixed::divRound(d * uQ8 + e * vQ8 + f * kOne, den));
        return true;
    }
};

bool squareToQuad(const std::array<PointQ8, 4>& q, HomographyQ& H) {
    std::int64_t x[4], y[4];
    for (int i = 0; i < 4; ++i) {
        x[i] = (q[i].x + 8) >> 4;  // Q4 keeps the coefficients inside 64 bits
        y[i] = (q[i].y + 8) >> 4;
    }
    const std::int64_t sx = x[0] - x[1] + x[2] - x[3];
    const std::int64_t sy = y[0] - y[1] + y[2] - y[3];
    const std::int64_t dx1 = x[1] - x[2], dx2 = x[3] - x[2];
    const std::int64_t dy1 = y[1] - y[2], dy2 = y[3] - y[2];
    H.w = dx1 * dy2 - dx2 * dy1;
    if (H.w == 0) return false;
    H.g = sx * dy2 - dx2 * sy;
    H.h = dx1 * sy - sx * dy1;
    H.a = (x[1] - x[0]) * H.w + H.g * x[1];
    H.b = (x[3] - x[0]) * H.w + H.h * x[3];
    H.c = x[0] * H.w;
    H.d = (y[1] - y[0]) * H.w + H.g * y[1];
    H.e = (y[3] - y[0]) * H.w + H.h * y[3];
    H.f = y[0] * H.w;
    return true;
}

ChunkIndex chunkIndexOf(const CodeTable& table, int maxBitErrors) {
    ChunkIndex index;
    index.allowed = std::min(maxBitErrors, (table.minHamming - 1) / 2);
    if (index.allowed <= 0) return index;
    const int bits = static_cast<int>(table.bitX.size());
    index.chunks = index.allowed + 1;
    for (int c = 0; c < index.chunks; ++c) {
        index.chunkLow[c] = bits * c / index.chunks;
        index.chunkBits[c] = bits * (c + 1) / index.chunks - index.chunkLow[c];
        const std::size_t buckets = std::size_t{1} << index.chunkBits[c];
        const std::uint64_t mask = buckets - 1;
        std::vector<std::uint32_t>& start = index.bucketStart[c];
        start.assign(buckets + 1, 0);
        for (std::uint64_t code : table.codes) ++start[((code >> index.chunkLow[c]) & mask) + 1];
        for (std::size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
        index.ids[c].resize(table.codes.size());
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t id = 0; id < table.codes.size(); ++id) {
            const std::uint64_t value = (table.codes[id] >> index.chunkLow[c]) & mask;
            index.ids[c][fill[value]++] = static_cast<std::uint16_t>(id);
        }
    }
    return index;
}

}  // namespace

CodeBook::CodeBook(std::vector<CodeTable> codeTables, int maxBitErrors)
    : tables(std::move(codeTables)) {
    std::size_t maxCells = 0;
    for (const CodeTable& table : tables) {
        anyReversedBorder = anyReversedBorder || table.reversedBorder;
        for (std::size_t i = 0; i < table.bitX.size(); ++i) {
            for (const int cell : {table.bitX[i], table.bitY[i]}) {
                dataLowQ8 = std::min(dataLowQ8, cell * kOne / table.widthAtBorder);
                dataHighQ8 = std::max(dataHighQ8, ((cell + 1) * kOne + table.widthAtBorder - 1) /
                                                      table.widthAtBorder);
            }
        }
        const std::size_t ring = static_cast<std::size_t>(table.widthAtBorder + 2) * 4;
        maxCells = std::max(maxCells, table.bitX.size() + 2 * ring);
    }
    maxSampledCells = maxCells;
    chunkIndex.reserve(tables.size());
    for (const CodeTable& table : tables) chunkIndex.push_back(chunkIndexOf(table, maxBitErrors));
}

bool decodeQuad(const LumaView& view, const std::array<PointQ8, 4>& corners, const CodeBook& book,
                int minContrast, std::span<std::int32_t> sampleLevels, int& readings,
                DecodedQuad& decoded) {
    HomographyQ H{};
    if (!squareToQuad(corners, H)) return false;
    for (int tableIndex = 0; tableIndex < static_cast<int>(book.tables.size()); ++tableIndex) {
        const CodeTable& table = book.tables[tableIndex];
        const int cells = table.widthAtBorder;
        const int bits = static_cast<int>(table.bitX.size());
        // Grey level at a cell centre (cell units, may be outside the border).
        auto sampleCell = [&](int cellX, int cellY) {
            const std::int32_t u = ((2 * cellX + 1) * kOne) / (2 * cells);
            const std::int32_t v = ((2 * cellY + 1) * kOne) / (2 * cells);
            std::int32_t xQ4 = 0, yQ4 = 0;
            if (!H.project(u, v, xQ4, yQ4)) return -1;
            return bilinearQ8(view, xQ4 * 16, yQ4 * 16);
        };
        // Black and white levels per quadrant of the marker, from the border
        // ring and the ring just outside it, so a gradient across the marker
        // does not flip bits.
        std::int64_t darkSum[4] = {}, lightSum[4] = {};
        int darkCount[4] = {}, lightCount[4] = {};
        int ringSamples = 0;
        for (int ring = 0; ring < 2; ++ring) {
            const int lo = ring == 0 ? 0 : -1;
            const int hi = ring == 0 ? cells - 1 : cells;
            const bool dark = (ring == 0) != table.reversedBorder;
            for (int i = lo; i < hi; ++i) {
                const int pos[4][2] = {{i, lo}, {hi, i}, {hi - (i - lo), hi}, {lo, hi - (i - lo)}};
                for (const auto& p : pos) {
                    const int level = sampleCell(p[0], p[1]);
                    if (level < 0) continue;
                    const int quadrant =
                        (2 * p[0] >= cells - 1 ? 1 : 0) + (2 * p[1] >= cells - 1 ? 2 : 0);
                    sampleLevels[ringSamples++] = dark ? -level - 1 : level;
                    if (dark) {
                        darkSum[quadrant] += level;
                        ++darkCount[quadrant];
                    } else {
                        lightSum[quadrant] += level;
                        ++lightCount[quadrant];
                    }
                }
            }
        }
        int thresholdAt[4];
        int black = 0, white = 0;
        for (int q = 0; q < 4; ++q) {
            if (darkCount[q] == 0 || lightCount[q] == 0) return false;
            const int darkMean = static_cast<int>(darkSum[q] / darkCount[q]);
            const int lightMean = static_cast<int>(lightSum[q] / lightCount[q]);
            if (lightMean - darkMean < minContrast * kOne / 2) return false;
            thresholdAt[q] = (darkMean + lightMean) / 2;
            black += darkMean / 4;
            white += lightMean / 4;
        }
        // The border must read as a border (a quarter of it may be damaged).
        int wrongRing = 0;
        for (int i = 0; i < ringSamples; ++i) {
            const int stored = sampleLevels[i];
            const bool expectDark = stored < 0;
            const int level = expectDark ? -stored - 1 : stored;
            if ((level < (black + white) / 2) != expectDark) ++wrongRing;
        }
        if (wrongRing * 4 > ringSamples) continue;

        // Bits, thresholded by the quadrant model interpolated at the cell.
        std::uint64_t sampled = 0;  // bit i of the reading at position i (LSB first)
        std::int64_t whiteMargin = 0, blackMargin = 0;
        int whiteBits = 0, blackBits = 0;
        bool complete = true;
        for (int i = 0; i < bits && complete; ++i) {
            const int level = sampleCell(table.bitX[i], table.bitY[i]);
            if (level < 0) {
                complete = false;
                break;
            }
            const int wx =
                std::clamp((2 * table.bitX[i] + 1) * kOne / (2 * cells) * 2 - kOne / 2, 0, kOne);
            const int wy =
                std::clamp((2 * table.bitY[i] + 1) * kOne / (2 * cells) * 2 - kOne / 2, 0, kOne);
            const int top = thresholdAt[0] * (kOne - wx) + thresholdAt[1] * wx;
            const int bottom = thresholdAt[2] * (kOne - wx) + thresholdAt[3] * wx;
            const int threshold = static_cast<int>((static_cast<std::int64_t>(top) * (kOne - wy) +
                                                    static_cast<std::int64_t>(bottom) * wy) >>
                                                   16);
            if (level > threshold) {
                sampled |= std::uint64_t{1} << i;
                whiteMargin += level - threshold;
                ++whiteBits;
            } else {
                blackMargin += threshold - level;
                ++blackBits;
            }
        }
        if (!complete) continue;
        ++readings;
        std::uint64_t observed[4];
        for (int k = 0; k < 4; ++k) {
            std::uint64_t code = 0;
            for (int i = 0; i < bits; ++i)
                code = (code << 1) | ((sampled >> table.rotatedBit[k][i]) & 1U);
            observed[k] = code;
        }
        int bestId = -1, bestRotation = 0, bestErrors = bits + 1;
        for (int k = 0; k < 4 && bestErrors > 0; ++k) {
            const auto it =
                std::lower_bound(table.sortedCodes.begin(), table.sortedCodes.end(), observed[k]);
            if (it != table.sortedCodes.end() && *it == observed[k]) {
                bestId = table.sortedIds[static_cast<std::size_t>(it - table.sortedCodes.begin())];
                bestRotation = k;
                bestErrors = 0;
            }
        }
        const ChunkIndex& chunked = book.chunkIndex[static_cast<std::size_t>(tableIndex)];
        const int allowed = chunked.allowed;
        if (bestErrors > 0 && allowed > 0) {
            for (int k = 0; k < 4; ++k) {
                for (int c = 0; c < chunked.chunks; ++c) {
                    const std::uint64_t mask = (std::uint64_t{1} << chunked.chunkBits[c]) - 1;
                    const std::uint64_t value = (observed[k] >> chunked.chunkLow[c]) & mask;
                    const std::uint32_t end = chunked.bucketStart[c][value + 1];
                    for (std::uint32_t e = chunked.bucketStart[c][value]; e < end; ++e) {
                        const int id = chunked.ids[c][e];
                        const int errors = fixed::popcount64(
                            observed[k] ^ table.codes[static_cast<std::size_t>(id)]);
                        if (errors < bestErrors) {
                            bestErrors = errors;
                            bestId = id;
                            bestRotation = k;
                        }
                    }
                }
            }
        }
        if (bestId < 0 || bestErrors > allowed) continue;
        decoded = {};
        QuadDetection& found = decoded.found;
        found.table = tableIndex;
        found.id = bestId;
        found.bitErrors = bestErrors;
        found.decisionMargin = static_cast<int>(std::min(whiteBits ? whiteMargin / whiteBits : 0,
                                                         blackBits ? blackMargin / blackBits : 0) /
                                                kOne);
        found.blackLevel = black / kOne;
        found.whiteLevel = white / kOne;
        decoded.cornerLevelQ8[0] = thresholdAt[0];
        decoded.cornerLevelQ8[1] = thresholdAt[1];
        decoded.cornerLevelQ8[2] = thresholdAt[3];
        decoded.cornerLevelQ8[3] = thresholdAt[2];
        // Marker corner (u, v) of the decoded marker sits at the quad's
        // corner R^k(u, v), R(u, v) = (1 - v, u); quad corners are (0,0),
        // (1,0), (1,1), (0,1). marq's order is (0,1) (1,1) (1,0) (0,0).
        constexpr int kMarqCornerU[4] = {0, 1, 1, 0};
        constexpr int kMarqCornerV[4] = {1, 1, 0, 0};
        int* quadCornerOf = decoded.quadCornerOf;
        for (int c = 0; c < 4; ++c) {
            int u = kMarqCornerU[c], v = kMarqCornerV[c];
            for (int k = 0; k < bestRotation; ++k) {
                const int turned = 1 - v;
                v = u;
                u = turned;
            }
            quadCornerOf[c] = v == 0 ? u : 3 - u;
        }
        return true;
    }
    return false;
}

bool readTemplate(const LumaView& view, const std::array<PointQ8, 4>& corners,
                  const TemplateMatcher& templates, int templateTable, int minContrast,
                  int& readings, DecodedQuad& decoded) {
    HomographyQ H{};
    if (!squareToQuad(corners, H)) return false;
    auto sampleAt = [&](std::int32_t uQ8, std::int32_t vQ8) {
        std::int32_t xQ4 = 0, yQ4 = 0;
        if (!H.project(uQ8, vQ8, xQ4, yQ4)) return -1;
        return bilinearQ8(view, xQ4 * 16, yQ4 * 16);
    };
    // Classic template markers: a black border a quarter of the marker wide
    // on each side, white paper around it. Its middle (1/8 in) must read dark
    // and the paper just outside (1/16 out) light, per side, against the
    // mid level of the two (a quarter of the samples may be wrong).
    constexpr int kRingSamples = 8;
    int dark[4][kRingSamples], light[4][kRingSamples];
    std::int64_t darkSum[4] = {}, lightSum[4] = {};
    for (int side = 0; side < 4; ++side) {
        for (int j = 0; j < kRingSamples; ++j) {
            const std::int32_t t = (2 * j + 1) * kOne / (2 * kRingSamples);
            const std::int32_t in = kOne / 8, out = -kOne / 16;
            // Sides in quad order: v = 0, u = 1, v = 1, u = 0.
            const std::int32_t du[4] = {t, kOne - in, kOne - t, in};
            const std::int32_t dv[4] = {in, t, kOne - in, kOne - t};
            const std::int32_t lu[4] = {t, kOne - out, kOne - t, out};
            const std::int32_t lv[4] = {out, t, kOne - out, kOne - t};
            dark[side][j] = sampleAt(du[side], dv[side]);
            light[side][j] = sampleAt(lu[side], lv[side]);
            if (dark[side][j] < 0 || light[side][j] < 0) return false;
            darkSum[side] += dark[side][j];
            lightSum[side] += light[side][j];
        }
    }
    int sideLevel[4];
    int black = 0, white = 0, wrong = 0;
    for (int side = 0; side < 4; ++side) {
        const int darkMean = static_cast<int>(darkSum[side] / kRingSamples);
        const int lightMean = static_cast<int>(lightSum[side] / kRingSamples);
        if (lightMean - darkMean < minContrast * kOne / 2) return false;
        sideLevel[side] = (darkMean + lightMean) / 2;
        black += darkMean / 4;
        white += lightMean / 4;
        for (int j = 0; j < kRingSamples; ++j) {
            wrong += dark[side][j] >= sideLevel[side] ? 1 : 0;
            wrong += light[side][j] <= sideLevel[side] ? 1 : 0;
        }
    }
    if (wrong * 4 > 8 * kRingSamples) return false;
    // The pattern fills the inner half: 16 x 16 cell centres from 1/4 to 3/4.
    std::int32_t sample[kTemplateCells];
    for (int y = 0; y < kTemplateSide; ++y) {
        for (int x = 0; x < kTemplateSide; ++x) {
            const int level = sampleAt(kOne / 4 + (2 * x + 1) * kOne / (4 * kTemplateSide),
                                       kOne / 4 + (2 * y + 1) * kOne / (4 * kTemplateSide));
            if (level < 0) return false;
            sample[y * kTemplateSide + x] = (level + kOne / 2) >> 8;
        }
    }
    ++readings;
    const TemplateMatcher::Match m = templates.match(sample);
    if (m.pattern < 0) return false;
    decoded = {};
    QuadDetection& found = decoded.found;
    found.table = templateTable;
    found.id = m.pattern;
    found.confidenceQ16 = m.confidenceQ16;
    found.decisionMargin = (white - black) / (2 * kOne);
    found.blackLevel = black / kOne;
    found.whiteLevel = white / kOne;
    // Each quad corner's level: the mean of its two sides' levels.
    decoded.cornerLevelQ8[0] = (sideLevel[3] + sideLevel[0]) / 2;
    decoded.cornerLevelQ8[1] = (sideLevel[0] + sideLevel[1]) / 2;
    decoded.cornerLevelQ8[2] = (sideLevel[1] + sideLevel[2]) / 2;
    decoded.cornerLevelQ8[3] = (sideLevel[2] + sideLevel[3]) / 2;
    // Rotation block r shows the marker turned r quarter turns
    // counter-clockwise: the pattern point (x, y) lies at (y, 1 - x) of the
    // sampled square after each turn. marq's order is the pattern's
    // bottom-left (0,1), bottom-right (1,1), top-right (1,0), top-left (0,0).
    constexpr int kMarqCornerX[4] = {0, 1, 1, 0};
    constexpr int kMarqCornerY[4] = {1, 1, 0, 0};
    int* quadCornerOf = decoded.quadCornerOf;
    for (int c = 0; c < 4; ++c) {
        int u = kMarqCornerX[c], v = kMarqCornerY[c];
        for (int k = 0; k < m.rotation; ++k) {
            const int turned = v;
            v = 1 - u;
            u = turned;
        }
        quadCornerOf[c] = v == 0 ? u : 3 - u;
    }
    return true;
}

namespace {

/// The corners' mean, Q8.
fixed::PointQ8 quadCentre(const std::array<fixed::PointQ8, 4>& corners) {
    fixed::PointQ8 sum;
    for (const fixed::PointQ8& corner : corners) {
        sum.x += corner.x;
        sum.y += corner.y;
    }
    return {sum.x / 4, sum.y / 4};
}

bool insideBounds(const fixed::PointQ8& point, const std::array<fixed::PointQ8, 4>& corners) {
    std::int32_t minX = corners[0].x, maxX = corners[0].x;
    std::int32_t minY = corners[0].y, maxY = corners[0].y;
    for (const fixed::PointQ8& corner : corners) {
        minX = std::min(minX, corner.x);
        maxX = std::max(maxX, corner.x);
        minY = std::min(minY, corner.y);
        maxY = std::max(maxY, corner.y);
    }
    return point.x >= minX && point.x <= maxX && point.y >= minY && point.y <= maxY;
}

/// Two readings of one marker lie on top of each other: the centre of one is
/// inside the other's bounds. Separate markers with one id (the six faces of
/// a cube printed with one pattern, a board's repeated tiles) never are.
bool sameMarker(const QuadDetection& a, const QuadDetection& b) {
    return insideBounds(quadCentre(b.corners), a.corners) ||
           insideBounds(quadCentre(a.corners), b.corners);
}

}  // namespace

void removeDuplicates(std::vector<QuadDetection>& detections) {
    for (std::size_t i = 0; i < detections.size(); ++i) {
        for (std::size_t j = i + 1; j < detections.size();) {
            if (detections[i].table == detections[j].table &&
                detections[i].id == detections[j].id && sameMarker(detections[i], detections[j])) {
                if (detections[j].decisionMargin > detections[i].decisionMargin)
                    detections[i] = detections[j];
                detections.erase(detections.begin() + static_cast<std::ptrdiff_t>(j));
            } else {
                ++j;
            }
        }
    }
}

}  // namespace marq::track
