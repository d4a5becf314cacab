#pragma once
/// \file
/// The `marq track --json` line format (a contract later issues keep):
/// {"image":..., "frame":N, "width":W, "height":H, "ms":T, "markers":[{"family":
/// "tag36h11","id":I,"corners":[[x,y]x4],"R":[9],"t":[3],"err":PX}]}
/// R/t/err only for markers with a pose.

#include <span>
#include <string>

#include "marq/track/detection.h"

namespace marq::app {

std::string detectionsJsonLine(const std::string& image, long frame, int width, int height,
                               double ms, std::span<const track::Detection> detections);

}  // namespace marq::app
