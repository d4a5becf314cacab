#include "software_compositor.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

#include "font.h"
#include "marq/base/error.h"
#include "raster.h"

namespace marq::gfx {
namespace {

// Labels further than this from the picture are not drawn; it also keeps the
// conversion of the label position to int well defined.
constexpr double kMaxLabelDistance = 1e7;

std::optional<CameraModel> cameraForOutput(const std::optional<CameraModel>& camera, int width,
                                           int height) {
    // The video is drawn 1:1, so the cube must be projected with intrinsics
    // for the output size even when the calibration was made at another one.
    if (camera && camera->width > 0 && camera->height > 0 &&
        (camera->width != width || camera->height != height)) {
        return camera->scaledTo(width, height);
    }
    return camera;
}

// "36h11:7": the family without the common "tag" prefix keeps labels short
// enough to fit inside small markers.
std::string_view formatLabel(const track::Detection& detection, std::span<char> buffer) {
    std::string_view family = track::familyName(detection.family);
    if (family.starts_with("tag")) family.remove_prefix(3);
    const std::size_t familyLength = std::min(family.size(), buffer.size() / 2);
    char* out = std::copy_n(family.data(), familyLength, buffer.data());
    *out++ = ':';
    const auto result = std::to_chars(out, buffer.data() + buffer.size(), detection.id);
    return {buffer.data(), static_cast<std::size_t>(result.ptr - buffer.data())};
}

}  // namespace

SoftwareCompositor::SoftwareCompositor(const CompositorConfig& config)
    : width_(config.width),
      height_(config.height),
      camera_(cameraForOutput(config.camera, config.width, config.height)),
      markerSizeM_(config.markerSizeM),
      framebuffer_(config.width, config.height),
      view_(framebuffer_.view()) {}

void SoftwareCompositor::drawVideo(const capture::Frame& frame) {
    if (frame.width != width_ || frame.height != height_) {
        throw Error("video is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                    ", compositor is " + std::to_string(width_) + "x" + std::to_string(height_));
    }
    const capture::Plane& luma = frame.luma();
    const int step = luma.pixelStep;
    if (luma.data == nullptr || step < 1 || luma.stride < frame.width * step) {
        throw Error("video frame " + std::to_string(frame.sequence) +
                    " has no luminance plane or a stride (" + std::to_string(luma.stride) +
                    ") below its width (" + std::to_string(frame.width) + ")");
    }
    for (int y = 0; y < height_; ++y) {
        const std::uint8_t* src = luma.data + static_cast<std::ptrdiff_t>(y) * luma.stride;
        Xrgb* dst = &view_.at(0, y);
        for (int x = 0; x < width_; ++x) {
            dst[x] = Xrgb{src[x * step]} * 0x010101u;
        }
    }
}

void SoftwareCompositor::drawScene(std::span<const track::Detection> detections) {
    if (!camera_ || !(markerSizeM_ > 0)) return;
    for (const track::Detection& detection : detections) {
        if (detection.hasPose) drawCube(detection);
    }
}

void SoftwareCompositor::drawCube(const track::Detection& detection) {
    // Vertices 0-3: the marker square; 4-7: the same corners lifted by one
    // edge length along the marker's z, which points out of the face towards
    // the camera, so the cube stands on the marker.
    const std::array<Vec3, 4> base = markerCornersInMarkerFrame(markerSizeM_);
    std::array<std::optional<Vec2>, 8> pixel;
    for (std::size_t i = 0; i < 4; ++i) {
        const Vec3 top = base[i] + Vec3(0, 0, markerSizeM_);
        pixel[i] = camera_->project(detection.markerToCamera.apply(base[i]));
        pixel[i + 4] = camera_->project(detection.markerToCamera.apply(top));
    }
    const auto edge = [&](std::size_t a, std::size_t b, Xrgb color) {
        // A vertex behind the camera has no image; clipping the edge at the
        // near plane would be possible but a partial cube helps nobody.
        if (pixel[a] && pixel[b]) {
            raster::drawLine(view_, *pixel[a], *pixel[b], color, kLineThickness);
        }
    };
    for (std::size_t i = 0; i < 4; ++i) {
        edge(i, (i + 1) % 4, palette::kCubeBase);
        edge(i, i + 4, palette::kCubeBase);
    }
    // The top face last, so its corners show the top colour.
    for (std::size_t i = 0; i < 4; ++i) {
        edge(i + 4, (i + 1) % 4 + 4, palette::kCubeTop);
    }
}

void SoftwareCompositor::drawOverlay(std::span<const track::Detection> detections) {
    for (const track::Detection& detection : detections) {
        raster::drawClosedPolygon(view_, detection.corners.data(),
                                  static_cast<int>(detection.corners.size()), palette::kOutline,
                                  kLineThickness);
        // Dots after the outline so the exact corner pixel shows the dot
        // colour; corner 0 differs so the marker's orientation is visible.
        for (std::size_t i = 0; i < detection.corners.size(); ++i) {
            raster::fillSquare(view_, detection.corners[i], kCornerDotSize,
                               i == 0 ? palette::kFirstCorner : palette::kCorner);
        }
        drawLabel(detection);
    }
}

void SoftwareCompositor::drawLabel(const track::Detection& detection) {
    Vec2 centre = Vec2::Zero();
    double perimeter = 0;
    for (std::size_t i = 0; i < detection.corners.size(); ++i) {
        centre += detection.corners[i];
        perimeter += (detection.corners[(i + 1) % 4] - detection.corners[i]).norm();
    }
    centre /= 4.0;
    if (!std::isfinite(centre.x()) || !std::isfinite(centre.y()) ||
        std::abs(centre.x()) > kMaxLabelDistance || std::abs(centre.y()) > kMaxLabelDistance) {
        return;
    }

    std::array<char, 48> buffer{};
    const std::string_view label = formatLabel(detection, buffer);
    // Large text where it fits inside the marker, small text otherwise.
    const int scale = font::textWidth(label, 2) <= perimeter / 4.0 ? 2 : 1;
    const int x = static_cast<int>(std::lround(centre.x())) - font::textWidth(label, scale) / 2;
    const int y = static_cast<int>(std::lround(centre.y())) - font::textHeight(scale) / 2;
    font::drawText(view_, x + 1, y + 1, label, palette::kLabelShadow, scale);
    font::drawText(view_, x, y, label, palette::kLabel, scale);
}

FramebufferView SoftwareCompositor::finish() { return view_; }

}  // namespace marq::gfx
