#pragma once
/// \file
/// The `marq track --json` line format (a contract later issues keep):
/// {"image":..., "frame":N, "width":W, "height":H, "ms":T, "markers":[{"family":
/// "tag36h11","id":I,"corners":[[x,y]x4],"R":[9],"t":[3],"err":PX}]}
/// R/t/err only for markers with a pose. A camera's frames also carry
/// "capture_sequence":S after "frame" (capture::Frame::captureSequence: its
/// gaps are the frames the capture lost); `captureSequence` -1 leaves it out.

#include <cstdint>
#include <span>
#include <string>

#include "marq/track/detection.h"

namespace marq::app {

std::string detectionsJsonLine(const std::string& image, long frame, int width, int height,
                               double ms, std::span<const track::Detection> detections,
                               std::int64_t captureSequence = -1);

}  // namespace marq::app
