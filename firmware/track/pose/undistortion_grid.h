#pragma once
// Private to the tracking room: the undistortion lookup of
// undistortion_map.h as plain integers, so the lookup
// (undistortion_lookup.cpp) compiles without floating point.

#include <cstdint>

namespace marq::track::fixed {

/// Ideal pixel positions (Q16, x then y) at grid nodes every 2^stepLog2
/// pixels; node (i, j) sits at pixel ((i - 1) step, (j - 1) step), so one node
/// of margin covers the half pixel outside the image.
struct UndistortionGrid {
    int stepLog2 = 2;
    int cols = 0;
    int rows = 0;
    const std::int32_t* nodes = nullptr;  ///< rows x cols x 2
};

/// Bilinear interpolation of the grid at a distorted pixel (Q8), giving the
/// ideal pixel in Q16. Outside the grid the border cells extrapolate.
void idealQ16(const UndistortionGrid& grid, std::int32_t xQ8, std::int32_t yQ8, std::int64_t& x,
              std::int64_t& y);

}  // namespace marq::track::fixed
