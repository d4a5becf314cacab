#include <string_view>

#include "marq/net/state_document.h"
#include "marq/net/state_transport.h"
#include "yaml_reader.h"

namespace marq::net {
namespace {

std::string fileUri(const std::filesystem::path& path) {
    return "file:" + xmlEscaped(std::filesystem::absolute(path).string());
}

}  // namespace

std::string cycloneConfigXml(const TransportConfig& config) {
    std::string xml = "<CycloneDDS><Domain id=\"any\"><General>";
    if (!config.interfaces.empty()) {
        xml += "<Interfaces>";
        for (const auto& name : config.interfaces) {
            // Addresses and interface names are told apart by their first character.
            const bool address =
                !name.empty() && (std::isdigit(static_cast<unsigned char>(name[0])) != 0);
            xml += std::string("<NetworkInterface ") + (address ? "address" : "name") + "=\"" +
                   xmlEscaped(name) + "\"/>";
        }
        xml += "</Interfaces>";
    }
    xml += config.peers.empty() ? "<AllowMulticast>default</AllowMulticast>"
                                : "<AllowMulticast>false</AllowMulticast>";
    xml += "<MaxMessageSize>65500B</MaxMessageSize>";
    xml += "</General><Discovery>";
    xml += "<LeaseDuration>" + std::to_string(config.lease.count()) + " ms</LeaseDuration>";
    if (!config.peers.empty()) {
        xml += "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" +
               std::to_string(config.maxParticipants) + "</MaxAutoParticipantIndex><Peers>";
        for (const auto& peer : config.peers) xml += "<Peer address=\"" + xmlEscaped(peer) + "\"/>";
        xml += "</Peers>";
    }
    xml += "</Discovery>";
    // A connection's requests of one frame, and the server's replies to it
    // of one group commit, travel as one sample of tens of kilobytes.
    // Cyclone's defaults (14 KB messages, a writer blocked once 30 KB are
    // unacknowledged, growing to 500 KB) turn that into many small packets
    // and stalled writers; these let a sample go out in a few packets and
    // a writer keep a frame or two in flight.
    xml +=
        "<Internal><Watermarks><WhcHighInit>1 MB</WhcHighInit><WhcHigh>4 MB</WhcHigh>"
        "</Watermarks><SocketReceiveBufferSize min=\"default\" max=\"4 MB\"/>"
        "<SocketSendBufferSize min=\"default\" max=\"4 MB\"/></Internal>";
    if (config.security.enabled) {
        const SecurityConfig& s = config.security;
        // The plugin names resolve through Debian's patched loader path
        // (docs: dependencies.md, "DDS Security is built").
        xml +=
            "<Security><Authentication>"
            "<Library path=\"dds_security_auth\" initFunction=\"init_authentication\" "
            "finalizeFunction=\"finalize_authentication\"/>"
            "<IdentityCA>" +
            fileUri(s.identityCa) +
            "</IdentityCA>"
            "<IdentityCertificate>" +
            fileUri(s.certificate) +
            "</IdentityCertificate>"
            "<PrivateKey>" +
            fileUri(s.privateKey) +
            "</PrivateKey>"
            "</Authentication><AccessControl>"
            "<Library path=\"dds_security_ac\" initFunction=\"init_access_control\" "
            "finalizeFunction=\"finalize_access_control\"/>"
            "<PermissionsCA>" +
            fileUri(s.permissionsCa) +
            "</PermissionsCA>"
            "<Governance>" +
            fileUri(s.governance) +
            "</Governance>"
            "<Permissions>" +
            fileUri(s.permissions) +
            "</Permissions>"
            "</AccessControl><Cryptographic>"
            "<Library path=\"dds_security_crypto\" initFunction=\"init_crypto\" "
            "finalizeFunction=\"finalize_crypto\"/>"
            "</Cryptographic></Security>";
    }
    xml += "</Domain></CycloneDDS>";
    return xml;
}

namespace detail {

TransportConfig parseTransport(const YamlReader& r, const YAML::Node& dds) {
    TransportConfig config;
    if (!dds || dds.IsNull()) return config;
    r.onlyKeys(dds, "dds",
               {"domain", "peers", "interfaces", "lease_ms", "max_participants", "topic_prefix",
                "security"});
    // Cyclone limits domain ids to 0..230 (its access control rejects more).
    if (dds["domain"])
        config.domain = static_cast<int>(r.integer(dds["domain"], "dds.domain", 0, 230));
    if (dds["peers"]) config.peers = r.strings(dds["peers"], "dds.peers");
    if (dds["interfaces"]) config.interfaces = r.strings(dds["interfaces"], "dds.interfaces");
    if (dds["lease_ms"])
        config.lease =
            std::chrono::milliseconds(r.integer(dds["lease_ms"], "dds.lease_ms", 200, 600000));
    if (dds["max_participants"])
        config.maxParticipants =
            static_cast<int>(r.integer(dds["max_participants"], "dds.max_participants", 1, 120));
    if (dds["topic_prefix"]) {
        config.topicPrefix =
            r.scalar<std::string>(dds["topic_prefix"], "dds.topic_prefix", "a string");
        for (const char c : config.topicPrefix) {
            if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_' && c != '/')
                r.fail(dds["topic_prefix"],
                       "'dds.topic_prefix' may hold letters, digits, '_' and '/' only");
        }
    }
    const auto where = [&](const YAML::Node& node) {
        return r.file().string() + ":" + std::to_string(node.Mark().line + 1);
    };
    if (const YAML::Node sec = dds["security"]; sec && sec.IsScalar()) {
        if (sec.Scalar() != "off")
            r.fail(sec,
                   "'dds.security' is either 'off' or a mapping (identity_ca, certificate, "
                   "...; docs/marq-stated.md \"Security\"), not '" +
                       sec.Scalar().substr(0, 40) + "'");
        config.security.configured = true;
        config.security.disabledAt = where(sec);
    } else if (sec) {
        r.onlyKeys(sec, "dds.security",
                   {"enabled", "identity_ca", "certificate", "private_key", "permissions_ca",
                    "governance", "permissions"});
        SecurityConfig& s = config.security;
        s.enabled = sec["enabled"]
                        ? r.scalar<bool>(sec["enabled"], "dds.security.enabled", "true or false")
                        : true;
        const auto need = [&](const char* key, std::filesystem::path& out) {
            if (!sec[key]) {
                if (s.enabled) r.fail(sec, std::string("dds.security needs '") + key + "'");
                return;
            }
            out = r.path(sec[key], std::string("dds.security.") + key);
        };
        need("identity_ca", s.identityCa);
        need("certificate", s.certificate);
        need("private_key", s.privateKey);
        need("permissions_ca", s.permissionsCa);
        need("governance", s.governance);
        need("permissions", s.permissions);
        s.configured = true;
        if (!s.enabled) s.disabledAt = where(sec["enabled"]);
    }
    return config;
}

}  // namespace detail

TransportConfig loadTransportConfig(const std::filesystem::path& yamlFile) {
    const detail::YamlReader reader(yamlFile);
    const YAML::Node root = reader.load();
    if (!root || root.IsNull()) return {};
    if (!root.IsMap()) reader.fail(root, "the configuration must be a mapping");
    return detail::parseTransport(reader, root["dds"]);
}

}  // namespace marq::net
