#include "marq/capture/frame.h"

namespace marq::capture {

std::string_view pixelFormatName(PixelFormat format) {
    switch (format) {
        case PixelFormat::Grey: return "grey";
        case PixelFormat::Yuv420: return "yuv420";
    }
    return "unknown";
}

}  // namespace marq::capture
