// marq-stated's configuration (net/state_config.cpp, docs/marq-stated.md).
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/net/state_server.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("marq-stated.yaml", marq::fuzz::asText(data, size));
    try {
        (void)marq::net::loadStateServerConfig(file);
    } catch (const marq::Error&) {
    }
    return 0;
}
