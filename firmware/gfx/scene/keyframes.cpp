#include "marq/gfx/keyframes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "marq/base/error.h"

namespace marq::gfx::scene {
namespace {

/// The key at or before t and the fraction towards the next one.
struct Segment {
    std::size_t index;
    float fraction;
};

Segment segmentAt(const KeyframeTrack& track, float timeS) {
    const auto& t = track.times;
    if (timeS <= t.front()) return {0, 0.0F};
    if (timeS >= t.back()) return {t.size() - 1, 0.0F};
    const auto next = std::upper_bound(t.begin(), t.end(), timeS);
    const auto i = static_cast<std::size_t>(next - t.begin()) - 1;
    if (track.interpolation == Interpolation::Step) return {i, 0.0F};
    return {i, (timeS - t[i]) / (t[i + 1] - t[i])};
}

}  // namespace

void checkTrack(const KeyframeTrack& track, const char* what) {
    if (track.values.size() != track.times.size()) {
        throw Error(std::string(what) + ": " + std::to_string(track.times.size()) +
                    " key times but " + std::to_string(track.values.size()) + " values");
    }
    for (std::size_t i = 1; i < track.times.size(); ++i) {
        if (!(track.times[i] > track.times[i - 1])) {
            throw Error(std::string(what) + ": key times must increase (key " + std::to_string(i) +
                        " at " + std::to_string(track.times[i]) + " s)");
        }
    }
}

Vec3f sampleVec3(const KeyframeTrack& track, float timeS) {
    const Segment s = segmentAt(track, timeS);
    const Vec4f& a = track.values[s.index];
    if (s.fraction == 0.0F) return a.head<3>();
    const Vec4f& b = track.values[s.index + 1];
    return (a + s.fraction * (b - a)).head<3>();
}

Quatf sampleRotation(const KeyframeTrack& track, float timeS) {
    const Segment s = segmentAt(track, timeS);
    const Vec4f& a = track.values[s.index];
    const Quatf qa(a.w(), a.x(), a.y(), a.z());
    if (s.fraction == 0.0F) return qa.normalized();
    const Vec4f& b = track.values[s.index + 1];
    const Quatf qb(b.w(), b.x(), b.y(), b.z());
    // Eigen's slerp takes the shorter arc.
    return qa.normalized().slerp(s.fraction, qb.normalized());
}

float animationTime(double timeS, float durationS, bool loop) {
    if (!(durationS > 0.0F) || timeS <= 0) return 0.0F;
    if (!loop) return static_cast<float>(std::min<double>(timeS, durationS));
    return static_cast<float>(std::fmod(timeS, static_cast<double>(durationS)));
}

}  // namespace marq::gfx::scene
