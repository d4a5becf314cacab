#pragma once
/// \file
/// The moving camera of a synthetic recording: a smooth, repeatable orbit
/// over the board, close enough that markers are large, with enough sideways
/// drift that some leave the picture for a while.

#include "marq/base/geometry.h"

namespace marq::synth {

/// Board-to-camera pose at phase in [0, 1) of the orbit.
Pose orbitPose(double phase);

/// A camera at `position` (board frame) looking at `target`, with the board's
/// +y up in the picture, rotated by `rollRad` about the viewing direction.
Pose lookAt(const Vec3& position, const Vec3& target, double rollRad);

}  // namespace marq::synth
