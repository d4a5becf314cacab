#pragma once
/// \file
/// What tracking produces per marker and frame: the message the tracking
/// room (track) writes and the graphics room (gfx: marker content, scene
/// anchors, widgets) reads. It lives in base so that neither room includes
/// the other.

#include "marq/base/geometry.h"
#include "marq/base/marker_family.h"

namespace marq {

struct Detection {
    MarkerFamily family = MarkerFamily::Tag36h11;
    int id = -1;
    /// Image corners in marq's order and pixel convention (see geometry.h).
    Quad corners{};
    int bitErrors = 0;          ///< bits corrected while decoding
    double decisionMargin = 0;  ///< decoder confidence, larger is better
    /// Marker pose in the camera frame; valid when hasPose (a calibration and
    /// a marker size were configured).
    bool hasPose = false;
    Pose markerToCamera;
    double reprojectionErrorPx = 0;  ///< RMS over the four corners, with hasPose
};

}  // namespace marq
