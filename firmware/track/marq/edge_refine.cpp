// Integer only, like quad_detector.cpp: tests compile it for aarch64 with
// -mgeneral-regs-only.

#include "edge_refine.h"

#include <algorithm>

namespace marq::track {
namespace {

/// The k-th smallest of values[0..count) (count <= EdgeLevels::kMaxProfiles);
/// an insertion sort of a copy: at most 16 values per side.
int kthSmallest(const int* values, int count, int k) {
    int sorted[EdgeLevels::kMaxProfiles];
    for (int i = 0; i < count; ++i) {
        int j = i;
        for (; j > 0 && sorted[j - 1] > values[i]; --j) sorted[j] = sorted[j - 1];
        sorted[j] = values[i];
    }
    return sorted[std::clamp(k, 0, count - 1)];
}

}  // namespace

void EdgeLevels::addProfile(const int* profileQ8, int count) {
    if (count_ >= kMaxProfiles || count < 2) return;
    int darkest = profileQ8[0] + profileQ8[1], lightest = darkest;
    for (int k = 1; k + 1 < count; ++k) {
        const int pair = profileQ8[k] + profileQ8[k + 1];
        darkest = std::min(darkest, pair);
        lightest = std::max(lightest, pair);
    }
    darkQ8_[count_] = darkest / 2;
    lightQ8_[count_] = lightest / 2;
    ++count_;
}

bool EdgeLevels::levels(int& darkQ8, int& lightQ8) {
    if (count_ < 3) return false;
    darkQ8 = kthSmallest(darkQ8_, count_, (count_ - 1) / 4);
    lightQ8 = kthSmallest(lightQ8_, count_, count_ - 1 - (count_ - 1) / 4);
    return lightQ8 > darkQ8;
}

bool nearestCrossing(const int* profileQ8, int count, std::int64_t firstQ8, std::int64_t stepQ8,
                     int midQ8, std::int64_t& crossingQ8) {
    bool found = false;
    std::int64_t nearest = 0;
    for (int k = 0; k + 1 < count; ++k) {
        const int p = profileQ8[k] - midQ8, q = profileQ8[k + 1] - midQ8;
        if (p >= 0 || q < 0) continue;
        const std::int64_t s = firstQ8 + stepQ8 * k + stepQ8 * (-p) / (q - p);
        const std::int64_t distance = s < 0 ? -s : s;
        if (!found || distance < nearest) {
            found = true;
            nearest = distance;
            crossingQ8 = s;
        }
    }
    return found;
}

}  // namespace marq::track
