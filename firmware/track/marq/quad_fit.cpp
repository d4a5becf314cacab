// Integer only: tests compile this file for aarch64 with -mgeneral-regs-only.

#include "quad_fit.h"

#include <algorithm>
#include <climits>

#include "luma_sampling.h"

namespace marq::track {

using fixed::cross;
using fixed::kOne;
using fixed::PointQ8;

bool fitQuad(const std::int16_t* cx, const std::int16_t* cy, int length, int farthestFromStart,
             std::array<PointQ8, 4>& corners) {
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
    const int a = farthestFromStart >= 0 ? farthestFromStart : farthestFrom(0);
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

}  // namespace marq::track
