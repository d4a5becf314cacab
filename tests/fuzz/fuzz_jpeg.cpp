// Still images (capture/replay/still_jpeg.cpp): JPEG through libjpeg-turbo,
// decoded to 8-bit grey for `marq track`.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/capture/still_image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("input.jpg", marq::fuzz::asText(data, size));
    try {
        auto image = marq::capture::StillImage::loadJpeg(file);
        marq::fuzz::touchFrame(image.frame());
    } catch (const marq::Error&) {
    }
    return 0;
}
