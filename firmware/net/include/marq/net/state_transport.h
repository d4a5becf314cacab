#pragma once
/// \file
/// How the shared state reaches the network: the DDS domain, the unicast
/// peers (museum networks filter multicast, so discovery is unicast by
/// default), the interfaces and DDS Security. Server (marq-stated), device
/// clients and `marq state` read the same `dds:` section of a YAML file:
///
///     dds:
///       domain: 17
///       peers: [10.0.0.1, 10.0.0.2]      # unicast discovery; empty: multicast
///       interfaces: [eth0]               # default: Cyclone's choice
///       lease_ms: 5000                   # peers forget a silent participant after this
///       max_participants: 30             # per host: unicast discovery probes this many ports
///       security:                        # DDS Security (docs/marq-stated.md "Security"),
///         enabled: true                  # or `security: off` (development only)
///         identity_ca: /etc/marq/security/identity_ca.pem
///         certificate: /etc/marq/security/device.pem
///         private_key: /etc/marq/security/device.key
///         permissions_ca: /etc/marq/security/permissions_ca.pem
///         governance: /etc/marq/security/governance.p7s
///         permissions: /etc/marq/security/device.permissions.p7s

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace marq::net {

struct SecurityConfig {
    bool enabled = false;
    std::filesystem::path identityCa, certificate, privateKey;
    std::filesystem::path permissionsCa, governance, permissions;
    /// The file had a `security:` key (a mapping, or `security: off`). The
    /// server refuses to start without one (docs/marq-stated.md "Security").
    bool configured = false;
    /// Where the configuration turned security off ("FILE:LINE" of
    /// `security: off` or `enabled: false`), for the warning at every start.
    std::string disabledAt;
};

struct TransportConfig {
    int domain = 0;
    /// Unicast discovery peers (addresses or host names). Empty: multicast.
    std::vector<std::string> peers;
    /// Network interfaces (names or addresses); empty lets Cyclone choose.
    std::vector<std::string> interfaces;
    std::chrono::milliseconds lease{5000};
    int maxParticipants = 30;
    /// Topic names start with this, so two games can share a domain.
    std::string topicPrefix = "marq";
    SecurityConfig security;
};

/// The Cyclone DDS configuration (XML) for `config`.
std::string cycloneConfigXml(const TransportConfig& config);

/// Reads the `dds:` mapping of a YAML file (absent: the defaults). Throws
/// marq::Error naming the file, line and key for anything malformed.
TransportConfig loadTransportConfig(const std::filesystem::path& yamlFile);

}  // namespace marq::net
