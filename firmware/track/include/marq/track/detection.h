#pragma once
/// \file
/// What tracking produces per marker and frame, under the tracking room's
/// names. The message itself is defined in base (marq/base/detection.h) so
/// that gfx reads it without including track.

#include "marq/base/detection.h"
#include "marq/track/marker_family.h"

namespace marq::track {

using marq::Detection;

}  // namespace marq::track
