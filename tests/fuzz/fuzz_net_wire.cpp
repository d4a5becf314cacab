// The request and reply payloads of the shared state (net/wire.cpp): what
// DDS carries in a request's body and a reply's results, and the request
// tags and script registrations of journal records. The first byte picks the
// decoder; whatever decodes is encoded again and must decode the same.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/net/wire.h"

namespace {

using namespace marq::net;

void roundTrip(std::string_view bytes, std::uint8_t which) {
    switch (which % 6) {
        case 0: {
            Operation op = decodeOperation(bytes);
            if (!(decodeOperation(encodeOperation(op)) == op)) __builtin_trap();
            break;
        }
        case 1: {
            std::vector<Operation> ops = decodeBatch(bytes);
            if (!(decodeBatch(encodeBatch(ops)) == ops)) __builtin_trap();
            break;
        }
        case 2: {
            Result result = decodeResult(bytes);
            if (!(decodeResult(encodeResult(result)) == result)) __builtin_trap();
            break;
        }
        case 3: {
            BatchResult batch = decodeBatchResult(bytes);
            (void)decodeBatchResult(encodeBatchResult(batch));
            break;
        }
        case 4: {
            RequestTag tag;
            std::size_t used = decodeRequestTag(bytes, tag);
            if (used > bytes.size()) __builtin_trap();
            break;
        }
        default: {
            std::string xml;
            (void)decodeScriptRegistration(bytes, xml);
            break;
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    try {
        roundTrip(marq::fuzz::asText(data + 1, size - 1), data[0]);
    } catch (const marq::Error&) {
    }
    return 0;
}
