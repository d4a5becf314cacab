#include "marq/gfx/frame_sink.h"

#include <string>
#include <system_error>

#include "marq/base/error.h"
#include "png_sink.h"
#include "y4m_sink.h"

namespace marq::gfx {

std::unique_ptr<FrameSink> createFrameSink(const std::filesystem::path& target, int width,
                                           int height, int fpsNumerator, int fpsDenominator) {
    if (width <= 0 || height <= 0) {
        throw Error(target.string() + ": frame sink size " + std::to_string(width) + "x" +
                    std::to_string(height) + " is invalid: width and height must be positive");
    }
    std::error_code ec;
    if (target.extension() == ".y4m") {
        if (target.has_parent_path()) {
            std::filesystem::create_directories(target.parent_path(), ec);
            if (ec)
                throw Error::inFile(target.parent_path(),
                                    "cannot create directory: " + ec.message());
        }
        return std::make_unique<Y4mSink>(target, width, height, fpsNumerator, fpsDenominator);
    }
    std::filesystem::create_directories(target, ec);
    if (ec) throw Error::inFile(target, "cannot create PNG directory: " + ec.message());
    if (!std::filesystem::is_directory(target, ec)) {
        throw Error::inFile(target,
                            "is not a directory (PNG frames are written into one; "
                            "use a .y4m name for a video)");
    }
    return std::make_unique<PngSink>(target, width, height);
}

}  // namespace marq::gfx
