#pragma once
// ARToolKitPlus's own sample images and their camera, shared by the tests
// that compare with what ARToolKitPlus reports on them.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "marq/base/camera_model.h"

namespace marq::test {

inline std::filesystem::path artkSample(const std::string& name) {
    return std::filesystem::path(MARQ_SHARED_TESTDATA) / "peers/artkp/artoolkitplus_samples" / name;
}

/// The samples' PGR camera scaled to 320x240, as ARToolKitPlus does
/// (notes: artoolkitplus.md 6.11).
inline CameraModel artkCamera() {
    CameraModel camera;
    camera.width = 320;
    camera.height = 240;
    camera.cx = 129.6894;
    camera.cy = 106.73105;
    camera.fx = 246.18505;
    camera.fy = 246.62955;
    camera.distortion = {-0.41862, 0.17914, -0.00024758, 0.0025837, 0, 0, 0, 0};
    return camera;
}

/// The bytes of a 320x240 8-bit sample (`.raw`), as many as the file has;
/// nothing when the samples are not present.
inline std::optional<std::vector<std::uint8_t>> artkLuma(const std::string& name) {
    std::ifstream in(artkSample(name), std::ios::binary);
    if (!in) return std::nullopt;
    std::vector<std::uint8_t> luma(320 * 240);
    in.read(reinterpret_cast<char*>(luma.data()), static_cast<std::streamsize>(luma.size()));
    luma.resize(static_cast<std::size_t>(in.gcount()));
    return luma;
}

}  // namespace marq::test
