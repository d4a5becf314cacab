#include "marq/capture/frame.h"

#include <string>

#include "marq/base/error.h"

namespace marq::capture {

std::string_view pixelFormatName(PixelFormat format) {
    switch (format) {
        case PixelFormat::Grey: return "grey";
        case PixelFormat::Yuv420: return "yuv420";
        case PixelFormat::Nv12: return "nv12";
        case PixelFormat::Yuyv: return "yuyv";
        case PixelFormat::Rgb24: return "rgb24";
        case PixelFormat::Bgr24: return "bgr24";
        case PixelFormat::Rgb565: return "rgb565";
    }
    return "unknown";
}

PixelFormat parsePixelFormat(std::string_view name) {
    std::string known;
    for (PixelFormat f : kAllPixelFormats) {
        if (name == pixelFormatName(f)) return f;
        known += (known.empty() ? "" : ", ") + std::string(pixelFormatName(f));
    }
    throw Error("unknown pixel format '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace marq::capture
