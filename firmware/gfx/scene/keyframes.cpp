#include "marq/gfx/keyframes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "marq/base/error.h"

namespace marq::gfx::scene {
namespace {

/// The key at or before t, the fraction towards the next one and the
/// segment's length.
struct Segment {
    std::size_t index;
    float fraction;
    float durationS;
};

Segment segmentAt(const std::vector<float>& t, Interpolation interpolation, float timeS) {
    if (timeS <= t.front()) return {0, 0.0F, 0.0F};
    if (timeS >= t.back()) return {t.size() - 1, 0.0F, 0.0F};
    const auto next = std::upper_bound(t.begin(), t.end(), timeS);
    const auto i = static_cast<std::size_t>(next - t.begin()) - 1;
    if (interpolation == Interpolation::Step) return {i, 0.0F, 0.0F};
    const float length = t[i + 1] - t[i];
    return {i, (timeS - t[i]) / length, length};
}

void checkTimes(const std::vector<float>& times, const char* what) {
    for (std::size_t i = 1; i < times.size(); ++i) {
        if (!(times[i] > times[i - 1])) {
            throw Error(std::string(what) + ": key times must increase (key " + std::to_string(i) +
                        " at " + std::to_string(times[i]) + " s)");
        }
    }
}

/// The value of the track's spline (or line) at segment s, not normalized.
Vec4f sampleVec4(const KeyframeTrack& track, const Segment& s) {
    const Vec4f& a = track.values[s.index];
    if (s.fraction == 0.0F) return a;
    const Vec4f& b = track.values[s.index + 1];
    if (track.interpolation == Interpolation::CubicSpline) {
        return cubicSpline<Vec4f>(s.fraction, s.durationS, a, track.outTangents[s.index], b,
                                  track.inTangents[s.index + 1]);
    }
    return a + s.fraction * (b - a);
}

}  // namespace

void checkTrack(const KeyframeTrack& track, const char* what) {
    if (track.values.size() != track.times.size()) {
        throw Error(std::string(what) + ": " + std::to_string(track.times.size()) +
                    " key times but " + std::to_string(track.values.size()) + " values");
    }
    if (track.interpolation == Interpolation::CubicSpline &&
        (track.inTangents.size() != track.times.size() ||
         track.outTangents.size() != track.times.size())) {
        throw Error(std::string(what) +
                    ": a cubic spline needs an in- and an out-tangent per key (" +
                    std::to_string(track.times.size()) + " keys, " +
                    std::to_string(track.inTangents.size()) + " in-tangents, " +
                    std::to_string(track.outTangents.size()) + " out-tangents)");
    }
    checkTimes(track.times, what);
}

void checkTrack(const WeightsTrack& track, const char* what) {
    const std::size_t perKey =
        track.width * (track.interpolation == Interpolation::CubicSpline ? 3 : 1);
    if (track.width == 0 || track.values.size() != track.times.size() * perKey) {
        throw Error(std::string(what) + ": " + std::to_string(track.times.size()) +
                    " key times of " + std::to_string(track.width) + " weights need " +
                    std::to_string(track.times.size() * perKey) + " numbers, got " +
                    std::to_string(track.values.size()));
    }
    checkTimes(track.times, what);
}

Vec3f sampleVec3(const KeyframeTrack& track, float timeS) {
    return sampleVec4(track, segmentAt(track.times, track.interpolation, timeS)).head<3>();
}

Quatf sampleRotation(const KeyframeTrack& track, float timeS) {
    const Segment s = segmentAt(track.times, track.interpolation, timeS);
    const auto quat = [](const Vec4f& v) { return Quatf(v.w(), v.x(), v.y(), v.z()); };
    if (s.fraction == 0.0F || track.interpolation == Interpolation::CubicSpline) {
        return quat(sampleVec4(track, s)).normalized();
    }
    // Eigen's slerp takes the shorter arc.
    return quat(track.values[s.index])
        .normalized()
        .slerp(s.fraction, quat(track.values[s.index + 1]).normalized());
}

void sampleWeights(const WeightsTrack& track, float timeS, std::span<float> out) {
    const Segment s = segmentAt(track.times, track.interpolation, timeS);
    const std::size_t n = track.width;
    const bool cubic = track.interpolation == Interpolation::CubicSpline;
    // Key k's value starts at k * 3n + n for a cubic spline (after its
    // in-tangents), at k * n otherwise.
    const std::size_t keyStride = cubic ? 3 * n : n;
    const float* v0 = &track.values[s.index * keyStride + (cubic ? n : 0)];
    if (s.fraction == 0.0F) {
        std::copy(v0, v0 + n, out.begin());
        return;
    }
    const float* v1 = v0 + keyStride;
    if (!cubic) {
        for (std::size_t i = 0; i < n; ++i) out[i] = v0[i] + s.fraction * (v1[i] - v0[i]);
        return;
    }
    const float* b0 = v0 + n;  // key k's out-tangents follow its values
    const float* a1 = v1 - n;  // key k+1's in-tangents precede its values
    for (std::size_t i = 0; i < n; ++i)
        out[i] = cubicSpline(s.fraction, s.durationS, v0[i], b0[i], v1[i], a1[i]);
}

float animationTime(double timeS, float durationS, bool loop) {
    if (!(durationS > 0.0F) || timeS <= 0) return 0.0F;
    if (!loop) return static_cast<float>(std::min<double>(timeS, durationS));
    return static_cast<float>(std::fmod(timeS, static_cast<double>(durationS)));
}

}  // namespace marq::gfx::scene
