// Integer only: tests compile this file for aarch64 with -mgeneral-regs-only.

#include "corner_refine.h"

#include <algorithm>
#include <cstdint>

#include "edge_refine.h"
#include "luma_sampling.h"

namespace marq::track {
namespace {

using fixed::cross;
using fixed::kOne;
using fixed::PointQ8;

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

}  // namespace

/// Edge fitting: the grey-level midpoint crossing is found along the normal
/// of each side at several places, a line is fitted through the crossings
/// (principal axis of their moments), and neighbouring lines are intersected.
bool refineCorners(const LumaView& view, std::array<PointQ8, 4>& corners, int minContrast,
                   const int* cornerLevelQ8) {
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
            if (lightest - darkest < minContrast * kOne / 2) continue;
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

}  // namespace marq::track
