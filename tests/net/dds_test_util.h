#pragma once
/// \file
/// Shared by the DDS tests: a real marq-stated process on loopback, a domain
/// id of this test's own, and the skip under qemu-user.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "marq/net/security_provisioning.h"
#include "marq/net/state_transport.h"
#include "net_test_util.h"
#include "support/run_program.h"

namespace marq::net::test {

/// Cyclone DDS cannot run under qemu-user (dependencies.md §1): setting
/// IP_MULTICAST_IF fails with "Unsupported", and with multicast off the
/// process spins at 100 % CPU without delivering. The emulated board (hil/)
/// runs full-system QEMU instead.
#define MARQ_SKIP_DDS_UNDER_EMULATOR()                                                       \
    do {                                                                                     \
        if (!std::string(MARQ_EMULATOR).empty())                                             \
            GTEST_SKIP() << "Cyclone DDS does not work under qemu-user (IP_MULTICAST_IF "    \
                            "unsupported; with multicast off it spins without delivering); " \
                            "DDS runs on the emulated board (hil/)";                         \
    } while (0)

/// A domain id for this test process only (each gtest case runs in its own
/// process): parallel tests never see each other's traffic. A test's helper
/// process (another identity needs another process) is given its parent's
/// in MARQ_TEST_DOMAIN.
inline int testDomain() {
    if (const char* given = std::getenv("MARQ_TEST_DOMAIN")) return std::atoi(given);
    return 1 + static_cast<int>(::getpid() % 220);
}

/// Loopback only, unicast discovery, a short lease so a killed server is
/// noticed within a second.
inline TransportConfig loopbackTransport(int domain = testDomain()) {
    TransportConfig t;
    t.domain = domain;
    t.peers = {"127.0.0.1"};
    t.interfaces = {"lo"};
    t.lease = std::chrono::milliseconds(1000);
    t.maxParticipants = 12;
    return t;
}

/// A venue provisioned into `dir` as `marq state provision DIR server
/// DEVICES...` makes it: the CA, "server" and each device's identity and
/// signed permissions (docs/marq-stated.md "Security").
inline void provisionTestVenue(const std::filesystem::path& dir, std::vector<std::string> devices) {
    ProvisionOptions options;
    options.directory = dir;
    options.devices = {"server"};
    options.devices.insert(options.devices.end(), devices.begin(), devices.end());
    provisionVenue(options);
}

/// The `security:` lines of a `dds:` section for `s`.
inline std::string securityYaml(const SecurityConfig& s) {
    return "  security:\n    identity_ca: " + s.identityCa.string() +
           "\n    certificate: " + s.certificate.string() +
           "\n    private_key: " + s.privateKey.string() +
           "\n    permissions_ca: " + s.permissionsCa.string() +
           "\n    governance: " + s.governance.string() +
           "\n    permissions: " + s.permissions.string() + "\n";
}

/// marq-stated as a child process with its own state directory.
class ServerProcess {
public:
    /// `extraYaml` goes into the `dds:` section, `stateYaml` into `state:`.
    /// Without a `security:` key in `extraYaml` the server says
    /// `security: off` (it refuses to start with neither).
    explicit ServerProcess(std::filesystem::path stateDir, int domain = testDomain(),
                           std::string extraYaml = {}, std::string stateYaml = {})
        : stateDir_(std::move(stateDir)), domain_(domain) {
        config_ = stateDir_.parent_path() / (stateDir_.filename().string() + ".yaml");
        if (extraYaml.find("  security:") == std::string::npos) extraYaml += "  security: off\n";
        std::ofstream(config_) << "dds:\n  domain: " << domain_
                               << "\n  peers: [127.0.0.1]\n  interfaces: [lo]\n  lease_ms: 1000\n"
                                  "  max_participants: 12\n"
                               << extraYaml << "state:\n  directory: " << stateDir_.string()
                               << "\n  snapshot_every: 50\n"
                               << stateYaml;
    }
    ~ServerProcess() { stop(SIGKILL); }
    ServerProcess(const ServerProcess&) = delete;
    ServerProcess& operator=(const ServerProcess&) = delete;

    void start() {
        ++starts_;
        tag_ = "marq-stated-" + std::to_string(::getpid()) + "-" + std::to_string(starts_);
        pid_ = marq::testing::startProgram({MARQ_STATED_BINARY, "--config", config_.string()},
                                           {{"MARQ_LOG_LEVEL", "info"}}, tag_);
    }
    /// SIGTERM: clean stop (exit 0 expected); SIGKILL: a crash.
    marq::testing::ProgramResult stop(int signal = SIGTERM) {
        if (pid_ <= 0) return {};
        ::kill(pid_, signal);
        const pid_t pid = pid_;
        pid_ = -1;
        return marq::testing::waitProgram(pid, tag_);
    }
    bool running() const {
        if (pid_ <= 0) return false;
        int status = 0;
        return ::waitpid(pid_, &status, WNOHANG) == 0;
    }
    const std::filesystem::path& configFile() const { return config_; }

private:
    std::filesystem::path stateDir_, config_;
    int domain_;
    pid_t pid_ = -1;
    int starts_ = 0;
    std::string tag_;
};

/// Polls `done` until true or the timeout; returns its last value.
template <typename Pred>
bool eventually(Pred done, std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
        if (std::chrono::steady_clock::now() >= deadline) return done();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
}

}  // namespace marq::net::test
