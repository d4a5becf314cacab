// The undistortion table's lookup. Hot path: integer only (compiled with
// -mgeneral-regs-only by lint_track_fixed_point_without_float).

#include "pose/undistortion_grid.h"

namespace marq::track::fixed {

void idealQ16(const UndistortionGrid& grid, std::int32_t xQ8, std::int32_t yQ8, std::int64_t& x,
              std::int64_t& y) {
    // Grid coordinates with 8 + stepLog2 fractional bits, origin at node 0.
    const int fractionBits = 8 + grid.stepLog2;
    const std::int64_t gx = static_cast<std::int64_t>(xQ8) + (std::int64_t{256} << grid.stepLog2);
    const std::int64_t gy = static_cast<std::int64_t>(yQ8) + (std::int64_t{256} << grid.stepLog2);
    auto cell = [&](std::int64_t g, int count) {
        std::int64_t c = g >> fractionBits;  // floor, also for negative g
        if (c < 0) c = 0;
        if (c > count - 2) c = count - 2;
        return c;
    };
    const std::int64_t cx = cell(gx, grid.cols), cy = cell(gy, grid.rows);
    // Fractions within the cell (Q(fractionBits)); outside [0, 1) beyond the border.
    const std::int64_t fx = gx - (cx << fractionBits), fy = gy - (cy << fractionBits);
    const std::int64_t one = std::int64_t{1} << fractionBits;
    const std::int32_t* n00 = grid.nodes + 2 * (cy * grid.cols + cx);
    const std::int32_t* n10 = n00 + 2;
    const std::int32_t* n01 = n00 + 2 * grid.cols;
    const std::int32_t* n11 = n01 + 2;
    const std::int64_t w00 = (one - fx) * (one - fy), w10 = fx * (one - fy);
    const std::int64_t w01 = (one - fx) * fy, w11 = fx * fy;
    const int shift = 2 * fractionBits;
    const std::int64_t half = std::int64_t{1} << (shift - 1);
    for (int k = 0; k < 2; ++k) {
        const std::int64_t sum = w00 * n00[k] + w10 * n10[k] + w01 * n01[k] + w11 * n11[k];
        (k == 0 ? x : y) = (sum + half) >> shift;
    }
}

}  // namespace marq::track::fixed
