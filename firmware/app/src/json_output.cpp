#include "marq/app/json_output.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace marq::app {
namespace {

double round(double v, double scale) { return std::round(v * scale) / scale; }

}  // namespace

std::string detectionsJsonLine(const std::string& image, long frame, int width, int height,
                               double ms, std::span<const track::Detection> detections,
                               std::int64_t captureSequence) {
    nlohmann::ordered_json line;
    line["image"] = image;
    line["frame"] = frame;
    if (captureSequence >= 0) line["capture_sequence"] = captureSequence;
    line["width"] = width;
    line["height"] = height;
    line["ms"] = round(ms, 1e3);
    nlohmann::ordered_json markers = nlohmann::ordered_json::array();
    for (const track::Detection& d : detections) {
        nlohmann::ordered_json m;
        m["family"] = std::string(track::familyName(d.family));
        m["id"] = d.id;
        nlohmann::ordered_json corners = nlohmann::ordered_json::array();
        for (const Vec2& c : d.corners) corners.push_back({round(c.x(), 1e4), round(c.y(), 1e4)});
        m["corners"] = corners;
        if (d.hasPose) {
            nlohmann::ordered_json R = nlohmann::ordered_json::array();
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) R.push_back(round(d.markerToCamera.R(i, j), 1e7));
            m["R"] = R;
            m["t"] = {round(d.markerToCamera.t.x(), 1e7), round(d.markerToCamera.t.y(), 1e7),
                      round(d.markerToCamera.t.z(), 1e7)};
            m["err"] = round(d.reprojectionErrorPx, 1e4);
        }
        markers.push_back(std::move(m));
    }
    line["markers"] = markers;
    return line.dump();
}

}  // namespace marq::app
