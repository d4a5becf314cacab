#include "marq/gfx/ui.h"

namespace marq::gfx::ui {

std::optional<std::size_t> chooseLayout(std::span<const LayoutSize> layouts, int width,
                                        int height) {
    for (std::size_t i = 0; i < layouts.size(); ++i) {
        if (layouts[i].width == width && layouts[i].height == height) return i;
    }
    std::optional<std::size_t> best;
    long bestArea = 0;
    for (std::size_t i = 0; i < layouts.size(); ++i) {
        const LayoutSize& l = layouts[i];
        const long area = static_cast<long>(l.width) * l.height;
        if (l.width <= width && l.height <= height && area > bestArea) {
            best = i;
            bestArea = area;
        }
    }
    return best;
}

}  // namespace marq::gfx::ui
