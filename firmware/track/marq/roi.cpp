#include "roi.h"

#include <algorithm>
#include <climits>
#include <cstddef>
#include <cstdint>

namespace marq::track {

void rememberMarkers(std::span<const QuadDetection> detections, std::vector<SeenMarker>& seen) {
    seen.clear();
    for (const QuadDetection& d : detections) {
        SeenMarker s;
        s.table = d.table;
        s.id = d.id;
        s.box = {INT32_MAX, INT32_MAX, INT32_MIN, INT32_MIN};
        for (const fixed::PointQ8& c : d.corners) {
            s.box.x0 = std::min(s.box.x0, c.x >> 8);
            s.box.y0 = std::min(s.box.y0, c.y >> 8);
            s.box.x1 = std::max(s.box.x1, (c.x >> 8) + 1);
            s.box.y1 = std::max(s.box.y1, (c.y >> 8) + 1);
        }
        seen.push_back(s);
    }
}

void planWindows(std::span<const SeenMarker> seen, int marginPx, int tileShift, int width,
                 int height, std::vector<PixelWindow>& windows) {
    const int tileMask = (1 << tileShift) - 1;
    windows.clear();
    for (const SeenMarker& s : seen) {
        const int size = std::max(s.box.x1 - s.box.x0, s.box.y1 - s.box.y0);
        const int margin = std::max(marginPx, size / 2);
        PixelWindow w;
        w.x0 = std::max(0, s.box.x0 - margin) & ~tileMask;
        w.y0 = std::max(0, s.box.y0 - margin) & ~tileMask;
        w.x1 = std::min(width, ((s.box.x1 + margin) | tileMask) + 1);
        w.y1 = std::min(height, ((s.box.y1 + margin) | tileMask) + 1);
        windows.push_back(w);
    }
    for (bool merged = true; merged;) {
        merged = false;
        for (std::size_t i = 0; i < windows.size() && !merged; ++i) {
            for (std::size_t j = i + 1; j < windows.size(); ++j) {
                PixelWindow& a = windows[i];
                const PixelWindow& b = windows[j];
                if (a.x0 > b.x1 || b.x0 > a.x1 || a.y0 > b.y1 || b.y0 > a.y1) continue;
                a = {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
                     std::max(a.y1, b.y1)};
                windows.erase(windows.begin() + static_cast<std::ptrdiff_t>(j));
                merged = true;
                break;
            }
        }
    }
}

bool allFoundAgain(std::span<const SeenMarker> seen, std::span<const QuadDetection> detections) {
    for (const SeenMarker& s : seen) {
        bool found = false;
        for (const QuadDetection& d : detections)
            found = found || (d.table == s.table && d.id == s.id);
        if (!found) return false;
    }
    return true;
}

}  // namespace marq::track
