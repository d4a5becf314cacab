#include "marq/link/link_address.h"

#include <charconv>

#include "marq/base/error.h"

namespace marq::link {
namespace {

struct Parsed {
    enum class Kind { Unix, L2cap, Rfcomm } kind = Kind::Unix;
    std::string target;  // path or Bluetooth address
    unsigned port = 0;   // PSM or channel
    bool random = false;
};

[[noreturn]] void bad(const std::string& address, const std::string& why) {
    throw Error("link address '" + address + "': " + why +
                " (unix:PATH, l2cap:AA:BB:CC:DD:EE:FF/PSM, l2cap-random:.../PSM, "
                "rfcomm:AA:BB:CC:DD:EE:FF/CHANNEL)");
}

/// "AA:BB:CC:DD:EE:FF/N" into its two parts.
void parseBluetooth(const std::string& address, std::string_view rest, unsigned low, unsigned high,
                    const char* portName, Parsed& out) {
    const std::size_t slash = rest.find('/');
    if (slash != 17) bad(address, "expected a Bluetooth address and /" + std::string(portName));
    for (std::size_t i = 0; i < 17; ++i) {
        const char c = rest[i];
        const bool colon = i % 3 == 2;
        const bool hex = (c >= '0' && c <= '9') || (c >= 'A' && c <= 'F') || (c >= 'a' && c <= 'f');
        if (colon ? c != ':' : !hex) bad(address, "not a Bluetooth address");
    }
    out.target = std::string(rest.substr(0, 17));
    const std::string_view port = rest.substr(18);
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || end != port.data() + port.size() || value < low || value > high)
        bad(address,
            std::string(portName) + " must be " + std::to_string(low) + "-" + std::to_string(high));
    out.port = value;
}

Parsed parse(const std::string& address) {
    Parsed p;
    const std::string_view a = address;
    if (a.rfind("unix:", 0) == 0) {
        p.kind = Parsed::Kind::Unix;
        p.target = std::string(a.substr(5));
        if (p.target.empty()) bad(address, "no socket path");
    } else if (a.rfind("l2cap:", 0) == 0) {
        p.kind = Parsed::Kind::L2cap;
        parseBluetooth(address, a.substr(6), 1, 255, "PSM", p);
    } else if (a.rfind("l2cap-random:", 0) == 0) {
        p.kind = Parsed::Kind::L2cap;
        p.random = true;
        parseBluetooth(address, a.substr(13), 1, 255, "PSM", p);
    } else if (a.rfind("rfcomm:", 0) == 0) {
        p.kind = Parsed::Kind::Rfcomm;
        parseBluetooth(address, a.substr(7), 1, 30, "CHANNEL", p);
    } else {
        bad(address, "unknown link type");
    }
    return p;
}

}  // namespace

void checkLinkAddress(const std::string& address) { parse(address); }

std::unique_ptr<LinkTransport> connectLink(const std::string& address, std::size_t mtu,
                                           std::chrono::milliseconds timeout) {
    const Parsed p = parse(address);
    switch (p.kind) {
        case Parsed::Kind::Unix: return unixSeqpacketConnect(p.target, mtu);
        case Parsed::Kind::L2cap: {
            L2capOptions options;
            options.psm = static_cast<std::uint16_t>(p.port);
            options.mtu = static_cast<std::uint16_t>(mtu);
            return l2capConnect(p.target, p.random ? LeAddressType::Random : LeAddressType::Public,
                                options, timeout);
        }
        case Parsed::Kind::Rfcomm:
            return rfcommConnect(p.target, static_cast<std::uint8_t>(p.port), timeout, mtu);
    }
    bad(address, "unknown link type");
}

}  // namespace marq::link
