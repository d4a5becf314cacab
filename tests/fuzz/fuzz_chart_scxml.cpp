// SCXML charts (chart/src/loader.cpp, docs/chart.md): the XML, namespaces,
// every element and attribute check, target resolution and inline <invoke>
// charts; the part after the first "\n--\n" line is a file the chart may
// name as "data.txt" (<data src>, <script src>).
#include "fuzz_input.h"
#include "marq/chart/chart.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto [xml, file] = marq::fuzz::splitInput(marq::fuzz::asText(data, size));
    marq::fuzz::writeFile("data.txt", file);
    try {
        (void)marq::chart::parseChart(xml, "fuzz.scxml", marq::fuzz::scratchDirectory());
    } catch (const marq::Error&) {
    }
    return 0;
}
