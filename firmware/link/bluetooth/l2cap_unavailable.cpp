// This build has no LE L2CAP backend (MARQ_WITH_L2CAP=OFF: no BlueZ
// headers, package libbluetooth-dev). The functions say so.

#include "marq/base/error.h"
#include "marq/link/link_transport.h"

namespace marq::link {
namespace {
[[noreturn]] void unavailable() {
    throw Error(
        "link: this build has no LE L2CAP transport (configure with MARQ_WITH_L2CAP=ON; needs "
        "libbluetooth-dev)");
}
}  // namespace

bool l2capAvailable() { return false; }
std::unique_ptr<LinkTransport> l2capConnect(const std::string&, LeAddressType, const L2capOptions&,
                                            std::chrono::milliseconds) {
    unavailable();
}
std::unique_ptr<LinkListener> l2capListen(const std::string&, const L2capOptions&) {
    unavailable();
}

}  // namespace marq::link
