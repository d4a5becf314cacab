// Boards of markers (track/board): the first byte picks the format, as the
// file's extension does — even: a YAML board (docs/tracker.md "Board
// files"), odd: ARToolKit's multi-marker file.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/track/board.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const char* name = data[0] % 2 == 0 ? "board.yaml" : "board.dat";
    auto file = marq::fuzz::writeFile(name, marq::fuzz::asText(data + 1, size - 1));
    try {
        (void)marq::track::loadMarkerBoard(file, 0.001);
    } catch (const marq::Error&) {
    }
    return 0;
}
