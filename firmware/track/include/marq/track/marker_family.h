#pragma once
/// \file
/// The marker families under the tracking room's names. The family belongs
/// to the detection message, which base defines (marq/base/marker_family.h)
/// so that gfx reads it without including track.

#include "marq/base/marker_family.h"

namespace marq::track {

using marq::familyName;
using marq::MarkerFamily;
using marq::parseFamily;

}  // namespace marq::track
