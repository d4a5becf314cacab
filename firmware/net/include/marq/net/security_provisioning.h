#pragma once
/// \file
/// DDS Security provisioning for a venue (`marq state provision`,
/// docs/marq-stated.md "Security"): the venue CA, one identity certificate
/// and key per device, the governance document (every topic authenticated
/// and encrypted, no unauthenticated participants) and one permissions
/// document per device saying which topics it may write, all signed by the
/// venue CA (S/MIME, as the DDS Security specification requires). Uses the
/// openssl command-line tool (package openssl).
///
/// Roles: the device named "server" may write replies and notices and read
/// requests; every other device may write requests and telemetry and read
/// replies, notices and telemetry. So a device cannot forge a notice, and a
/// laptop without a certificate from the venue CA cannot join at all.

#include <filesystem>
#include <string>
#include <vector>

#include "marq/net/state_transport.h"

namespace marq::net {

struct ProvisionOptions {
    std::filesystem::path directory;
    /// Device names (letters, digits, '-', '_'); "server" gets the server's rights.
    std::vector<std::string> devices;
    std::string topicPrefix = "marq";
    /// An existing CA in `directory` is reused (adding devices later);
    /// otherwise one is created.
    int validDays = 3650;
};

/// Creates the files; throws marq::Error naming the openssl step that failed.
void provisionVenue(const ProvisionOptions& options);

/// The security part of a transport for `device` provisioned in `directory`.
SecurityConfig provisionedSecurity(const std::filesystem::path& directory,
                                   const std::string& device);

}  // namespace marq::net
