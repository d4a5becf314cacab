// Raw recordings (capture/replay): FILE.raw.idx is the part before the first
// "\n--\n" line, FILE.raw the rest; open, then read every frame.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/capture/raw_recording.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto [index, pixels] = marq::fuzz::splitInput(marq::fuzz::asText(data, size));
    auto file = marq::fuzz::writeFile("input.raw", pixels);
    marq::fuzz::writeFile("input.raw.idx", index);
    try {
        marq::capture::RawSource source(file);
        marq::capture::FrameRef frame;
        while (marq::capture::nextFrame(source, frame)) marq::fuzz::touchFrame(*frame);
    } catch (const marq::Error&) {
    }
    return 0;
}
