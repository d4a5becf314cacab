#pragma once
// Reads the ground truth `marq synth` writes beside a video.

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace marq::testing {

struct TruthMarker {
    int id = 0;
    std::array<std::array<double, 2>, 4> corners{};
    bool fullyVisible = false;
    std::array<double, 9> R{};
    std::array<double, 3> t{};
};

struct TruthFrame {
    int frame = 0;
    std::vector<TruthMarker> markers;
};

struct GroundTruth {
    int width = 0, height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0;
    double markerSize = 0;
    std::vector<TruthFrame> frames;
};

inline GroundTruth loadGroundTruth(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot open ground truth " + file.string());
    const nlohmann::json j = nlohmann::json::parse(in);
    GroundTruth truth;
    truth.width = j.at("width");
    truth.height = j.at("height");
    truth.fx = j.at("camera").at("fx");
    truth.fy = j.at("camera").at("fy");
    truth.cx = j.at("camera").at("cx");
    truth.cy = j.at("camera").at("cy");
    truth.markerSize = j.at("marker_size");
    for (const auto& f : j.at("frames")) {
        TruthFrame frame;
        frame.frame = f.at("frame");
        for (const auto& m : f.at("markers")) {
            TruthMarker marker;
            marker.id = m.at("id");
            for (int c = 0; c < 4; ++c) {
                marker.corners[c] = {m.at("corners")[c][0], m.at("corners")[c][1]};
            }
            marker.fullyVisible = m.at("fully_visible");
            for (int i = 0; i < 9; ++i) marker.R[i] = m.at("R")[i];
            for (int i = 0; i < 3; ++i) marker.t[i] = m.at("t")[i];
            frame.markers.push_back(marker);
        }
        truth.frames.push_back(std::move(frame));
    }
    return truth;
}

inline std::filesystem::path generated(const std::string& name) {
    return std::filesystem::path(MARQ_GENERATED_DIR) / name;
}

}  // namespace marq::testing
