// This build has no RFCOMM backend (MARQ_WITH_RFCOMM=OFF: no BlueZ headers,
// package libbluetooth-dev). The functions say so.

#include "marq/base/error.h"
#include "marq/link/link_transport.h"

namespace marq::link {
namespace {
[[noreturn]] void unavailable() {
    throw Error(
        "link: this build has no RFCOMM transport (configure with MARQ_WITH_RFCOMM=ON; needs "
        "libbluetooth-dev)");
}
}  // namespace

bool rfcommAvailable() { return false; }
std::unique_ptr<LinkTransport> rfcommAdopt(UniqueFd, const std::string&, std::size_t) {
    unavailable();
}
std::unique_ptr<LinkTransport> rfcommConnect(const std::string&, std::uint8_t,
                                             std::chrono::milliseconds, std::size_t) {
    unavailable();
}

}  // namespace marq::link
