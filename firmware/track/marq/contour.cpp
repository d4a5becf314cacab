// Integer only: tests compile this file for aarch64 with -mgeneral-regs-only.

#include "contour.h"

#include <algorithm>
#include <array>
#include <cstddef>

namespace marq::track {
namespace {

// Moore neighbourhood, clockwise on screen (y grows downwards).
constexpr int kDirX[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDirY[8] = {0, 1, 1, 1, 0, -1, -1, -1};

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

}  // namespace

void buildContourSteps(int rowBits, std::vector<std::int32_t>& steps) {
    steps.assign(kNextMove.size() * kNextMove[0].size(), 0);
    for (std::size_t back = 0; back < kNextMove.size(); ++back) {
        for (std::size_t around = 0; around < kNextMove[back].size(); ++around) {
            const int move = kNextMove[back][around];
            if (move == 8) continue;
            const int nextBack = (move & 1) == 0 ? (move + 6) & 7 : (move + 5) & 7;
            const int offset = kDirX[move] + kDirY[move] * rowBits;
            steps[(back << 9) | around] = offset * 64 + move * 8 + nextBack;
        }
    }
}

TracedContour traceContour(DetectorScratch& scratch, const PixelWindow& clip,
                           const ContourRules& rules, int startX, int startY) {
    bool clipped = false;
    auto isDark = [&](int x, int y) {
        if (x < clip.x0 || y < clip.y0 || x >= clip.x1 || y >= clip.y1) {
            // Outside a region-of-interest window but inside the picture.
            clipped = clipped || (x >= 0 && y >= 0 && x < scratch.width && y < scratch.height);
            return false;
        }
        return ((scratch.darkBits[scratch.bitByteOf(x, y)] >> ((x + 8) & 7)) & 1) != 0;
    };
    const int capacity = static_cast<int>(scratch.contourX.size()) - 1;
    const std::uint8_t* dark = scratch.darkBits.data();
    const std::uint8_t* visited = scratch.visitedBits.data();
    const std::int32_t* steps = scratch.stepTable.data();
    const std::ptrdiff_t rowBytes = scratch.darkBitsStride;
    const std::ptrdiff_t rowBits = rowBytes * 8;
    // The pixel as a bit position in darkBits rows, so that a step is one
    // add of the table entry's offset (see buildContourSteps).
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
    scratch.contourX[length] = static_cast<std::int16_t>(x);
    scratch.contourY[length] = static_cast<std::int16_t>(y);
    ++length;
    // Away from the clip rectangle's edge the neighbourhood is read without
    // bounds checks (x0 < x < x1 - 1, same for y).
    const auto innerWidth = static_cast<unsigned>(std::max(0, clip.x1 - clip.x0 - 2));
    const auto innerHeight = static_cast<unsigned>(std::max(0, clip.y1 - clip.y0 - 2));
    while (length < capacity) {
        int move = -1;
        int nextBack = 0;
        std::ptrdiff_t nextBit = 0;
        if (static_cast<unsigned>(x - clip.x0 - 1) < innerWidth &&
            static_cast<unsigned>(y - clip.y0 - 1) < innerHeight) {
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
        scratch.contourX[length] = static_cast<std::int16_t>(x);
        scratch.contourY[length] = static_cast<std::int16_t>(y);
        ++length;
    }
    TracedContour traced{length, farthestIndex};
    for (int i = 0; i < length; ++i)
        scratch.visitedBits[scratch.bitByteOf(scratch.contourX[i], scratch.contourY[i])] |=
            static_cast<std::uint8_t>(1 << ((scratch.contourX[i] + 8) & 7));
    if (!closed || clipped || length < rules.minPerimeterPx) return {};
    // Outer boundaries run clockwise on screen (positive area), holes the other way.
    if (twiceArea > 0) return traced;
    if (!rules.keepHoles) return {};
    // A light square inside a dark ring (reversed borders): walk it clockwise.
    traced.farthestFromStart = -1;  // the start is no longer point 0
    std::reverse(scratch.contourX.begin(), scratch.contourX.begin() + length);
    std::reverse(scratch.contourY.begin(), scratch.contourY.begin() + length);
    return traced;
}

}  // namespace marq::track
