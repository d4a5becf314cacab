// Y4M stream and frame headers (capture/y4m_source.cpp): open, then read
// every frame as a replay does.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/capture/y4m_source.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("input.y4m", marq::fuzz::asText(data, size));
    try {
        marq::capture::Y4mSource source(file);
        marq::capture::FrameRef frame;
        while (marq::capture::nextFrame(source, frame)) marq::fuzz::touchFrame(*frame);
    } catch (const marq::Error&) {
    }
    return 0;
}
