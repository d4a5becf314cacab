#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

#include "marq/gfx/marker_content.h"
#include "paint/font.h"
#include "paint/raster.h"

namespace marq::gfx {
namespace {

// Labels further than this from the picture are not drawn; it also keeps the
// conversion of the label position to int well defined.
constexpr double kMaxLabelDistance = 1e7;

// "36h11:7": the family without the common "tag" prefix keeps labels short
// enough to fit inside small markers.
std::string_view formatLabel(const Detection& detection, std::span<char> buffer) {
    std::string_view family = familyName(detection.family);
    if (family.starts_with("tag")) family.remove_prefix(3);
    const std::size_t familyLength = std::min(family.size(), buffer.size() / 2);
    char* out = std::copy_n(family.data(), familyLength, buffer.data());
    *out++ = ':';
    const auto result = std::to_chars(out, buffer.data() + buffer.size(), detection.id);
    return {buffer.data(), static_cast<std::size_t>(result.ptr - buffer.data())};
}

void drawLabel(Canvas& canvas, const Detection& detection) {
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
    font::drawText(canvas, x + 1, y + 1, label, palette::kLabelShadow, scale);
    font::drawText(canvas, x, y, label, palette::kLabel, scale);
}

}  // namespace

void drawMarkerOverlay(Canvas& canvas, std::span<const Detection> detections) {
    for (const Detection& detection : detections) {
        raster::drawClosedPolygon(canvas, detection.corners.data(),
                                  static_cast<int>(detection.corners.size()), palette::kOutline,
                                  kLineThickness);
        // Dots after the outline so the exact corner pixel shows the dot
        // colour.
        for (std::size_t i = 0; i < detection.corners.size(); ++i) {
            raster::fillSquare(canvas, detection.corners[i], kCornerDotSize,
                               i == 0 ? palette::kFirstCorner : palette::kCorner);
        }
        drawLabel(canvas, detection);
    }
}

}  // namespace marq::gfx
