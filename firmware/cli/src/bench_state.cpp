// `marq bench state`: the thesis' Muddleware load test (5.8) on marq-stated.
// Simulated clients in a few processes each update their own element and
// watch a shared one at a frame rate; one driver updates the shared element
// with its send time. Reports the server's CPU, update-to-notification
// latency and lost updates for each client count.

#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.h"
#include "commands.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

#if MARQ_WITH_DDS
#include "marq/net/security_provisioning.h"
#include "marq/net/state_client.h"
#endif

namespace marq::app {

#if MARQ_WITH_DDS
namespace {

std::int64_t monotonicNs() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

struct WorkerResult {
    long sent = 0, acked = 0, failed = 0;
    long noticesExpected = 0, noticesSeen = 0;
    std::vector<double> latencyMs;
};

struct Plan {
    int clients = 200, processes = 4, domain = 0;
    double rate = 30, seconds = 10, warmup = 2;
    bool batch = true;
    std::string peer = "127.0.0.1", interface = "lo";
    /// With DDS Security: the venue provisioned for this run (server and one
    /// identity per worker process, "bench0"...); empty: `security: off`.
    std::filesystem::path venue;
};

std::string workerDevice(int worker) { return "bench" + std::to_string(worker); }

net::TransportConfig transportFor(const Plan& plan, int worker) {
    net::TransportConfig t;
    if (!plan.venue.empty())
        t.security = net::provisionedSecurity(plan.venue, workerDevice(worker));
    t.domain = plan.domain;
    t.peers = {plan.peer};
    t.interfaces = {plan.interface};
    t.lease = std::chrono::milliseconds(3000);
    t.maxParticipants = plan.processes + 4;
    return t;
}

/// One process' share of the clients; the result goes to `out`.
int runWorker(const Plan& plan, int worker, const std::string& out) {
    auto connection = std::make_shared<net::StateConnection>(transportFor(plan, worker));
    if (!connection->waitForServer(std::chrono::milliseconds(20000))) return 3;
    const int first = plan.clients * worker / plan.processes;
    const int last = plan.clients * (worker + 1) / plan.processes;
    struct Sim {
        std::unique_ptr<net::StateClient> client;
        std::string xpath;
        std::vector<std::pair<net::StateClient::Ticket, bool>> inFlight;  // (ticket, measured)
        long lastSeq = -1;
        long seen = 0, missed = 0;
    };
    std::vector<Sim> sims(static_cast<std::size_t>(last - first));
    WorkerResult result;
    bool measuring = false;
    for (int i = first; i < last; ++i) {
        Sim& sim = sims[static_cast<std::size_t>(i - first)];
        net::ClientOptions options;
        options.group = "bench";
        options.session = "bench-" + std::to_string(plan.domain) + "-" + std::to_string(i);
        options.timeout = std::chrono::milliseconds(20000);
        options.retry = std::chrono::milliseconds(3000);
        sim.client = std::make_unique<net::StateClient>(connection, options);
        sim.xpath = "/Game/C" + std::to_string(i) + "/@v";
        sim.client->watch(
            "/Game/Shared/@t", net::WatchMode::Async,
            [&sim, &result, &measuring](const auto& values) {
                // "SEQ:SENT_NS", written by the driver.
                if (values.empty()) return;
                const std::string& v = values.front();
                const auto colon = v.find(':');
                if (colon == std::string::npos) return;
                const long seq = std::stol(v.substr(0, colon));
                const std::int64_t sentAt = std::stoll(v.substr(colon + 1));
                if (seq <= sim.lastSeq) return;
                if (measuring && sim.lastSeq >= 0) {
                    sim.missed += seq - sim.lastSeq - 1;
                    ++sim.seen;
                    result.latencyMs.push_back(static_cast<double>(monotonicNs() - sentAt) / 1e6);
                }
                sim.lastSeq = seq;
            });
    }
    // Counts the results that arrived; true while some are still missing.
    const auto collect = [&] {
        bool missing = false;
        for (Sim& sim : sims) {
            auto& f = sim.inFlight;
            f.erase(std::remove_if(f.begin(), f.end(),
                                   [&](const auto& t) {
                                       auto r = sim.client->receive(t.first);
                                       if (!r) return false;
                                       if (t.second) (r->ok() ? result.acked : result.failed)++;
                                       return true;
                                   }),
                    f.end());
            missing = missing || !f.empty();
        }
        return missing;
    };
    const bool driver = worker == 0;
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / plan.rate));
    const auto start = std::chrono::steady_clock::now();
    const auto measureFrom =
        start + std::chrono::milliseconds(static_cast<long>(plan.warmup * 1000));
    const auto end =
        measureFrom + std::chrono::milliseconds(static_cast<long>(plan.seconds * 1000));
    long tick = 0;
    [[maybe_unused]] long sharedSent = 0;
    for (auto next = start; next < end; next += period, ++tick) {
        const auto now = std::chrono::steady_clock::now();
        if (!measuring && now >= measureFrom) measuring = true;
        // Send early in the frame...
        const auto sendFrame = [&] {
            for (Sim& sim : sims) {
                sim.inFlight.emplace_back(sim.client->send(net::StateRequest().updateAttribute(
                                              sim.xpath, std::to_string(tick))),
                                          measuring);
                if (measuring) ++result.sent;
            }
            if (driver) {
                sims.front().client->send(net::StateRequest().updateAttribute(
                    "/Game/Shared/@t", std::to_string(tick) + ":" + std::to_string(monotonicNs())));
                ++sharedSent;
            }
        };
        if (plan.batch) {
            // The process' sessions share one DDS write per frame.
            const net::StateConnection::Batch held = connection->batch();
            sendFrame();
        } else {
            sendFrame();
        }
        // ...collect late, after the frame's work (here: waiting for the next frame).
        do {
            connection->wait(std::chrono::milliseconds(2));
            collect();
        } while (std::chrono::steady_clock::now() < next + period);
        // A late frame is dropped, not made up for with a burst (as a frame loop does).
        const auto after = std::chrono::steady_clock::now();
        if (after > next + 2 * period) next = after - period;
        if (driver) sims.front().client->takeCompletions();
    }
    // Drain: every update must be acknowledged, every notice seen.
    const auto drainEnd = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    bool left = true;
    while (left && std::chrono::steady_clock::now() < drainEnd) {
        connection->wait(std::chrono::milliseconds(5));
        left = collect();
    }
    for (Sim& sim : sims) {
        result.noticesSeen += sim.seen;
        result.noticesExpected += sim.missed;
    }
    std::ofstream file(out);
    file << result.sent << " " << result.acked << " " << result.failed << " " << result.noticesSeen
         << " " << result.noticesExpected << " " << sharedSent << "\n";
    for (const double l : result.latencyMs) file << l << "\n";
    return file ? 0 : 4;
}

double processCpuSeconds(pid_t pid) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(stat)), {});
    const auto close = text.rfind(')');
    if (close == std::string::npos) return 0;
    std::istringstream fields(text.substr(close + 2));
    std::string skip;
    for (int i = 0; i < 11; ++i) fields >> skip;  // state .. cmajflt
    double utime = 0, stime = 0;
    fields >> utime >> stime;
    return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

std::string findServer(const std::string& given) {
    if (!given.empty()) return given;
    char self[4096] = {};
    if (::readlink("/proc/self/exe", self, sizeof self - 1) > 0) {
        const std::filesystem::path dir = std::filesystem::path(self).parent_path();
        for (const auto& candidate :
             {dir / "marq-stated", dir / "../../services/state/marq-stated"})
            if (std::filesystem::exists(candidate)) return candidate.lexically_normal().string();
    }
    return "marq-stated";
}

struct Row {
    int clients = 0;
    double cpuPercent = 0, clientCpuPercent = 0, p50 = 0, p99 = 0, updatesPerSecond = 0;
    long lost = 0, failed = 0, missed = 0, notices = 0;
};

Row measure(const Plan& plan, const std::string& server, const std::filesystem::path& scratch) {
    const std::filesystem::path dir =
        scratch / ("run" + std::to_string(plan.clients) + (plan.venue.empty() ? "-off" : "-on"));
    std::filesystem::create_directories(dir);
    {
        std::ofstream initial(dir / "initial.xml");
        initial << "<Game><Shared t='0'/>";
        for (int i = 0; i < plan.clients; ++i) initial << "<C" << i << " v='0'/>";
        initial << "</Game>";
        std::ofstream config(dir / "server.yaml");
        config << "dds:\n  domain: " << plan.domain << "\n  peers: [" << plan.peer
               << "]\n  interfaces: [" << plan.interface << "]\n  lease_ms: 3000\n"
               << "  max_participants: " << plan.processes + 4 << "\n";
        if (plan.venue.empty()) {
            config << "  security: off\n";
        } else {
            const net::SecurityConfig s = net::provisionedSecurity(plan.venue, "server");
            config << "  security:\n    identity_ca: " << s.identityCa.string()
                   << "\n    certificate: " << s.certificate.string()
                   << "\n    private_key: " << s.privateKey.string()
                   << "\n    permissions_ca: " << s.permissionsCa.string()
                   << "\n    governance: " << s.governance.string()
                   << "\n    permissions: " << s.permissions.string() << "\n";
        }
        config << "state:\n  directory: " << (dir / "state").string()
               << "\n  initial: " << (dir / "initial.xml").string() << "\n";
    }
    const pid_t serverPid = ::fork();
    if (serverPid == 0) {
        ::setenv("MARQ_LOG_LEVEL", "warning", 1);
        const std::string config = (dir / "server.yaml").string();
        ::execl(server.c_str(), server.c_str(), "--config", config.c_str(), nullptr);
        ::_exit(127);
    }
    std::vector<pid_t> workers;
    for (int w = 0; w < plan.processes; ++w) {
        const pid_t pid = ::fork();
        if (pid == 0) {
            setLogLevel(LogLevel::Warning);
            int code = 5;
            try {
                code = runWorker(plan, w, (dir / ("worker" + std::to_string(w))).string());
            } catch (const std::exception& e) {
                MARQ_LOG(Error) << "bench worker " << w << ": " << e.what();
            }
            ::_exit(code);
        }
        workers.push_back(pid);
    }
    // Server CPU over the measured window only (after setup and warm-up).
    std::this_thread::sleep_for(
        std::chrono::milliseconds(static_cast<long>(plan.warmup * 1000) + 1500));
    const auto clientCpu = [&] {
        double sum = 0;
        for (const pid_t pid : workers) sum += processCpuSeconds(pid);
        return sum;
    };
    const double cpu0 = processCpuSeconds(serverPid);
    const double clients0 = clientCpu();
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(
        std::chrono::milliseconds(static_cast<long>(plan.seconds * 1000) - 1000));
    const double cpu1 = processCpuSeconds(serverPid);
    const double clients1 = clientCpu();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Row row;
    row.clients = plan.clients;
    row.cpuPercent = 100.0 * (cpu1 - cpu0) / wall;
    row.clientCpuPercent = 100.0 * (clients1 - clients0) / wall;
    std::vector<double> latencies;
    long sent = 0, acked = 0;
    for (int w = 0; w < plan.processes; ++w) {
        int status = 0;
        ::waitpid(workers[static_cast<std::size_t>(w)], &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            ::kill(serverPid, SIGTERM);
            ::waitpid(serverPid, nullptr, 0);
            throw Error("marq bench state: worker " + std::to_string(w) + " failed (status " +
                        std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
        }
        std::ifstream in(dir / ("worker" + std::to_string(w)));
        long s = 0, a = 0, f = 0, n = 0, missed = 0, shared = 0;
        in >> s >> a >> f >> n >> missed >> shared;
        sent += s;
        acked += a;
        row.failed += f;
        row.missed += missed;
        row.notices += n;
        for (double l = 0; in >> l;) latencies.push_back(l);
    }
    ::kill(serverPid, SIGTERM);
    ::waitpid(serverPid, nullptr, 0);
    row.updatesPerSecond = static_cast<double>(sent) / plan.seconds;
    row.lost = sent - acked - row.failed;
    row.p50 = percentileOf(latencies, 0.50);
    row.p99 = percentileOf(latencies, 0.99);
    return row;
}

}  // namespace
#endif

int benchState(int argc, char** argv) {
    ArgParser args("marq bench state",
                   "Simulated clients in a few processes update their own element and watch a\n"
                   "shared one at a frame rate, against a marq-stated started for each count\n"
                   "(loopback, unicast discovery, fdatasync'ed journal). Prints the server's CPU,\n"
                   "the update-to-notification latency and lost updates.");
    args.option("clients", "N,N,...", "client counts to measure (default 200,1000)");
    args.integerOption("processes", "P", "client processes (default 4)");
    args.numberOption("rate", "HZ", "updates per client per second (default 30)");
    args.numberOption("seconds", "S", "measured seconds per count (default 10)");
    args.integerOption("domain", "ID", "DDS domain (default 200 + pid % 30)");
    args.option("server", "PATH", "marq-stated to run (default: beside marq, else PATH)");
    args.option("security", "off,on",
                "DDS Security for each count: off, on, or both side by side (default off)");
    args.flag("require-no-loss",
              "exit 1 when an update was lost or failed or a notice missed (the 1,000-client\n"
              "test)");
    args.flag("unbatched",
              "one DDS write per request instead of one per process and frame (what the\n"
              "server sees from as many single-session devices)");
    if (!args.parse(argc, argv)) return kExitOk;
#if MARQ_WITH_DDS
    Plan plan;
    plan.processes = static_cast<int>(args.integer("processes", 4));
    plan.rate = args.number("rate", 30);
    plan.seconds = args.number("seconds", 10);
    plan.batch = !args.has("unbatched");
    plan.domain = static_cast<int>(args.integer("domain", 200 + ::getpid() % 30));
    if (plan.processes < 1 || plan.processes > 16)
        throw args.usageError("marq bench state: --processes must be 1..16");
    if (plan.rate <= 0 || plan.rate > 1000)
        throw args.usageError("marq bench state: --rate must be in (0, 1000]");
    if (plan.seconds < 2) throw args.usageError("marq bench state: --seconds must be at least 2");
    std::vector<int> counts;
    std::stringstream list(args.value("clients").value_or("200,1000"));
    for (std::string item; std::getline(list, item, ',');) {
        const int n = std::atoi(item.c_str());
        if (n < plan.processes)
            throw args.usageError("marq bench state: --clients '" + item +
                                  "' must be at least --processes");
        counts.push_back(n);
    }
    const std::string server = findServer(args.value("server").value_or(""));
    char pattern[] = "/tmp/marq-bench-state-XXXXXX";
    if (::mkdtemp(pattern) == nullptr) throw Error::fromErrno("marq bench state: mkdtemp", errno);
    const std::filesystem::path scratch = pattern;
    std::fputs(benchHeader("state", argc, argv).c_str(), stdout);
    std::printf(
        "# %d client processes, %.0f Hz per client, %.0f s measured after %.0f s warm-up, %s, "
        "server %s\n",
        plan.processes, plan.rate, plan.seconds, plan.warmup,
        plan.batch ? "one DDS write per process and frame" : "one DDS write per request",
        server.c_str());
    std::vector<bool> securities;
    std::stringstream modes(args.value("security").value_or("off"));
    for (std::string item; std::getline(modes, item, ',');) {
        if (item != "off" && item != "on")
            throw args.usageError("marq bench state: --security takes off, on or off,on, not '" +
                                  item + "'");
        securities.push_back(item == "on");
    }
    std::printf(
        "| security | clients | updates/s | server CPU (%% of one core) | client processes CPU (%% "
        "of one "
        "core) | notify p50 ms | notify p99 ms | notifications | lost updates | failed | missed "
        "notices |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::fflush(stdout);
    if (std::find(securities.begin(), securities.end(), true) != securities.end()) {
        // The venue of this run: the server and one identity per worker.
        net::ProvisionOptions venue;
        venue.directory = scratch / "venue";
        venue.devices = {"server"};
        for (int w = 0; w < plan.processes; ++w) venue.devices.push_back(workerDevice(w));
        net::provisionVenue(venue);
    }
    long losses = 0;
    for (const int n : counts) {
        // Side by side: each count with every security mode in turn.
        for (const bool secure : securities) {
            plan.clients = n;
            plan.venue = secure ? scratch / "venue" : std::filesystem::path();
            const Row r = measure(plan, server, scratch);
            std::printf("| %s | %d | %.0f | %.1f | %.1f | %.2f | %.2f | %ld | %ld | %ld | %ld |\n",
                        secure ? "on" : "off", r.clients, r.updatesPerSecond, r.cpuPercent,
                        r.clientCpuPercent, r.p50, r.p99, r.notices, r.lost, r.failed, r.missed);
            std::fflush(stdout);
            losses += r.lost + r.failed + r.missed;
        }
    }
    std::error_code ignored;
    std::filesystem::remove_all(scratch, ignored);
    if (args.has("require-no-loss") && losses > 0) {
        MARQ_LOG(Error) << "marq bench state: " << losses
                        << " updates lost or failed, or notices missed";
        return kExitFailure;
    }
    return 0;
#else
    throw Error("marq bench state: this marq was built without Cyclone DDS (MARQ_WITH_DDS=OFF)");
#endif
}

}  // namespace marq::app
