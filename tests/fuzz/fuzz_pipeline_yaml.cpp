// Pipeline configuration files (app/config.cpp and each room's section reader): marqd.yaml, `marq
// replay --config`.
#include "fuzz_input.h"
#include "marq/app/config.h"
#include "marq/base/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("pipeline.yaml", marq::fuzz::asText(data, size));
    try {
        (void)marq::app::loadPipelineConfig(file);
    } catch (const marq::Error&) {
    }
    return 0;
}
