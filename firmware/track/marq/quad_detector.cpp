// The marq tracker's hot path. This translation unit must stay free of
// floating point: tests compile it for aarch64 with -mgeneral-regs-only.

#include "quad_detector.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cstring>
#include <utility>

#include "edge_refine.h"

namespace marq::track {
namespace {

using fixed::PointQ8;

// Moore neighbourhood, clockwise on screen (y grows downwards).
constexpr int kDirX[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDirY[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kMaxDetections = 256;
constexpr int kOne = 256;  // 1.0 in Q8

/// kNextMove[back][neighbourhood]: the contour follower's next direction,
/// the first dark neighbour clockwise after `back` (8: none), for every 3x3
/// neighbourhood (bit 3 * row + column, rows y-1..y+1, columns x-1..x+1),
/// so a step is one lookup instead of a branch per neighbour.
constexpr auto kNextMove = [] {
    std::array<std::array<std::uint8_t, 512>, 8> table{};
    for (int back = 0; back < 8; ++back) {
        for (int bits = 0; bits < 512; ++bits) {
            std::uint8_t move = 8;
            for (int i = 1; i < 8 && move == 8; ++i) {
                const int d = (back + i) & 7;
                if ((bits >> (3 * (kDirY[d] + 1) + kDirX[d] + 1)) & 1)
                    move = static_cast<std::uint8_t>(d);
            }
            table[static_cast<std::size_t>(back)][static_cast<std::size_t>(bits)] = move;
        }
    }
    return table;
}();

/// Eight pixels (lane i = pixel i) darker than t, as bit i: byte-wise
/// compare in general-purpose registers (the hot path has no vector unit
/// on every target), then the lanes' top bits gathered by one multiply.
inline std::uint8_t darkLanes(std::uint64_t pixels, int t) {
    constexpr std::uint64_t kHigh = 0x8080808080808080ULL;
    const std::uint64_t level = static_cast<std::uint64_t>(t) * 0x0101010101010101ULL;
    // High bit per lane: the low seven bits of the pixel are >= the level's.
    const std::uint64_t lowNotBelow = (pixels | kHigh) - (level & ~kHigh);
    const std::uint64_t below = ((~pixels & level) | (~(pixels ^ level) & ~lowNotBelow)) & kHigh;
    return static_cast<std::uint8_t>(((below >> 7) * 0x0102040810204080ULL) >> 56);
}

inline int load16(const std::uint8_t* bytes) {
    std::uint16_t word = 0;
    std::memcpy(&word, bytes, sizeof word);
    if constexpr (std::endian::native == std::endian::big) word = __builtin_bswap16(word);
    return word;
}

inline std::uint64_t load64(const std::uint8_t* bytes) {
    std::uint64_t word = 0;
    std::memcpy(&word, bytes, sizeof word);
    if constexpr (std::endian::native == std::endian::big) word = __builtin_bswap64(word);
    return word;
}

/// Bits [lo, hi) of a 64-bit word (bounds clamped to 0..64).
inline std::uint64_t bitRange(int lo, int hi) {
    lo = std::clamp(lo, 0, 64);
    hi = std::clamp(hi, 0, 64);
    if (lo >= hi) return 0;
    const std::uint64_t upTo = hi == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << hi) - 1;
    return upTo & ~((std::uint64_t{1} << lo) - 1);
}

inline int lumaAt(const LumaView& view, int x, int y) {
    return view.pixels[static_cast<std::ptrdiff_t>(y) * view.stride +
                       static_cast<std::ptrdiff_t>(x) * view.pixelStep];
}

/// Bilinear grey level (Q8) at a Q8 position; -1 outside the picture.
inline int bilinearQ8(const LumaView& view, std::int32_t xQ8, std::int32_t yQ8) {
    if (xQ8 < 0 || yQ8 < 0) return -1;
    const int x0 = xQ8 >> 8, y0 = yQ8 >> 8;
    if (x0 >= view.width - 1 || y0 >= view.height - 1) return -1;
    const int fx = xQ8 & 255, fy = yQ8 & 255;
    const std::uint8_t* p = view.pixels + static_cast<std::ptrdiff_t>(y0) * view.stride +
                            static_cast<std::ptrdiff_t>(x0) * view.pixelStep;
    const int top = p[0] * (kOne - fx) + p[view.pixelStep] * fx;
    const int bottom = p[view.stride] * (kOne - fx) + p[view.stride + view.pixelStep] * fx;
    return (top * (kOne - fy) + bottom * fy) >> 8;
}

inline std::int64_t cross(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by) {
    return ax * by - ay * bx;
}

/// A line through `point` (Q8) along the unit vector `dir` (Q14).
struct LineQ {
    std::int64_t px = 0, py = 0;
    std::int64_t dx = 0, dy = 0;
};

bool intersect(const LineQ& a, const LineQ& b, PointQ8& out) {
    const std::int64_t den = cross(a.dx, a.dy, b.dx, b.dy);  // Q28
    // Sides meeting at less than ~6 degrees make an ill-conditioned corner.
    if ((den < 0 ? -den : den) < (std::int64_t{1} << 28) / 10) return false;
    const std::int64_t num = cross(b.px - a.px, b.py - a.py, b.dx, b.dy);  // Q22
    const std::int64_t s = fixed::divRound(num * (1 << 14), den);          // Q8 along a
    out.x = static_cast<std::int32_t>(a.px + fixed::divRound(s * a.dx, 1 << 14));
    out.y = static_cast<std::int32_t>(a.py + fixed::divRound(s * a.dy, 1 << 14));
    return true;
}

/// Scales three moments down until they fit comfortably in 31 bits.
void shrink(std::int64_t& a, std::int64_t& b, std::int64_t& c) {
    auto mag = [](std::int64_t v) { return static_cast<std::uint64_t>(v < 0 ? -v : v); };
    const std::uint64_t largest = std::max({mag(a), mag(b), mag(c)});
    const int shift = std::max(0, fixed::bitWidth(largest) - 30);
    a >>= shift;
    b >>= shift;
    c >>= shift;
}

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

/// True when the quad's data area (from `low` to `high` of its sides, Q8)
/// is one flat grey: the spread of its levels stays below `spread` on a
/// 16 x 16 grid of nearest pixels, more than two per cell. Every code of
/// every family has at least four bits of each colour there, so the solid
/// squares and bars of clutter are spared the refinement and the decoder.
/// Stops at the first pair of samples that differ enough.
bool flatInside(const LumaView& view, const std::array<PointQ8, 4>& quad, int low, int high,
                int spread) {
    constexpr int kGrid = 16;
    std::int64_t grid[kGrid];  // Q8 of the sides, the same across and down
    for (int i = 0; i < kGrid; ++i) grid[i] = low + (high - low) * (2 * i + 1) / (2 * kGrid);
    int lo = 255, hi = 0;
    for (int j = 0; j < kGrid; ++j) {
        const std::int64_t v = grid[j];
        // Quad order: corners 0, 1, 2, 3 at (0,0), (1,0), (1,1), (0,1).
        const std::int64_t leftX = quad[0].x + (quad[3].x - quad[0].x) * v / kOne;
        const std::int64_t leftY = quad[0].y + (quad[3].y - quad[0].y) * v / kOne;
        const std::int64_t rightX = quad[1].x + (quad[2].x - quad[1].x) * v / kOne;
        const std::int64_t rightY = quad[1].y + (quad[2].y - quad[1].y) * v / kOne;
        const std::int64_t acrossX = rightX - leftX, acrossY = rightY - leftY;
        for (int i = 0; i < kGrid; ++i) {
            const std::int64_t u = grid[i];
            const auto x = static_cast<int>((leftX + acrossX * u / kOne + kOne / 2) >> 8);
            const auto y = static_cast<int>((leftY + acrossY * u / kOne + kOne / 2) >> 8);
            const int level = lumaAt(view, x, y);
            lo = std::min(lo, level);
            hi = std::max(hi, level);
            if (hi - lo >= spread) return false;
        }
    }
    return true;
}

/// Moves each corner 0.7 px (diagonally half a pixel on both sides) away
/// from the quad's centre.
void expandQuad(std::array<PointQ8, 4>& corners) {
    std::int64_t cx = 0, cy = 0;
    for (const PointQ8& c : corners) {
        cx += c.x;
        cy += c.y;
    }
    cx /= 4;
    cy /= 4;
    for (PointQ8& c : corners) {
        const std::int64_t dx = c.x - cx, dy = c.y - cy;
        const auto len =
            static_cast<std::int64_t>(fixed::isqrt(static_cast<std::uint64_t>(dx * dx + dy * dy)));
        if (len == 0) continue;
        c.x += static_cast<std::int32_t>(dx * 181 / len);  // 0.707 px in Q8
        c.y += static_cast<std::int32_t>(dy * 181 / len);
    }
}

}  // namespace

QuadDetector::QuadDetector(QuadDetectorConfig config, std::vector<CodeTable> tables,
                           TemplateMatcher templates)
    : config_(config), tables_(std::move(tables)), templates_(std::move(templates)) {
    // Row scans keep a tile's dark pixels in a 32-bit mask.
    config_.tileShift = std::clamp(config_.tileShift, 2, 5);
    globalThreshold_ = config_.fixedThreshold;
    random_ = config_.randomSeed | 1U;
    std::size_t maxCells = 0;
    for (const CodeTable& table : tables_) {
        anyReversedBorder_ = anyReversedBorder_ || table.reversedBorder;
        for (std::size_t i = 0; i < table.bitX.size(); ++i) {
            for (const int cell : {table.bitX[i], table.bitY[i]}) {
                dataLowQ8_ = std::min(dataLowQ8_, cell * kOne / table.widthAtBorder);
                dataHighQ8_ = std::max(dataHighQ8_, ((cell + 1) * kOne + table.widthAtBorder - 1) /
                                                        table.widthAtBorder);
            }
        }
        const std::size_t ring = static_cast<std::size_t>(table.widthAtBorder + 2) * 4;
        maxCells = std::max(maxCells, table.bitX.size() + 2 * ring);
    }
    sampleLevels_.resize(maxCells);
    detections_.reserve(kMaxDetections);
    seen_.reserve(kMaxDetections);
    windows_.reserve(kMaxDetections);
    chunkIndex_.resize(tables_.size());
    for (std::size_t i = 0; i < tables_.size(); ++i) buildChunkIndex(tables_[i], chunkIndex_[i]);
}

void QuadDetector::buildChunkIndex(const CodeTable& table, ChunkIndex& index) const {
    index.allowed = std::min(config_.maxBitErrors, (table.minHamming - 1) / 2);
    if (index.allowed <= 0) return;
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
}

void QuadDetector::prepare(int width, int height) {
    if (width == width_ && height == height_) return;
    width_ = width;
    height_ = height;
    seen_.clear();  // windows of another size mean nothing here
    const int tile = 1 << config_.tileShift;
    tilesX_ = (width + tile - 1) / tile;
    tilesY_ = (height + tile - 1) / tile;
    const auto tiles = static_cast<std::size_t>(tilesX_) * tilesY_;
    tileMin_.assign(tiles, 0);
    tileMax_.assign(tiles, 0);
    threshold_.assign(tiles, 0);
    spanMin_.assign(tiles, 0);
    spanMax_.assign(tiles, 0);
    darkBitsStride_ = (width + 16 + 63) / 64 * 8;
    darkBits_.assign(static_cast<std::size_t>(darkBitsStride_) * (height + 2), 0);
    visitedBits_.assign(darkBits_.size(), 0);
    columnMin_.assign(static_cast<std::size_t>(width), 0);
    columnMax_.assign(static_cast<std::size_t>(width), 0);
    // The contour follower's steps for this row length: per direction of
    // the light neighbour behind and 3x3 neighbourhood, the offset of the
    // next pixel's bit (a multiple of 64 above the move and the new
    // direction behind, 3 bits each), 0 when no neighbour is dark.
    stepTable_.assign(kNextMove.size() * kNextMove[0].size(), 0);
    const int rowBits = darkBitsStride_ * 8;
    for (std::size_t back = 0; back < kNextMove.size(); ++back) {
        for (std::size_t around = 0; around < kNextMove[back].size(); ++around) {
            const int move = kNextMove[back][around];
            if (move == 8) continue;
            const int nextBack = (move & 1) == 0 ? (move + 6) & 7 : (move + 5) & 7;
            const int offset = kDirX[move] + kDirY[move] * rowBits;
            stepTable_[(back << 9) | around] = offset * 64 + move * 8 + nextBack;
        }
    }
    const std::size_t longest = 4 * static_cast<std::size_t>(width + height) + 16;
    contourX_.resize(longest);
    contourY_.resize(longest);
}

void QuadDetector::computeTileThresholds(const LumaView& view, const Window& window) {
    const int shift = config_.tileShift;
    const int tile = 1 << shift;
    const int tx0 = window.x0 >> shift, ty0 = window.y0 >> shift;
    const int tx1 = (window.x1 + tile - 1) >> shift, ty1 = (window.y1 + tile - 1) >> shift;
    if (config_.threshold != ThresholdMode::Adaptive) {
        for (int ty = ty0; ty < ty1; ++ty) {
            const std::size_t row = static_cast<std::size_t>(ty) * tilesX_;
            std::fill(&threshold_[row + tx0], &threshold_[row + tx1],
                      static_cast<std::uint8_t>(globalThreshold_));
            std::fill(&tileMin_[row + tx0], &tileMin_[row + tx1], std::uint8_t{0});
        }
        return;
    }
    // Minimum and maximum of every tile of the window grown by one tile.
    const int gx0 = std::max(0, tx0 - 1), gx1 = std::min(tilesX_, tx1 + 1);
    const int gy0 = std::max(0, ty0 - 1), gy1 = std::min(tilesY_, ty1 + 1);
    const int px0 = gx0 * tile, px1 = std::min(width_, gx1 * tile);
    std::uint8_t* __restrict columnMin = columnMin_.data();
    std::uint8_t* __restrict columnMax = columnMax_.data();
    for (int ty = gy0; ty < gy1; ++ty) {
        // Down the tile's rows per column first (long loops, in blocks the
        // compiler turns into vector code where there is a vector unit),
        // then across each tile's columns.
        const int yBegin = ty * tile, yEnd = std::min(height_, yBegin + tile);
        for (int y = yBegin; y < yEnd; ++y) {
            const std::uint8_t* __restrict row =
                view.pixels + static_cast<std::ptrdiff_t>(y) * view.stride;
            if (y == yBegin && view.pixelStep == 1) {
                std::memcpy(columnMin + px0, row + px0, static_cast<std::size_t>(px1 - px0));
                std::memcpy(columnMax + px0, row + px0, static_cast<std::size_t>(px1 - px0));
                continue;
            }
            if (y == yBegin) {
                for (int x = px0; x < px1; ++x) {
                    columnMin[x] = columnMax[x] =
                        row[static_cast<std::ptrdiff_t>(x) * view.pixelStep];
                }
                continue;
            }
            int x = px0;
            if (view.pixelStep == 1) {
                constexpr int kBlock = 16;
                for (; x + kBlock <= px1; x += kBlock) {
                    for (int k = 0; k < kBlock; ++k) {
                        columnMin[x + k] = std::min(columnMin[x + k], row[x + k]);
                        columnMax[x + k] = std::max(columnMax[x + k], row[x + k]);
                    }
                }
            }
            for (; x < px1; ++x) {
                const std::uint8_t v = row[static_cast<std::ptrdiff_t>(x) * view.pixelStep];
                columnMin[x] = std::min(columnMin[x], v);
                columnMax[x] = std::max(columnMax[x], v);
            }
        }
        std::uint8_t* mins = &tileMin_[static_cast<std::size_t>(ty) * tilesX_];
        std::uint8_t* maxs = &tileMax_[static_cast<std::size_t>(ty) * tilesX_];
        for (int tx = gx0; tx < gx1; ++tx) {
            const int xBegin = tx * tile, xEnd = std::min(width_, xBegin + tile);
            std::uint8_t lo = 255, hi = 0;
            for (int x = xBegin; x < xEnd; ++x) {
                lo = std::min(lo, columnMin[x]);
                hi = std::max(hi, columnMax[x]);
            }
            mins[tx] = lo;
            maxs[tx] = hi;
        }
    }
    // The threshold of a tile comes from its 3x3 neighbourhood, so an edge on
    // a tile boundary sees both of its sides: across three tiles first, then
    // down three of those.
    for (int ty = gy0; ty < gy1; ++ty) {
        const std::size_t row = static_cast<std::size_t>(ty) * tilesX_;
        for (int tx = tx0; tx < tx1; ++tx) {
            const std::size_t left = row + static_cast<std::size_t>(std::max(0, tx - 1));
            const std::size_t right = row + static_cast<std::size_t>(std::min(tilesX_ - 1, tx + 1));
            spanMin_[row + tx] = std::min({tileMin_[left], tileMin_[row + tx], tileMin_[right]});
            spanMax_[row + tx] = std::max({tileMax_[left], tileMax_[row + tx], tileMax_[right]});
        }
    }
    for (int ty = ty0; ty < ty1; ++ty) {
        const std::size_t above = static_cast<std::size_t>(std::max(0, ty - 1)) * tilesX_;
        const std::size_t row = static_cast<std::size_t>(ty) * tilesX_;
        const std::size_t below = static_cast<std::size_t>(std::min(tilesY_ - 1, ty + 1)) * tilesX_;
        for (int tx = tx0; tx < tx1; ++tx) {
            const int lo =
                std::min({spanMin_[above + tx], spanMin_[row + tx], spanMin_[below + tx]});
            const int hi =
                std::max({spanMax_[above + tx], spanMax_[row + tx], spanMax_[below + tx]});
            // Flat neighbourhoods have no edge to find: nothing there is dark.
            threshold_[static_cast<std::size_t>(ty) * tilesX_ + tx] =
                hi - lo < config_.minContrast
                    ? 0
                    : static_cast<std::uint8_t>(lo + ((hi - lo) * config_.darkEighths + 4) / 8);
        }
    }
}

void QuadDetector::binarizeWindow(const LumaView& view, const Window& window) {
    const int shift = config_.tileShift;
    const bool knowsMinimum = config_.threshold == ThresholdMode::Adaptive;
    // Eight pixels per byte; a byte may reach past the window (tiles of four
    // pixels), whose pixels no one reads in this window's pass.
    const int byteBegin = window.x0 >> 3, byteEnd = (std::min(width_, window.x1) + 7) >> 3;
    for (int y = window.y0; y < std::min(height_, window.y1); ++y) {
        const std::uint8_t* row = view.pixels + static_cast<std::ptrdiff_t>(y) * view.stride;
        const std::size_t tileRow = static_cast<std::size_t>(y >> shift) * tilesX_;
        const std::uint8_t* thresholds = &threshold_[tileRow];
        const std::uint8_t* mins = &tileMin_[tileRow];
        std::uint8_t* bits = &darkBits_[static_cast<std::size_t>(y + 1) * darkBitsStride_ + 1];
        int b = byteBegin;
        if (shift >= 3 && view.pixelStep == 1) {
            // Whole bytes inside one tile each: one compare of eight pixels.
            const int wholeEnd = std::min(byteEnd, width_ >> 3);
            const int bytesPerTileShift = shift - 3;
            for (; b < wholeEnd; ++b) {
                const int tile = b >> bytesPerTileShift;
                const int t = thresholds[tile];
                // A tile whose darkest pixel is not below its threshold has no
                // dark pixel (adaptive mode knows the minimum).
                bits[b] = knowsMinimum && mins[tile] >= t ? 0 : darkLanes(load64(row + b * 8), t);
            }
        }
        for (; b < byteEnd; ++b) {
            const int x = b * 8;
            std::uint8_t byte = 0;
            for (int k = 0; k < 8 && x + k < width_; ++k) {
                byte |= static_cast<std::uint8_t>(
                    (lumaAt(view, x + k, y) < thresholds[(x + k) >> shift] ? 1 : 0) << k);
            }
            bits[b] = byte;
        }
    }
}

void QuadDetector::startPass() {
    detections_.clear();
    // A bit per pixel: clearing it costs less than the cache misses of a
    // byte per pixel while tracing.
    std::fill(visitedBits_.begin(), visitedBits_.end(), std::uint8_t{0});
}

std::span<const QuadDetection> QuadDetector::detect(const LumaView& view) {
    prepare(view.width, view.height);
    counters_ = {};
    const bool windowsFirst = config_.fullFrameInterval > 1 && !seen_.empty() &&
                              framesSinceFullPass_ + 1 < config_.fullFrameInterval;
    if (windowsFirst && searchWindows(view)) {
        ++framesSinceFullPass_;
    } else {
        startPass();
        const Window whole{0, 0, width_, height_};
        clip_ = whole;
        computeTileThresholds(view, whole);
        binarizeWindow(view, whole);
        scanWindow(view, whole);
        removeDuplicates();
        counters_.fullPass = true;
        framesSinceFullPass_ = 0;
    }
    remember();
    updateGlobalThreshold();
    return detections_;
}

bool QuadDetector::searchWindows(const LumaView& view) {
    const int tileMask = (1 << config_.tileShift) - 1;
    windows_.clear();
    for (const Seen& s : seen_) {
        const int size = std::max(s.box.x1 - s.box.x0, s.box.y1 - s.box.y0);
        const int margin = std::max(config_.roiMarginPx, size / 2);
        Window w;
        w.x0 = std::max(0, s.box.x0 - margin) & ~tileMask;
        w.y0 = std::max(0, s.box.y0 - margin) & ~tileMask;
        w.x1 = std::min(width_, ((s.box.x1 + margin) | tileMask) + 1);
        w.y1 = std::min(height_, ((s.box.y1 + margin) | tileMask) + 1);
        windows_.push_back(w);
    }
    // Overlapping windows are merged, so every pixel is searched once and a
    // marker spanning two windows is not cut by either.
    for (bool merged = true; merged;) {
        merged = false;
        for (std::size_t i = 0; i < windows_.size() && !merged; ++i) {
            for (std::size_t j = i + 1; j < windows_.size(); ++j) {
                Window& a = windows_[i];
                const Window& b = windows_[j];
                if (a.x0 > b.x1 || b.x0 > a.x1 || a.y0 > b.y1 || b.y0 > a.y1) continue;
                a = {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
                     std::max(a.y1, b.y1)};
                windows_.erase(windows_.begin() + static_cast<std::ptrdiff_t>(j));
                merged = true;
                break;
            }
        }
    }
    startPass();
    counters_.windows = static_cast<int>(windows_.size());
    for (const Window& w : windows_) {
        clip_ = w;
        computeTileThresholds(view, w);
        binarizeWindow(view, w);
        scanWindow(view, w);
    }
    removeDuplicates();
    // Every marker of the last frame must be found again, else the full pass
    // looks for it (it may have moved farther than the margin).
    for (const Seen& s : seen_) {
        bool found = false;
        for (const QuadDetection& d : detections_)
            found = found || (d.table == s.table && d.id == s.id);
        if (!found) return false;
    }
    return true;
}

void QuadDetector::remember() {
    seen_.clear();
    for (const QuadDetection& d : detections_) {
        Seen s;
        s.table = d.table;
        s.id = d.id;
        s.box = {INT32_MAX, INT32_MAX, INT32_MIN, INT32_MIN};
        for (const PointQ8& c : d.corners) {
            s.box.x0 = std::min(s.box.x0, c.x >> 8);
            s.box.y0 = std::min(s.box.y0, c.y >> 8);
            s.box.x1 = std::max(s.box.x1, (c.x >> 8) + 1);
            s.box.y1 = std::max(s.box.y1, (c.y >> 8) + 1);
        }
        seen_.push_back(s);
    }
}

void QuadDetector::updateGlobalThreshold() {
    if (config_.threshold == ThresholdMode::Fixed) {
        globalThreshold_ = config_.fixedThreshold;
    } else if (config_.threshold == ThresholdMode::Automatic) {
        if (!detections_.empty()) {
            // The thesis' heuristic: the grey level halfway between the last
            // marker's black and white pixels.
            const QuadDetection& d = detections_.front();
            globalThreshold_ = (d.blackLevel + d.whiteLevel + 1) / 2;
        } else {
            // Lost: try a random threshold per frame until a marker shows up.
            random_ = random_ * 1664525U + 1013904223U;
            globalThreshold_ = 40 + static_cast<int>((random_ >> 24) % 176U);
        }
    }
}

void QuadDetector::scanWindow(const LumaView& view, const Window& window) {
    const int yBegin = std::max(1, window.y0), yEnd = std::min(height_ - 1, window.y1);
    const int xBegin = std::max(1, window.x0), xLimit = std::min(width_ - 1, window.x1);
    if (xBegin >= xLimit) return;
    // Bit positions in darkBits_ rows (pixel x at bit x + 8).
    const int darkBegin = window.x0 + 8, startBegin = xBegin + 8, end = xLimit + 8;
    for (int y = yBegin; y < yEnd; ++y) {
        const std::uint8_t* bitRow = &darkBits_[static_cast<std::size_t>(y + 1) * darkBitsStride_];
        const std::uint8_t* visitedRow =
            &visitedBits_[static_cast<std::size_t>(y + 1) * darkBitsStride_];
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
                const int length = traceContour(x, y);
                starts &= ~load64(visitedWord);
                if (length <= 0) continue;
                std::array<PointQ8, 4> corners;
                if (!fitQuad(length, corners)) continue;
                ++counters_.quads;
                // (A template pattern may be dark all over.)
                if (templates_.empty() && !tables_.empty() &&
                    flatInside(view, corners, dataLowQ8_, dataHighQ8_, config_.minContrast / 4))
                    continue;
                // The contour runs through the outermost dark pixels; the
                // edge is about half a pixel further out. Start there and
                // refine once; a marker the decoder reads is refined again,
                // centred on this fit and at its own grey levels
                // (decodeQuad), so the many quads of clutter pay one pass.
                expandQuad(corners);
                refineCorners(view, corners);
                if (!decodeQuad(view, corners) && !templates_.empty()) matchTemplate(view, corners);
            }
        }
    }
}

void QuadDetector::removeDuplicates() {
    // The same marker can be reached twice (e.g. through its outer edge and a
    // cut in it); keep the more confident reading.
    for (std::size_t i = 0; i < detections_.size(); ++i) {
        for (std::size_t j = i + 1; j < detections_.size();) {
            if (detections_[i].table == detections_[j].table &&
                detections_[i].id == detections_[j].id) {
                if (detections_[j].decisionMargin > detections_[i].decisionMargin)
                    detections_[i] = detections_[j];
                detections_.erase(detections_.begin() + static_cast<std::ptrdiff_t>(j));
            } else {
                ++j;
            }
        }
    }
}

/// Traces the 8-connected boundary through (startX, startY), whose left
/// neighbour is light, marking it visited. Returns the number of contour
/// points for a closed contour of an outer boundary (or of a hole, when a
/// reversed-border family is configured), negative or zero otherwise.
int QuadDetector::traceContour(int startX, int startY) {
    ++counters_.contours;
    clipped_ = false;
    auto isDark = [&](int x, int y) {
        if (x < clip_.x0 || y < clip_.y0 || x >= clip_.x1 || y >= clip_.y1) {
            // Outside a region-of-interest window but inside the picture.
            clipped_ = clipped_ || (x >= 0 && y >= 0 && x < width_ && y < height_);
            return false;
        }
        return ((darkBits_[bitByteOf(x, y)] >> ((x + 8) & 7)) & 1) != 0;
    };
    const int capacity = static_cast<int>(contourX_.size()) - 1;
    const std::uint8_t* dark = darkBits_.data();
    const std::uint8_t* visited = visitedBits_.data();
    const std::int32_t* steps = stepTable_.data();
    const std::ptrdiff_t rowBytes = darkBitsStride_;
    const std::ptrdiff_t rowBits = rowBytes * 8;
    // The pixel as a bit position in darkBits_ rows, so that a step is one
    // add of the table entry's offset (see stepTable_).
    auto bitOf = [rowBits](int px, int py) {
        return static_cast<std::ptrdiff_t>(py + 1) * rowBits + px + 8;
    };
    int length = 0;
    int x = startX, y = startY;
    std::ptrdiff_t bit = bitOf(x, y);
    const std::ptrdiff_t startBit = bit;
    int back = 4;  // the light neighbour to the west
    int firstMove = -1;
    std::int64_t twiceArea = 0;
    std::int64_t farthest = 0;  // squared distance from the start (fitQuad's first vertex)
    int farthestIndex = 0;
    bool closed = false;
    contourX_[length] = static_cast<std::int16_t>(x);
    contourY_[length] = static_cast<std::int16_t>(y);
    ++length;
    // Away from the clip rectangle's edge the neighbourhood is read without
    // bounds checks (x0 < x < x1 - 1, same for y).
    const auto innerWidth = static_cast<unsigned>(std::max(0, clip_.x1 - clip_.x0 - 2));
    const auto innerHeight = static_cast<unsigned>(std::max(0, clip_.y1 - clip_.y0 - 2));
    while (length < capacity) {
        int move = -1;
        int nextBack = 0;
        std::ptrdiff_t nextBit = 0;
        if (static_cast<unsigned>(x - clip_.x0 - 1) < innerWidth &&
            static_cast<unsigned>(y - clip_.y0 - 1) < innerHeight) {
            // Columns x-1..x+1 are bits bit-1..bit+1: within two bytes of
            // each row.
            const std::uint8_t* above = dark + ((bit - 1) >> 3) - rowBytes;
            const int offset = static_cast<int>((bit - 1) & 7);
            auto three = [offset](const std::uint8_t* p) { return (load16(p) >> offset) & 7; };
            const int around =
                three(above) | three(above + rowBytes) << 3 | three(above + 2 * rowBytes) << 6;
            const std::int32_t step = steps[(back << 9) | around];
            if (step != 0) {
                move = (step >> 3) & 7;
                nextBack = step & 7;
                nextBit = bit + (step >> 6);
            }
        } else {
            for (int i = 1; i < 8; ++i) {
                const int d = (back + i) & 7;
                if (isDark(x + kDirX[d], y + kDirY[d])) {
                    move = d;
                    break;
                }
            }
            if (move >= 0) {
                nextBack = (move & 1) == 0 ? (move + 6) & 7 : (move + 5) & 7;
                nextBit = bitOf(x + kDirX[move], y + kDirY[move]);
            }
        }
        if (move < 0) break;  // a lone pixel
        if (bit == startBit && move == firstMove) {
            closed = true;
            --length;  // the start point was stored again on arrival
            break;
        }
        if (firstMove < 0) firstMove = move;
        back = nextBack;
        // A boundary traced before in this frame (a long or rejected one, met
        // from another start) is not traced again: keeps the work linear in
        // the number of boundary pixels.
        if ((visited[nextBit >> 3] >> (nextBit & 7)) & 1) break;
        const int nx = x + kDirX[move], ny = y + kDirY[move];
        twiceArea += static_cast<std::int64_t>(x) * ny - static_cast<std::int64_t>(nx) * y;
        x = nx;
        y = ny;
        bit = nextBit;
        const std::int64_t fromStartX = x - startX, fromStartY = y - startY;
        const std::int64_t distance = fromStartX * fromStartX + fromStartY * fromStartY;
        if (distance > farthest) {
            farthest = distance;
            farthestIndex = length;
        }
        contourX_[length] = static_cast<std::int16_t>(x);
        contourY_[length] = static_cast<std::int16_t>(y);
        ++length;
    }
    farthestFromStart_ = farthestIndex;
    for (int i = 0; i < length; ++i)
        visitedBits_[bitByteOf(contourX_[i], contourY_[i])] |=
            static_cast<std::uint8_t>(1 << ((contourX_[i] + 8) & 7));
    if (!closed || clipped_ || length < config_.minPerimeterPx) return 0;
    // Outer boundaries run clockwise on screen (positive area), holes the other way.
    if (twiceArea > 0) return length;
    if (!anyReversedBorder_) return 0;
    // A light square inside a dark ring (reversed borders): walk it clockwise.
    farthestFromStart_ = -1;  // the start is no longer point 0
    std::reverse(contourX_.begin(), contourX_.begin() + length);
    std::reverse(contourY_.begin(), contourY_.begin() + length);
    return length;
}

/// The thesis' farthest-point corner search on the contour, then checks that
/// the four arcs between the corners are straight and the quad is convex and
/// not too thin.
bool QuadDetector::fitQuad(int length, std::array<PointQ8, 4>& corners) const {
    const std::int16_t* cx = contourX_.data();
    const std::int16_t* cy = contourY_.data();
    auto farthestFrom = [&](int from) {
        int best = from;
        std::int64_t bestD = -1;
        for (int i = 0; i < length; ++i) {
            const std::int64_t dx = cx[i] - cx[from], dy = cy[i] - cy[from];
            const std::int64_t d = dx * dx + dy * dy;
            if (d > bestD) {
                bestD = d;
                best = i;
            }
        }
        return best;
    };
    const int a = farthestFromStart_ >= 0 ? farthestFromStart_ : farthestFrom(0);
    const int b = farthestFrom(a);
    if (a == b) return false;
    // Farthest from the diagonal a-b on each of the two arcs.
    // The arc from `from` up to `to` (excluded) as at most two runs of
    // indices, so the loops over it need no wrap-around test per point.
    struct Arc {
        int begin[2], end[2];
    };
    auto arcOf = [length](int from, int to) {
        if (from <= to) return Arc{{from, 0}, {to, 0}};
        return Arc{{from, 0}, {length, to}};
    };
    auto farthestFromChord = [&](int from, int to) {
        const std::int64_t ux = cx[to] - cx[from], uy = cy[to] - cy[from];
        const std::int64_t fx = cx[from], fy = cy[from];
        int best = -1;
        std::int64_t bestD = -1;
        const Arc arc = arcOf(from, to);
        for (int run = 0; run < 2; ++run) {
            for (int i = arc.begin[run]; i < arc.end[run]; ++i) {
                std::int64_t d = cross(cx[i] - fx, cy[i] - fy, ux, uy);
                d = d < 0 ? -d : d;
                if (d > bestD) {
                    bestD = d;
                    best = i;
                }
            }
        }
        return best;
    };
    // b is a vertex too, but not necessarily opposite a (long thin views).
    // The other vertices split the arcs a-b and b-a where they bow most
    // (Douglas-Peucker), as long as the bow exceeds the straightness
    // allowance; a quad has exactly four.
    auto bows = [&](int from, int to, int at) {
        const std::int64_t ux = cx[to] - cx[from], uy = cy[to] - cy[from];
        const std::int64_t len2 = ux * ux + uy * uy;
        const std::int64_t limit = len2 >= 324 ? len2 * len2 : 4 * 81 * len2;  // x81
        const std::int64_t e = cross(cx[at] - cx[from], cy[at] - cy[from], ux, uy);
        return e * e * 81 > limit;
    };
    // Douglas-Peucker may split a side that is parallel to its chord (a and
    // b adjacent on a parallelogram: every point of the opposite side is
    // equally far) at an arbitrary point; such vertices are merged below.
    constexpr int kMaxVertices = 8;
    int index[kMaxVertices];
    int count = 0;
    // No point of the arc from-to bows from its chord.
    auto straight = [&](int from, int to) {
        const std::int64_t ux = cx[to] - cx[from], uy = cy[to] - cy[from];
        const std::int64_t len2 = ux * ux + uy * uy;
        const std::int64_t limit = len2 >= 324 ? len2 * len2 : 4 * 81 * len2;  // x81
        const std::int64_t fx = cx[from], fy = cy[from];
        const Arc arc = arcOf(from, to);
        for (int run = 0; run < 2; ++run) {
            for (int i = arc.begin[run]; i < arc.end[run]; ++i) {
                const std::int64_t e = cross(cx[i] - fx, cy[i] - fy, ux, uy);
                if (e * e * 81 > limit) return false;
            }
        }
        return true;
    };
    // m: the arc's farthest point when already known (-2: not yet).
    auto split = [&](auto& self, int from, int to, int m) -> bool {
        if (m == -2) m = farthestFromChord(from, to);
        if (m < 0 || m == from || !bows(from, to, m)) return true;
        if (!self(self, from, m, -2) || count >= kMaxVertices) return false;
        index[count++] = m;
        return self(self, m, to, -2);
    };
    const int c = farthestFromChord(a, b), d = farthestFromChord(b, a);
    // Most quads: a and b are opposite corners, c and d the other two, and
    // the four arcs between them are straight, which is where
    // Douglas-Peucker would stop too; the sides' straightness is then known.
    bool sidesStraight = c >= 0 && d >= 0 && bows(a, b, c) && bows(b, a, d) && straight(a, c) &&
                         straight(c, b) && straight(b, d) && straight(d, a);
    if (sidesStraight) {
        index[count++] = a;
        index[count++] = c;
        index[count++] = b;
        index[count++] = d;
    } else {
        index[count++] = a;
        if (!split(split, a, b, c) || count >= kMaxVertices) return false;
        index[count++] = b;
        if (!split(split, b, a, d)) return false;
    }
    // Drop the vertex that bows least from the chord of its neighbours while
    // it is within the straightness allowance.
    while (count > 4) {
        int weakest = -1;
        std::int64_t weakestBow = INT64_MAX;
        for (int k = 0; k < count; ++k) {
            const int prev = index[(k + count - 1) % count], next = index[(k + 1) % count];
            if (bows(prev, next, index[k])) continue;
            const std::int64_t ux = cx[next] - cx[prev], uy = cy[next] - cy[prev];
            const std::int64_t len2 = std::max<std::int64_t>(1, ux * ux + uy * uy);
            const std::int64_t e = cross(cx[index[k]] - cx[prev], cy[index[k]] - cy[prev], ux, uy);
            const std::int64_t bow = e * e / len2;  // squared distance, px^2
            if (bow < weakestBow) {
                weakestBow = bow;
                weakest = k;
            }
        }
        if (weakest < 0) return false;
        for (int k = weakest; k + 1 < count; ++k) index[k] = index[k + 1];
        --count;
    }
    if (count != 4) return false;
    // Each arc must be straight: no point farther from its chord than
    // max(2 px, chord / 9): lens distortion bows long sides.
    for (int k = 0; k < 4; ++k) {
        const int from = index[k], to = index[(k + 1) & 3];
        const std::int64_t ux = cx[to] - cx[from], uy = cy[to] - cy[from];
        if (ux * ux + uy * uy < 9) return false;  // sides of at least 3 px
        if ((to - from + length) % length < 2) return false;
        if (!sidesStraight && !straight(from, to)) return false;
    }
    std::int64_t longest = 0, shortest = INT64_MAX;
    for (int k = 0; k < 4; ++k) {
        const int p = index[k], q = index[(k + 1) & 3], r = index[(k + 2) & 3];
        const std::int64_t e1x = cx[q] - cx[p], e1y = cy[q] - cy[p];
        const std::int64_t e2x = cx[r] - cx[q], e2y = cy[r] - cy[q];
        if (cross(e1x, e1y, e2x, e2y) <= 0) return false;  // convex, clockwise
        longest = std::max(longest, e1x * e1x + e1y * e1y);
        shortest = std::min(shortest, e1x * e1x + e1y * e1y);
    }
    // Steep views foreshorten a side to about a third; 1:8 leaves margin.
    if (shortest * 64 < longest) return false;
    for (int k = 0; k < 4; ++k) corners[k] = {cx[index[k]] * kOne, cy[index[k]] * kOne};
    return true;
}

/// Edge fitting: the grey-level midpoint crossing is found along the normal
/// of each side at several places, a line is fitted through the crossings
/// (principal axis of their moments), and neighbouring lines are intersected.
bool QuadDetector::refineCorners(const LumaView& view, std::array<PointQ8, 4>& corners,
                                 const int* cornerLevelQ8) const {
    constexpr int kProfile = 9;  // samples across the edge
    // One profile across a side, kept until the side's levels are known.
    struct EdgeProfile {
        int levelQ8[kProfile];
        std::int64_t firstQ8, stepQ8;  // along the outward normal, 0 = the estimate
        std::int64_t baseX, baseY;     // Q8, where the normal meets the side
        int ownMidQ8, cornerMidQ8;
    };
    LineQ lines[4];
    std::int64_t sideLength[4];  // Q8
    for (int side = 0; side < 4; ++side) {
        const PointQ8 a = corners[side], b = corners[(side + 1) & 3];
        const std::int64_t dx = b.x - a.x, dy = b.y - a.y;
        const auto len = static_cast<std::int64_t>(
            fixed::isqrt(static_cast<std::uint64_t>(dx * dx + dy * dy)));  // Q8
        if (len < 3 * kOne) return false;
        sideLength[side] = len;
        const std::int64_t ux = dx * (1 << 14) / len, uy = dy * (1 << 14) / len;  // Q14
        const std::int64_t nx = uy, ny = -ux;  // outward for a clockwise quad
        // Reach about 0.7 cell across the edge (a border cell is 1/8..1/6 of
        // the marker), at least a pixel, at most four. Measured across the
        // side (to the nearer opposite corner), since a tilted marker's cells
        // are foreshortened there.
        std::int64_t across = len;
        for (int k = 2; k < 4; ++k) {
            const PointQ8 o = corners[(side + k) & 3];
            std::int64_t distance = cross(o.x - a.x, o.y - a.y, dx, dy) / len;
            distance = distance < 0 ? -distance : distance;
            across = std::min(across, distance);
        }
        const std::int64_t baseReach = std::clamp<std::int64_t>(across * 3 / 32, kOne, 4 * kOne);
        // A blurred edge is a ramp wider than a sharp one's profile: while
        // the profile is still rising at one of its ends, it is widened (up
        // to two cells, 12 px) so that its mid level is the ramp's middle.
        const std::int64_t widest =
            std::max(baseReach, std::min<std::int64_t>(across / 4, 12 * kOne));
        const int along = static_cast<int>(std::clamp<std::int64_t>(len / (2 * kOne), 3, 16));
        std::int64_t n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
        EdgeProfile profiles[EdgeLevels::kMaxProfiles];
        int keptCount = 0;
        EdgeLevels levels;
        for (int j = 0; j < along; ++j) {
            // Positions from 15 % to 85 % of the side, away from the corners.
            const std::int64_t t = len * 15 / 100 + (len * 70 / 100) * j / (along - 1);  // Q8
            const std::int64_t baseX = a.x + t * ux / (1 << 14);
            const std::int64_t baseY = a.y + t * uy / (1 << 14);
            int profile[kProfile];
            std::int64_t innerReach = baseReach, outerReach = baseReach;
            std::int64_t step = 0;
            bool inside = true;
            for (;;) {
                step = (innerReach + outerReach) / (kProfile - 1);
                for (int k = 0; k < kProfile && inside; ++k) {
                    const std::int64_t s = -innerReach + step * k;
                    profile[k] =
                        bilinearQ8(view, static_cast<std::int32_t>(baseX + s * nx / (1 << 14)),
                                   static_cast<std::int32_t>(baseY + s * ny / (1 << 14)));
                    inside = profile[k] >= 0;
                }
                if (!inside) break;
                // An end still rises when its last step is more than 1/12 of
                // the rise and 4 grey levels: a linear ramp (a box blur) wider
                // than the profile rises by 1/8 per step, sensor noise on a
                // plateau by less.
                const int rise = profile[kProfile - 1] - profile[0];
                const int innerStep = profile[1] - profile[0];
                const int outerStep = profile[kProfile - 1] - profile[kProfile - 2];
                const int slack = baseReach >= 2 * kOne ? 12 : 8;  // tiny: 1/8 as before
                const bool innerRising = innerStep * slack >= rise && innerStep >= 4 * kOne;
                const bool outerRising = outerStep * slack >= rise && outerStep >= 4 * kOne;
                const bool innerDone = !innerRising || innerReach >= widest;
                const bool outerDone = !outerRising || outerReach >= widest;
                if (rise <= 0 || (innerDone && outerDone)) {
                    break;
                }
                if (innerRising) innerReach = std::min(widest, innerReach * 2);
                if (outerRising) outerReach = std::min(widest, outerReach * 2);
            }
            if (!inside) continue;
            // The levels are the profile's extremes, not its ends: on a
            // foreshortened side the inner end may fall on a white cell.
            int darkest = profile[0], lightest = profile[0];
            for (int k = 1; k < kProfile; ++k) {
                darkest = std::min(darkest, profile[k]);
                lightest = std::max(lightest, profile[k]);
            }
            if (lightest - darkest < config_.minContrast * kOne / 2) continue;
            EdgeProfile& kept = profiles[keptCount++];
            std::copy(profile, profile + kProfile, kept.levelQ8);
            kept.firstQ8 = -innerReach;
            kept.stepQ8 = step;
            kept.baseX = baseX;
            kept.baseY = baseY;
            kept.ownMidQ8 = (darkest + lightest) / 2;
            kept.cornerMidQ8 =
                cornerLevelQ8 == nullptr
                    ? kept.ownMidQ8
                    : static_cast<int>(cornerLevelQ8[side] +
                                       (cornerLevelQ8[(side + 1) & 3] - cornerLevelQ8[side]) * t /
                                           len);
            if (cornerLevelQ8 != nullptr) levels.addProfile(profile, kProfile);
        }
        // The edge is the crossing of the mid level, dark inside to light
        // outside, nearest the current estimate. Before decoding, each
        // profile's own; after, the marker's (per corner, following a
        // gradient across it), moved to the middle of the side's own
        // plateaus (EdgeLevels: the decoded cell levels are blurred too)
        // where the edge is a ramp wider than the first profile and 8 px,
        // i.e. most profiles were widened that far; a sharp edge's decoded
        // levels are better than plateaus a few samples wide.
        const std::int64_t blurredSpan = std::max<std::int64_t>(2 * baseReach, 8 * kOne);
        int widened = 0;
        for (int i = 0; i < keptCount; ++i)
            widened += profiles[i].stepQ8 * (kProfile - 1) > blurredSpan ? 1 : 0;
        int offsetQ8 = 0;
        int darkQ8 = 0, lightQ8 = 0;
        if (cornerLevelQ8 != nullptr && widened * 2 > keptCount && levels.levels(darkQ8, lightQ8)) {
            std::int64_t cornerMidSum = 0;
            for (int i = 0; i < keptCount; ++i) cornerMidSum += profiles[i].cornerMidQ8;
            offsetQ8 = (darkQ8 + lightQ8) / 2 - static_cast<int>(cornerMidSum / keptCount);
        }
        for (int i = 0; i < keptCount; ++i) {
            const EdgeProfile& e = profiles[i];
            const int mid = cornerLevelQ8 == nullptr ? e.ownMidQ8 : e.cornerMidQ8 + offsetQ8;
            std::int64_t bestS = 0;
            if (!nearestCrossing(e.levelQ8, kProfile, e.firstQ8, e.stepQ8, mid, bestS)) continue;
            const std::int64_t px = e.baseX + bestS * nx / (1 << 14) - a.x;
            const std::int64_t py = e.baseY + bestS * ny / (1 << 14) - a.y;
            ++n;
            sx += px;
            sy += py;
            sxx += px * px;
            sxy += px * py;
            syy += py * py;
        }
        if (n < 3) return false;
        std::int64_t cxx = n * sxx - sx * sx, cxy = n * sxy - sx * sy, cyy = n * syy - sy * sy;
        shrink(cxx, cxy, cyy);
        // Principal axis of the 2x2 scatter matrix.
        const std::int64_t half = (cxx - cyy) / 2;
        const auto root = static_cast<std::int64_t>(
            fixed::isqrt(static_cast<std::uint64_t>(half * half + cxy * cxy)));
        const std::int64_t lambda = (cxx + cyy) / 2 + root;
        std::int64_t vx = cxy, vy = lambda - cxx;
        if (cxx >= cyy) {
            vx = lambda - cyy;
            vy = cxy;
        }
        std::int64_t unused = 0;
        shrink(vx, vy, unused);
        const auto vlen =
            static_cast<std::int64_t>(fixed::isqrt(static_cast<std::uint64_t>(vx * vx + vy * vy)));
        if (vlen == 0) return false;
        LineQ& line = lines[side];
        line.dx = vx * (1 << 14) / vlen;
        line.dy = vy * (1 << 14) / vlen;
        if (line.dx * ux + line.dy * uy < 0) {  // keep the side's direction
            line.dx = -line.dx;
            line.dy = -line.dy;
        }
        line.px = a.x + fixed::divRound(sx, n);
        line.py = a.y + fixed::divRound(sy, n);
    }
    std::array<PointQ8, 4> refined;
    for (int k = 0; k < 4; ++k) {
        if (!intersect(lines[(k + 3) & 3], lines[k], refined[k])) return false;
        // A refined corner far from the contour's corner means a line fitted
        // to something else (an occluder, a neighbouring edge).
        // Acute corners of steeply tilted markers are blunted in the contour,
        // so the allowance grows with the marker.
        const std::int64_t ex = refined[k].x - corners[k].x, ey = refined[k].y - corners[k].y;
        const std::int64_t longer = std::max(sideLength[k], sideLength[(k + 3) & 3]);
        const std::int64_t allowed = std::max<std::int64_t>(3 * kOne, longer / 6);
        if (ex * ex + ey * ey > allowed * allowed) return false;
    }
    corners = refined;
    return true;
}

bool QuadDetector::decodeQuad(const LumaView& view, std::array<PointQ8, 4>& corners) {
    HomographyQ H{};
    if (!squareToQuad(corners, H)) return false;
    for (int tableIndex = 0; tableIndex < static_cast<int>(tables_.size()); ++tableIndex) {
        const CodeTable& table = tables_[tableIndex];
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
                    sampleLevels_[ringSamples++] = dark ? -level - 1 : level;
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
            if (lightMean - darkMean < config_.minContrast * kOne / 2) return false;
            thresholdAt[q] = (darkMean + lightMean) / 2;
            black += darkMean / 4;
            white += lightMean / 4;
        }
        // The border must read as a border (a quarter of it may be damaged).
        int wrongRing = 0;
        for (int i = 0; i < ringSamples; ++i) {
            const int stored = sampleLevels_[i];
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
        ++counters_.decoded;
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
        const ChunkIndex& chunked = chunkIndex_[static_cast<std::size_t>(tableIndex)];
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
        if (static_cast<int>(detections_.size()) >= kMaxDetections) return false;
        QuadDetection found;
        found.table = tableIndex;
        found.id = bestId;
        found.bitErrors = bestErrors;
        found.decisionMargin = static_cast<int>(std::min(whiteBits ? whiteMargin / whiteBits : 0,
                                                         blackBits ? blackMargin / blackBits : 0) /
                                                kOne);
        found.blackLevel = black / kOne;
        found.whiteLevel = white / kOne;
        const int cornerLevel[4] = {thresholdAt[0], thresholdAt[1], thresholdAt[3], thresholdAt[2]};
        // Marker corner (u, v) of the decoded marker sits at the quad's
        // corner R^k(u, v), R(u, v) = (1 - v, u); quad corners are (0,0),
        // (1,0), (1,1), (0,1). marq's order is (0,1) (1,1) (1,0) (0,0).
        constexpr int kMarqCornerU[4] = {0, 1, 1, 0};
        constexpr int kMarqCornerV[4] = {1, 1, 0, 0};
        int quadCornerOf[4];
        for (int c = 0; c < 4; ++c) {
            int u = kMarqCornerU[c], v = kMarqCornerV[c];
            for (int k = 0; k < bestRotation; ++k) {
                const int turned = 1 - v;
                v = u;
                u = turned;
            }
            quadCornerOf[c] = v == 0 ? u : 3 - u;
        }
        addDetection(view, found, corners, cornerLevel, quadCornerOf);
        return true;
    }
    return false;
}

void QuadDetector::addDetection(const LumaView& view, QuadDetection& found,
                                std::array<PointQ8, 4>& corners, const int* cornerLevelQ8,
                                const int* quadCornerOf) {
    // Once the marker's black and white are known, its edges are where
    // the grey is halfway between them: exact for a blurred edge too,
    // whose ramp may be wider than any profile's plateaus.
    // (Per corner of the quad, so a gradient across the marker is followed.)
    std::array<PointQ8, 4> refined = corners;
    for (int pass = 0; pass < 2 && refineCorners(view, refined, cornerLevelQ8); ++pass)
        corners = refined;
    for (int c = 0; c < 4; ++c) found.corners[c] = corners[quadCornerOf[c]];
    detections_.push_back(found);
}

bool QuadDetector::matchTemplate(const LumaView& view, std::array<PointQ8, 4>& corners) {
    if (static_cast<int>(detections_.size()) >= kMaxDetections) return false;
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
        if (lightMean - darkMean < config_.minContrast * kOne / 2) return false;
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
    ++counters_.decoded;
    const TemplateMatcher::Match m = templates_.match(sample);
    if (m.pattern < 0) return false;
    QuadDetection found;
    found.table = static_cast<int>(tables_.size());
    found.id = m.pattern;
    found.confidenceQ16 = m.confidenceQ16;
    found.decisionMargin = (white - black) / (2 * kOne);
    found.blackLevel = black / kOne;
    found.whiteLevel = white / kOne;
    // Each quad corner's level: the mean of its two sides' levels.
    const int cornerLevel[4] = {
        (sideLevel[3] + sideLevel[0]) / 2, (sideLevel[0] + sideLevel[1]) / 2,
        (sideLevel[1] + sideLevel[2]) / 2, (sideLevel[2] + sideLevel[3]) / 2};
    // Rotation block r shows the marker turned r quarter turns
    // counter-clockwise: the pattern point (x, y) lies at (y, 1 - x) of the
    // sampled square after each turn. marq's order is the pattern's
    // bottom-left (0,1), bottom-right (1,1), top-right (1,0), top-left (0,0).
    constexpr int kMarqCornerX[4] = {0, 1, 1, 0};
    constexpr int kMarqCornerY[4] = {1, 1, 0, 0};
    int quadCornerOf[4];
    for (int c = 0; c < 4; ++c) {
        int u = kMarqCornerX[c], v = kMarqCornerY[c];
        for (int k = 0; k < m.rotation; ++k) {
            const int turned = v;
            v = 1 - u;
            u = turned;
        }
        quadCornerOf[c] = v == 0 ? u : 3 - u;
    }
    addDetection(view, found, corners, cornerLevel, quadCornerOf);
    return true;
}

}  // namespace marq::track
