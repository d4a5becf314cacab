// `marq state`: the engineer's client for marq-stated (docs/marq-stated.md):
// query and change the shared game state, watch it, dump and load it, run
// Muddleware scripts, and provision DDS Security.

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

#if MARQ_WITH_DDS
#include "marq/net/security_provisioning.h"
#include "marq/net/state_client.h"
#include "marq/net/state_transport.h"
#endif

namespace marq::app {
namespace {

constexpr const char* kUsage =
    "usage: marq state [options] COMMAND ARGS...\n"
    "\n"
    "Talks to the shared-state server (marq-stated) over DDS.\n"
    "\n"
    "commands:\n"
    "  get XPATH             elements' XML, or attribute values (XPATH ending in /@name)\n"
    "  set XPATH VALUE       update attributes; with --expect V (repeatable) only if\n"
    "                        each currently holds one of the V (the lock primitive)\n"
    "  add XPATH XML         append the element(s) XML under each selected element\n"
    "  rm XPATH              remove the selected elements (or attributes)\n"
    "  watch XPATH           print the selection each time it changes (--count N stops)\n"
    "  dump                  the whole document\n"
    "  load FILE.xml         replace the whole document by FILE.xml (one atomic batch)\n"
    "  script FILE.xml       register the Muddleware script(s) in FILE; --run NAME runs one\n"
    "  run NAME              run a registered script\n"
    "  provision DIR NAME... create the venue CA and DDS Security files for devices NAME\n"
    "                        ('server' gets the server's rights; docs/marq-stated.md)\n"
    "\n"
    "options:\n"
    "  --config FILE         read the 'dds:' section (default $MARQ_STATE_CONFIG)\n"
    "  --domain N            DDS domain id\n"
    "  --peer ADDR           unicast discovery peer (repeatable)\n"
    "  --interface NAME      network interface (repeatable)\n"
    "  --group G             interest group of this session (default 'default')\n"
    "  --first               only the first selected node (only-first-xpathitem)\n"
    "  --sync                watch: synchronous (piggybacked on replies) instead of pushed\n"
    "  --timeout MS          give up waiting for the server after MS (default 5000)\n"
    "  --no-security         disable DDS Security from the configuration\n"
    "  --json                one JSON object per result on stdout\n"
    "\n"
    "Exit status: 0 ok, 1 the operation failed (the message says why), 2 usage.\n";

struct Args {
    std::vector<std::string> positionals;
    std::map<std::string, std::vector<std::string>> options;
    bool has(const std::string& name) const { return options.count(name) != 0; }
    std::string value(const std::string& name, const std::string& fallback = {}) const {
        const auto it = options.find(name);
        return it == options.end() || it->second.empty() ? fallback : it->second.back();
    }
};

Args parseArgs(int argc, char** argv) {
    static const std::map<std::string, bool> kTakesValue = {
        {"config", true},       {"domain", true}, {"peer", true},   {"interface", true},
        {"group", true},        {"first", false}, {"sync", false},  {"timeout", true},
        {"json", false},        {"expect", true}, {"count", true},  {"run", true},
        {"no-security", false}, {"help", false},  {"devices", true}};
    Args args;
    for (int i = 0; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg.rfind("--", 0) != 0 || arg == "--") {
            args.positionals.push_back(arg);
            continue;
        }
        const std::string name = arg.substr(2);
        const auto spec = kTakesValue.find(name);
        if (spec == kTakesValue.end())
            throw Error("marq state: unknown option '" + arg + "' (see 'marq state --help')");
        if (!spec->second) {
            args.options[name];
            continue;
        }
        if (i + 1 >= argc) throw Error("marq state: " + arg + " needs a value");
        args.options[name].push_back(argv[++i]);
    }
    return args;
}

int provision(const Args& args);

#if MARQ_WITH_DDS

long parseNumber(const std::string& text, const std::string& what, long min, long max) {
    try {
        std::size_t used = 0;
        const long v = std::stol(text, &used);
        if (used == text.size() && v >= min && v <= max) return v;
    } catch (const std::exception&) {
    }
    throw Error("marq state: " + what + " must be a number in " + std::to_string(min) + ".." +
                std::to_string(max) + ", got '" + text + "'");
}

std::string readWholeFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error::inFile(path, "cannot open");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The last location step addresses an attribute ("/@name", "/attribute::name").
bool isAttributePath(const std::string& xpath) {
    const auto slash = xpath.find_last_of('/');
    const std::string last = slash == std::string::npos ? xpath : xpath.substr(slash + 1);
    return last.rfind('@', 0) == 0 || last.rfind("attribute::", 0) == 0;
}

void print(const net::Result& r, bool json, std::uint64_t index = 0, bool indexed = false) {
    if (json) {
        nlohmann::json j = {{"status", std::string(net::statusName(r.status))},
                            {"message", r.message},
                            {"values", r.values},
                            {"affected", r.affected}};
        if (indexed) j["index"] = index;
        std::cout << j.dump() << std::endl;
        return;
    }
    if (!r.ok()) {
        std::cerr << "marq state: " << net::statusName(r.status) << ": " << r.message << "\n";
        return;
    }
    for (const auto& v : r.values) std::cout << v << "\n";
    if (r.values.empty() && r.affected > 0) std::cerr << "ok: " << r.affected << " changed\n";
    std::cout.flush();
}

std::atomic<bool> stopWatching{false};
void requestStop(int) { stopWatching.store(true); }

int runClient(const Args& args) {
    const std::string& command = args.positionals.front();
    const auto need = [&](std::size_t n, const char* usage) {
        if (args.positionals.size() != n + 1)
            throw Error(std::string("marq state: usage: marq state ") + usage);
    };
    net::TransportConfig transport;
    const std::string configFile = args.value(
        "config", std::getenv("MARQ_STATE_CONFIG") ? std::getenv("MARQ_STATE_CONFIG") : "");
    if (!configFile.empty()) transport = net::loadTransportConfig(configFile);
    if (args.has("domain"))
        transport.domain = static_cast<int>(parseNumber(args.value("domain"), "--domain", 0, 230));
    if (args.has("peer")) transport.peers = args.options.at("peer");
    if (args.has("interface")) transport.interfaces = args.options.at("interface");
    if (args.has("no-security")) transport.security.enabled = false;
    const bool json = args.has("json");
    const bool first = args.has("first");

    net::ClientOptions options;
    options.group = args.value("group", "default");
    options.timeout = std::chrono::milliseconds(
        parseNumber(args.value("timeout", "5000"), "--timeout", 1, 3600000));
    auto connection = std::make_shared<net::StateConnection>(transport);
    net::StateClient client(connection, options);
    if (!connection->waitForServer(options.timeout)) {
        throw Error("marq state: no state server reachable on DDS domain " +
                    std::to_string(transport.domain) + " within " +
                    std::to_string(options.timeout.count()) + " ms");
    }

    if (command == "get") {
        need(1, "get XPATH");
        const std::string& xpath = args.positionals[1];
        const net::Result r = isAttributePath(xpath) ? client.getAttribute(xpath, first)
                                                     : client.getElement(xpath, first);
        print(r, json);
        return r.ok() ? 0 : 1;
    }
    if (command == "set") {
        need(2, "set XPATH VALUE [--expect V]...");
        std::vector<std::string> expected;
        if (args.has("expect")) expected = args.options.at("expect");
        const net::Result r =
            client.updateAttribute(args.positionals[1], args.positionals[2], expected, first);
        print(r, json);
        return r.ok() ? 0 : 1;
    }
    if (command == "add") {
        need(2, "add XPATH XML");
        const net::Result r = client.addElements(args.positionals[1], args.positionals[2], first);
        print(r, json);
        return r.ok() ? 0 : 1;
    }
    if (command == "rm") {
        need(1, "rm XPATH");
        const std::string& xpath = args.positionals[1];
        const net::Result r = isAttributePath(xpath) ? client.removeAttribute(xpath, first)
                                                     : client.removeElement(xpath, first);
        print(r, json);
        return r.ok() ? 0 : 1;
    }
    if (command == "dump") {
        need(0, "dump");
        const net::Result r = client.getElement("/");
        print(r, json);
        return r.ok() ? 0 : 1;
    }
    if (command == "load") {
        need(1, "load FILE.xml");
        const std::string xml = readWholeFile(args.positionals[1]);
        // One batch: remove the old root (if any), add the new one; a bad file
        // leaves the old document in place.
        const net::Result exists = client.getElementExists("/*");
        net::StateRequest request;
        if (exists.ok() && !exists.values.empty() && exists.values.front() == "true")
            request.removeElement("/*");
        request.addElement("/", xml);
        const net::BatchResult b = client.apply(request);
        if (!b.ok()) {
            print(b.results.back(), json);
            return 1;
        }
        if (json) print(b.results.back(), json);
        return 0;
    }
    if (command == "script") {
        need(1, "script FILE.xml [--run NAME]");
        const net::Result r = client.registerScript(readWholeFile(args.positionals[1]));
        if (!r.ok() || !args.has("run")) {
            print(r, json);
            return r.ok() ? 0 : 1;
        }
        const net::Result run = client.invokeScript(args.value("run"));
        print(run, json);
        return run.ok() ? 0 : 1;
    }
    if (command == "run") {
        need(1, "run NAME");
        const net::Result r = client.invokeScript(args.positionals[1]);
        print(r, json);
        return r.ok() ? 0 : 1;
    }
    if (command == "watch") {
        need(1, "watch XPATH [--count N] [--sync]");
        const long count =
            args.has("count") ? parseNumber(args.value("count"), "--count", 1, 1L << 40) : -1;
        long seen = 0;
        struct sigaction action {};
        action.sa_handler = requestStop;
        sigemptyset(&action.sa_mask);
        sigaction(SIGINT, &action, nullptr);
        sigaction(SIGTERM, &action, nullptr);
        const auto show = [&](const std::vector<std::string>& values) {
            ++seen;
            if (json) {
                std::cout
                    << nlohmann::json({{"xpath", args.positionals[1]}, {"values", values}}).dump()
                    << std::endl;
            } else {
                for (const auto& v : values) std::cout << v << "\n";
                if (values.empty()) std::cout << "(nothing selected)\n";
                std::cout << "--" << std::endl;
            }
        };
        const bool sync = args.has("sync");
        client.watch(args.positionals[1], sync ? net::WatchMode::Sync : net::WatchMode::Async,
                     show);
        // Ready: scripts that start a watcher and then change the state wait for this line.
        std::cerr << "watching " << args.positionals[1] << std::endl;
        auto lastPing = std::chrono::steady_clock::now();
        while (!stopWatching.load() && (count < 0 || seen < count)) {
            connection->wait(std::chrono::milliseconds(100));
            // Synchronous notes ride on replies: ask for them now and then.
            if (sync &&
                std::chrono::steady_clock::now() - lastPing > std::chrono::milliseconds(100)) {
                client.ping();
                lastPing = std::chrono::steady_clock::now();
            }
        }
        return 0;
    }
    throw Error("marq state: unknown command '" + command + "' (see 'marq state --help')");
}

#endif

}  // namespace

int commandState(int argc, char** argv) {
    const Args args = parseArgs(argc, argv);
    if (args.has("help") || (!args.positionals.empty() && args.positionals.front() == "help")) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    if (args.positionals.empty()) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    if (args.positionals.front() == "provision") return provision(args);
#if MARQ_WITH_DDS
    return runClient(args);
#else
    throw Error("marq state: this marq was built without Cyclone DDS (MARQ_WITH_DDS=OFF)");
#endif
}

namespace {
int provision(const Args& args) {
#if MARQ_WITH_DDS
    if (args.positionals.size() < 3)
        throw Error("marq state: usage: marq state provision DIR server DEVICE...");
    net::ProvisionOptions options;
    options.directory = args.positionals[1];
    options.devices.assign(args.positionals.begin() + 2, args.positionals.end());
    net::provisionVenue(options);
    if (args.has("json")) {
        std::cout << nlohmann::json(
                         {{"directory", options.directory.string()}, {"devices", options.devices}})
                         .dump()
                  << std::endl;
    } else {
        std::cout << "provisioned " << options.devices.size() << " device(s) in "
                  << options.directory.string()
                  << "; copy identity_ca.pem, permissions_ca.pem, governance.p7s and each "
                     "device's NAME.pem, NAME.key, NAME.permissions.p7s to it (never "
                     "identity_ca.key)\n";
    }
    return 0;
#else
    (void)args;
    throw Error(
        "marq state provision: this marq was built without Cyclone DDS (MARQ_WITH_DDS=OFF)");
#endif
}
}  // namespace

}  // namespace marq::app
