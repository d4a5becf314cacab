// Builds without libjpeg-turbo (MARQ_WITH_JPEG=OFF): JPEG stills are refused
// by name.

#include "marq/base/error.h"
#include "marq/capture/still_image.h"

namespace marq::capture {

bool StillImage::jpegSupported() { return false; }

StillImage StillImage::loadJpeg(const std::filesystem::path& file) {
    throw Error::inFile(file, "JPEG is not supported by this build (MARQ_WITH_JPEG=OFF)");
}

}  // namespace marq::capture
