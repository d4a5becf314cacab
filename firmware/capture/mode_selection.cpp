#include "marq/capture/mode_selection.h"

#include <cstdint>
#include <cstdlib>

namespace marq::capture {
namespace {

std::int64_t area(FrameSize s) { return std::int64_t{s.width} * s.height; }
bool covers(FrameSize mode, FrameSize wanted) {
    return mode.width >= wanted.width && mode.height >= wanted.height;
}
bool sameAspect(FrameSize a, FrameSize b) {
    return std::int64_t{a.width} * b.height == std::int64_t{b.width} * a.height;
}

}  // namespace

std::optional<FrameSize> selectMode(std::span<const FrameSize> modes, FrameSize wanted) {
    if (modes.empty()) return std::nullopt;
    std::optional<FrameSize> sameAspectCover, anyCover, largest;
    for (const FrameSize& mode : modes) {
        if (mode == wanted) return mode;
        if (covers(mode, wanted)) {
            if (sameAspect(mode, wanted) &&
                (!sameAspectCover || area(mode) < area(*sameAspectCover)))
                sameAspectCover = mode;
            if (!anyCover || area(mode) < area(*anyCover)) anyCover = mode;
        }
        if (!largest || area(mode) > area(*largest)) largest = mode;
    }
    if (sameAspectCover) return sameAspectCover;
    if (anyCover) return anyCover;
    return largest;
}

}  // namespace marq::capture
