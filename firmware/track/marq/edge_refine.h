// Sub-pixel edge location for refineCorners (corner_refine.h): the grey levels
// on the two sides of one side of a quad, and the crossing of a level along
// a profile sampled across the edge. Integer only (see quad_detector.cpp).
#pragma once

#include <cstdint>

namespace marq::track {

/// The dark (inside) and light (outside) grey level of one side of a quad,
/// estimated from the profiles sampled across it.
///
/// A blurred edge is a ramp whose middle is the edge only at the mid level of
/// the grey on either side of it; the marker's cell levels read after
/// decoding are themselves blurred (a black border cell picks up the paper
/// and the white data cells next to it), which moves the crossing by the
/// level error times the ramp width: 8 grey levels on a 20 px ramp of 200 is
/// 0.8 px. The profiles' own plateaus are the levels the ramp runs between.
/// Where a white data cell lies within the blur of the border, a profile has
/// no dark plateau, so the dark level is a low quantile over the profiles;
/// the light side (paper) is clean, its level is the median.
class EdgeLevels {
public:
    static constexpr int kMaxProfiles = 16;

    /// Adds one profile across the edge, `count` samples (Q8 grey), dark side
    /// first. Its plateaus are the extreme means of two neighbouring samples,
    /// which halves the pull of sensor noise on the extremes.
    void addProfile(const int* profileQ8, int count);

    /// Side levels (Q8) from the profiles added; false with fewer than three.
    bool levels(int& darkQ8, int& lightQ8);

private:
    int darkQ8_[kMaxProfiles] = {};
    int lightQ8_[kMaxProfiles] = {};
    int count_ = 0;
};

/// The crossing of `midQ8`, dark to light, on a profile of `count` samples
/// (Q8 grey) taken at firstQ8 + k * stepQ8 along the normal (Q8 px, 0 = the
/// current edge estimate), nearest that estimate; linear between samples.
/// Returns false when the profile does not cross the level upwards.
bool nearestCrossing(const int* profileQ8, int count, std::int64_t firstQ8, std::int64_t stepQ8,
                     int midQ8, std::int64_t& crossingQ8);

}  // namespace marq::track
