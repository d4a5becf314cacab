// Integer only: tests compile this file for aarch64 with -mgeneral-regs-only.

#include "threshold.h"

#include <algorithm>
#include <cstring>

#include "luma_sampling.h"

namespace marq::track {
namespace {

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

}  // namespace

void computeTileThresholds(const LumaView& view, const PixelWindow& window,
                           const ThresholdParams& params, DetectorScratch& scratch) {
    const int shift = params.tileShift;
    const int tile = 1 << shift;
    const int tx0 = window.x0 >> shift, ty0 = window.y0 >> shift;
    const int tx1 = (window.x1 + tile - 1) >> shift, ty1 = (window.y1 + tile - 1) >> shift;
    if (params.mode != ThresholdMode::Adaptive) {
        for (int ty = ty0; ty < ty1; ++ty) {
            const std::size_t row = static_cast<std::size_t>(ty) * scratch.tilesX;
            std::fill(&scratch.threshold[row + tx0], &scratch.threshold[row + tx1],
                      static_cast<std::uint8_t>(params.globalThreshold));
            std::fill(&scratch.tileMin[row + tx0], &scratch.tileMin[row + tx1], std::uint8_t{0});
        }
        return;
    }
    // Minimum and maximum of every tile of the window grown by one tile.
    const int gx0 = std::max(0, tx0 - 1), gx1 = std::min(scratch.tilesX, tx1 + 1);
    const int gy0 = std::max(0, ty0 - 1), gy1 = std::min(scratch.tilesY, ty1 + 1);
    const int px0 = gx0 * tile, px1 = std::min(scratch.width, gx1 * tile);
    std::uint8_t* __restrict columnMin = scratch.columnMin.data();
    std::uint8_t* __restrict columnMax = scratch.columnMax.data();
    for (int ty = gy0; ty < gy1; ++ty) {
        // Down the tile's rows per column first (long loops, in blocks the
        // compiler turns into vector code where there is a vector unit),
        // then across each tile's columns.
        const int yBegin = ty * tile, yEnd = std::min(scratch.height, yBegin + tile);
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
        std::uint8_t* mins = &scratch.tileMin[static_cast<std::size_t>(ty) * scratch.tilesX];
        std::uint8_t* maxs = &scratch.tileMax[static_cast<std::size_t>(ty) * scratch.tilesX];
        for (int tx = gx0; tx < gx1; ++tx) {
            const int xBegin = tx * tile, xEnd = std::min(scratch.width, xBegin + tile);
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
        const std::size_t row = static_cast<std::size_t>(ty) * scratch.tilesX;
        for (int tx = tx0; tx < tx1; ++tx) {
            const std::size_t left = row + static_cast<std::size_t>(std::max(0, tx - 1));
            const std::size_t right =
                row + static_cast<std::size_t>(std::min(scratch.tilesX - 1, tx + 1));
            scratch.spanMin[row + tx] = std::min(
                {scratch.tileMin[left], scratch.tileMin[row + tx], scratch.tileMin[right]});
            scratch.spanMax[row + tx] = std::max(
                {scratch.tileMax[left], scratch.tileMax[row + tx], scratch.tileMax[right]});
        }
    }
    for (int ty = ty0; ty < ty1; ++ty) {
        const std::size_t above = static_cast<std::size_t>(std::max(0, ty - 1)) * scratch.tilesX;
        const std::size_t row = static_cast<std::size_t>(ty) * scratch.tilesX;
        const std::size_t below =
            static_cast<std::size_t>(std::min(scratch.tilesY - 1, ty + 1)) * scratch.tilesX;
        for (int tx = tx0; tx < tx1; ++tx) {
            const int lo = std::min({scratch.spanMin[above + tx], scratch.spanMin[row + tx],
                                     scratch.spanMin[below + tx]});
            const int hi = std::max({scratch.spanMax[above + tx], scratch.spanMax[row + tx],
                                     scratch.spanMax[below + tx]});
            // Flat neighbourhoods have no edge to find: nothing there is dark.
            scratch.threshold[static_cast<std::size_t>(ty) * scratch.tilesX + tx] =
                hi - lo < params.minContrast
                    ? 0
                    : static_cast<std::uint8_t>(lo + ((hi - lo) * params.darkEighths + 4) / 8);
        }
    }
}

void binarizeWindow(const LumaView& view, const PixelWindow& window, const ThresholdParams& params,
                    DetectorScratch& scratch) {
    const int shift = params.tileShift;
    const bool knowsMinimum = params.mode == ThresholdMode::Adaptive;
    // Eight pixels per byte; a byte may reach past the window (tiles of four
    // pixels), whose pixels no one reads in this window's pass.
    const int byteBegin = window.x0 >> 3, byteEnd = (std::min(scratch.width, window.x1) + 7) >> 3;
    for (int y = window.y0; y < std::min(scratch.height, window.y1); ++y) {
        const std::uint8_t* row = view.pixels + static_cast<std::ptrdiff_t>(y) * view.stride;
        const std::size_t tileRow = static_cast<std::size_t>(y >> shift) * scratch.tilesX;
        const std::uint8_t* thresholds = &scratch.threshold[tileRow];
        const std::uint8_t* mins = &scratch.tileMin[tileRow];
        std::uint8_t* bits =
            &scratch.darkBits[static_cast<std::size_t>(y + 1) * scratch.darkBitsStride + 1];
        int b = byteBegin;
        if (shift >= 3 && view.pixelStep == 1) {
            // Whole bytes inside one tile each: one compare of eight pixels.
            const int wholeEnd = std::min(byteEnd, scratch.width >> 3);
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
            for (int k = 0; k < 8 && x + k < scratch.width; ++k) {
                byte |= static_cast<std::uint8_t>(
                    (lumaAt(view, x + k, y) < thresholds[(x + k) >> shift] ? 1 : 0) << k);
            }
            bits[b] = byte;
        }
    }
}

void GlobalThreshold::afterFrame(ThresholdMode mode, int fixedThreshold,
                                 std::span<const QuadDetection> detections) {
    if (mode == ThresholdMode::Fixed) {
        level_ = fixedThreshold;
    } else if (mode == ThresholdMode::Automatic) {
        if (!detections.empty()) {
            // The thesis' heuristic: the grey level halfway between the last
            // marker's black and white pixels.
            const QuadDetection& d = detections.front();
            level_ = (d.blackLevel + d.whiteLevel + 1) / 2;
        } else {
            // Lost: try a random threshold per frame until a marker shows up.
            random_ = random_ * 1664525U + 1013904223U;
            level_ = 40 + static_cast<int>((random_ >> 24) % 176U);
        }
    }
}

}  // namespace marq::track
