#include "raster/video.h"

#include <cstdint>
#include <string>

#include "marq/base/error.h"

namespace marq::gfx::raster {

void checkVideoFrame(const capture::Frame& frame, int width, int height) {
    if (frame.width != width || frame.height != height) {
        throw Error("video is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                    ", compositor is " + std::to_string(width) + "x" + std::to_string(height));
    }
    const capture::Plane& luma = frame.luma();
    if (luma.data == nullptr || luma.pixelStep < 1 || luma.stride < frame.width * luma.pixelStep) {
        throw Error("video frame " + std::to_string(frame.sequence) +
                    " has no luminance plane or a stride (" + std::to_string(luma.stride) +
                    ") below its width (" + std::to_string(frame.width) + ")");
    }
}

void drawLumaAsGray(const FramebufferView& target, const capture::Frame& frame) {
    checkVideoFrame(frame, target.width, target.height);
    const capture::Plane& luma = frame.luma();
    const int step = luma.pixelStep;
    // Locals, not target's fields: a pixel store could alias an int field
    // and the loops would not vectorize.
    const int width = target.width;
    const int height = target.height;
    for (int y = 0; y < height; ++y) {
        // Restrict: the rows never overlap, which lets the compiler turn
        // the loop into vector code.
        const std::uint8_t* __restrict src =
            luma.data + static_cast<std::ptrdiff_t>(y) * luma.stride;
        Xrgb* __restrict dst = &target.at(0, y);
        if (step == 1) {
            for (int x = 0; x < width; ++x) dst[x] = Xrgb{src[x]} * 0x010101U;
        } else {
            for (int x = 0; x < width; ++x) dst[x] = Xrgb{src[x * step]} * 0x010101U;
        }
    }
}

}  // namespace marq::gfx::raster
