#pragma once
/// \file
/// Keyframe tracks shared by PoseAnimator and glTF animations: times in
/// seconds, values of 3 (translation, scale) or 4 (rotation quaternion
/// x y z w) components; linear interpolation (slerp for rotations) or step.
/// Sampling does not allocate.

#include <vector>

#include "marq/gfx/scene_graph.h"

namespace marq::gfx::scene {

enum class Interpolation { Linear, Step };

struct KeyframeTrack {
    std::vector<float> times;   ///< strictly increasing
    std::vector<Vec4f> values;  ///< one per time
    Interpolation interpolation = Interpolation::Linear;

    bool empty() const { return times.empty(); }
    float duration() const { return times.empty() ? 0.0F : times.back(); }
};

/// Throws marq::Error unless times increase and there is one value per time.
void checkTrack(const KeyframeTrack& track, const char* what);

/// Clamped before the first and after the last key.
Vec3f sampleVec3(const KeyframeTrack& track, float timeS);
/// Values are quaternions (x y z w); the shorter arc is taken.
Quatf sampleRotation(const KeyframeTrack& track, float timeS);

/// The time within an animation of `durationS`: wrapped when looping,
/// clamped otherwise.
float animationTime(double timeS, float durationS, bool loop);

}  // namespace marq::gfx::scene
