// Board files (hal/board.cpp): GPIO lines and their safe states (docs/boards.md).
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/hal/board.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("board.yaml", marq::fuzz::asText(data, size));
    try {
        (void)marq::hal::loadBoardFile(file);
    } catch (const marq::Error&) {
    }
    return 0;
}
