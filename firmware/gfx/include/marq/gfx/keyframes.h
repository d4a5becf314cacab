#pragma once
/// \file
/// Keyframe tracks shared by PoseAnimator and glTF animations: times in
/// seconds, values of 3 (translation, scale) or 4 (rotation quaternion
/// x y z w) components, or N morph target weights per key; linear
/// interpolation (slerp for rotations), step, or glTF's cubic spline
/// (Hermite between the values with the stored in- and out-tangents, as
/// the glTF 2.0 specification's appendix C says). Sampling does not allocate.

#include <span>
#include <vector>

#include "marq/gfx/scene_graph.h"

namespace marq::gfx::scene {

enum class Interpolation { Linear, Step, CubicSpline };

struct KeyframeTrack {
    std::vector<float> times;   ///< strictly increasing
    std::vector<Vec4f> values;  ///< one per time
    Interpolation interpolation = Interpolation::Linear;
    /// CubicSpline only, one per time: glTF's in-tangent a_k and
    /// out-tangent b_k (per second).
    std::vector<Vec4f> inTangents{};
    std::vector<Vec4f> outTangents{};

    bool empty() const { return times.empty(); }
    float duration() const { return times.empty() ? 0.0F : times.back(); }
};

/// Morph target weights: `width` weights per key, stored flat. For
/// CubicSpline `values` holds in-tangents, values and out-tangents per key
/// (3 x width numbers a key), the order glTF stores them in.
struct WeightsTrack {
    std::vector<float> times;  ///< strictly increasing
    std::vector<float> values;
    std::size_t width = 0;
    Interpolation interpolation = Interpolation::Linear;

    bool empty() const { return times.empty(); }
    float duration() const { return times.empty() ? 0.0F : times.back(); }
};

/// Throws marq::Error unless times increase and there is one value (and,
/// for cubic splines, one pair of tangents) per time.
void checkTrack(const KeyframeTrack& track, const char* what);
void checkTrack(const WeightsTrack& track, const char* what);

/// Clamped before the first and after the last key.
Vec3f sampleVec3(const KeyframeTrack& track, float timeS);
/// Values are quaternions (x y z w); the shorter arc is taken (linear), or
/// the spline of the components is normalized (cubic, as glTF says).
Quatf sampleRotation(const KeyframeTrack& track, float timeS);
/// Writes track.width weights into `out` (its size must be track.width).
void sampleWeights(const WeightsTrack& track, float timeS, std::span<float> out);

/// glTF's cubic Hermite spline at fraction s in [0,1] of a segment of
/// `durationS` seconds from value v0 (out-tangent b0) to v1 (in-tangent a1).
template <class T>
T cubicSpline(float s, float durationS, const T& v0, const T& b0, const T& v1, const T& a1) {
    const float s2 = s * s;
    const float s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * v0 + durationS * (s3 - 2 * s2 + s) * b0 +
           (-2 * s3 + 3 * s2) * v1 + durationS * (s3 - s2) * a1;
}

/// The time within an animation of `durationS`: wrapped when looping,
/// clamped otherwise.
float animationTime(double timeS, float durationS, bool loop);

}  // namespace marq::gfx::scene
