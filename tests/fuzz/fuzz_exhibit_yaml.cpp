// marq-exhibitd's configuration (services/exhibit/exhibit_config.cpp, docs/exhibit.md).
#include "exhibit_config.h"
#include "fuzz_input.h"
#include "marq/base/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("exhibit.yaml", marq::fuzz::asText(data, size));
    try {
        (void)marq::exhibit::loadExhibitConfig(file);
    } catch (const marq::Error&) {
    }
    return 0;
}
