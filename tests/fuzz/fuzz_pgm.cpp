// Still images (capture/replay/still_image.cpp): binary PGM for `marq track`.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/capture/still_image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("input.pgm", marq::fuzz::asText(data, size));
    try {
        auto image = marq::capture::StillImage::loadPgm(file);
        (void)image.frame();
    } catch (const marq::Error&) {
    }
    return 0;
}
