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
    }
    return "unknown";
}

PixelFormat parsePixelFormat(std::string_view name) {
    for (PixelFormat f :
         {PixelFormat::Grey, PixelFormat::Yuv420, PixelFormat::Nv12, PixelFormat::Yuyv}) {
        if (name == pixelFormatName(f)) return f;
    }
    throw Error("unknown pixel format '" + std::string(name) +
                "' (known: grey, yuv420, nv12, yuyv)");
}

}  // namespace marq::capture
