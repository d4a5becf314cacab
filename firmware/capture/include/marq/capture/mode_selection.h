#pragma once
/// \file
/// Choosing a camera mode (thesis chapter 6.1): the mode that best fits what
/// the display and tracker need, so that as little as possible has to be
/// cropped or scaled afterwards.

#include <optional>
#include <span>

namespace marq::capture {

struct FrameSize {
    int width = 0;
    int height = 0;
    bool operator==(const FrameSize&) const = default;
};

/// Picks from `modes`, in order of preference: the wanted size exactly; the
/// smallest mode of the same aspect ratio that covers it (scaling down only);
/// the smallest mode that covers it (least cropping); the largest mode.
/// nullopt when `modes` is empty.
std::optional<FrameSize> selectMode(std::span<const FrameSize> modes, FrameSize wanted);

}  // namespace marq::capture
