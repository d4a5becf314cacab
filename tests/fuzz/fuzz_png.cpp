// Still images (capture/replay/still_png.cpp): PNG through libpng, decoded to
// 8-bit grey for `marq track`.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/capture/still_image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("input.png", marq::fuzz::asText(data, size));
    try {
        auto image = marq::capture::StillImage::loadPng(file);
        marq::fuzz::touchFrame(image.frame());
    } catch (const marq::Error&) {
    }
    return 0;
}
