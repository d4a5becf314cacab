// `marq bench gateway`: the link protocol between handhelds and Bluetooth
// relay gateways on loopback (AF_UNIX SOCK_SEQPACKET, 512-byte frames as an
// LE link negotiates): round trips through a gateway with 7 handhelds on
// it, throughput per link, and lost/duplicated messages and resume times
// across forced roams and killed gateways (docs/gateway.md). Protocol only:
// no radio, no DDS behind the gateways (each relays into a counter and
// echoes an answer), so the relay's cost over direct DDS is not in here.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.h"
#include "commands.h"
#include "marq/base/command_line.h"
#include "marq/link/gateway_sessions.h"
#include "marq/link/handheld_link.h"
#include "marq/link/link_transport.h"

namespace marq::app {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string socketPath(const std::string& name) {
    return (std::filesystem::temp_directory_path() /
            ("marq-bench-gw-" + name + "-" + std::to_string(::getpid())))
        .string();
}

/// What the gateways publish for each other (DDS in marq-gatewayd).
struct Directory final : link::SessionDirectory {
    mutable std::mutex mutex;
    std::map<std::string, std::map<std::string, link::SessionRecord>> records;
    std::vector<link::SessionRecord> sessionsOf(std::string_view handheld) const override {
        const std::lock_guard lock(mutex);
        std::vector<link::SessionRecord> out;
        for (const auto& [gateway, byHandheld] : records) {
            const auto it = byHandheld.find(std::string(handheld));
            if (it != byHandheld.end()) out.push_back(it->second);
        }
        return out;
    }
};

/// Every message relayed, per handheld, in order: what a server applied.
struct Applied {
    std::mutex mutex;
    std::map<std::string, std::vector<std::uint32_t>> ids;
};

/// One gateway in its own thread: relays each message (its first 4 bytes
/// are its id) into `applied` and echoes the id back.
class Gateway final : public link::RelaySink {
public:
    Gateway(std::string name, Directory& directory, Applied& applied)
        : name_(std::move(name)),
          directory_(directory),
          applied_(applied),
          listener_(link::unixSeqpacketListen(socketPath(name_))),
          sessions_(*listener_, *this, &directory, link::GatewayOptions{name_}),
          thread_([this] { run(); }) {}
    ~Gateway() override {
        stop_ = true;
        thread_.join();
        std::filesystem::remove(socketPath(name_));
    }
    Gateway(const Gateway&) = delete;
    Gateway& operator=(const Gateway&) = delete;
    std::string address() const { return "unix:" + socketPath(name_); }

    void onUplink(const std::string& handheld, std::span<const std::byte> m) override {
        std::uint32_t id = 0;
        std::memcpy(&id, m.data(), 4);
        {
            const std::lock_guard lock(applied_.mutex);
            applied_.ids[handheld].push_back(id);
        }
        sessions_.send(handheld, m.first(4));
    }
    void onLinkUp(const std::string&, bool) override { publish(); }
    void onLinkDown(const std::string&) override { publish(); }

private:
    void publish() {
        const std::lock_guard lock(directory_.mutex);
        for (const link::SessionRecord& r : sessions_.records())
            directory_.records[name_][r.handheld] = r;
    }
    void run() {
        while (!stop_) {
            sessions_.poll();
            publish();
            ::usleep(50);
        }
    }

    std::string name_;
    Directory& directory_;
    Applied& applied_;
    std::unique_ptr<link::LinkListener> listener_;
    link::GatewaySessions sessions_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

struct Echoes final : link::MessageSink {
    std::vector<std::uint32_t> ids;
    void onMessage(std::span<const std::byte> m) override {
        std::uint32_t id = 0;
        std::memcpy(&id, m.data(), 4);
        ids.push_back(id);
    }
};

std::vector<std::byte> message(std::uint32_t id, std::size_t size) {
    std::vector<std::byte> m(std::max<std::size_t>(size, 4), std::byte{0x5a});
    std::memcpy(m.data(), &id, 4);
    return m;
}

link::HandheldOptions handheldOptions(const std::string& name) {
    link::HandheldOptions o;
    o.handheld = name;
    return o;
}

/// Lost and duplicated ids of one handheld, given it sent 0..sent-1.
void countLoss(const std::vector<std::uint32_t>& applied, std::uint32_t sent, std::uint64_t& lost,
               std::uint64_t& duplicated) {
    std::vector<int> times(sent, 0);
    for (const std::uint32_t id : applied)
        if (id < sent) ++times[id];
    for (const int t : times) {
        lost += t == 0 ? 1 : 0;
        duplicated += t > 1 ? static_cast<std::uint64_t>(t - 1) : 0;
    }
}

void printRow(const char* what, const std::string& value) {
    std::printf("| %-64s | %24s |\n", what, value.c_str());
}

std::string format(const char* fmt, double a, double b = 0) {
    char text[64];
    std::snprintf(text, sizeof(text), fmt, a, b);
    return text;
}

/// Round trips through one gateway carrying 7 handhelds, one request in
/// flight per handheld, all seven at once.
void roundTrips(int perHandheld) {
    Directory directory;
    Applied applied;
    Gateway gateway("rtt", directory, applied);
    const std::vector<std::string> at{gateway.address()};
    std::vector<std::unique_ptr<link::HandheldLink>> links;
    for (int i = 0; i < 7; ++i) {
        links.push_back(
            std::make_unique<link::HandheldLink>(handheldOptions("hh-" + std::to_string(i))));
        if (!links.back()->connect(at))
            throw Error("bench gateway: handheld " + std::to_string(i) + " was not linked");
    }
    std::vector<double> rtt;
    rtt.reserve(std::size_t{7} * static_cast<std::size_t>(perHandheld));
    std::vector<Echoes> echoes(7);
    std::vector<Clock::time_point> sentAt(7);
    std::vector<std::uint32_t> next(7, 0);
    std::vector<bool> waiting(7, false);
    const auto start = Clock::now();
    int done = 0;
    while (done < 7) {
        done = 0;
        for (std::size_t h = 0; h < 7; ++h) {
            link::HandheldLink& l = *links[h];
            if (!waiting[h] && next[h] < static_cast<std::uint32_t>(perHandheld)) {
                sentAt[h] = Clock::now();
                l.send(message(next[h], 200));
                waiting[h] = true;
            }
            l.pump(echoes[h]);
            if (waiting[h] && echoes[h].ids.size() > next[h]) {
                rtt.push_back(msSince(sentAt[h]));
                ++next[h];
                waiting[h] = false;
            }
            if (next[h] == static_cast<std::uint32_t>(perHandheld)) ++done;
        }
        if (msSince(start) > 60000) throw Error("bench gateway: round trips stalled");
    }
    std::vector<double> copy = rtt;
    printRow("7 handhelds on one gateway: round trip (200 B), p50 / p95 ms",
             format("%.3f / %.3f", percentileOf(copy, 0.5), percentileOf(rtt, 0.95)));
}

/// Bytes per second one link carries with the window full, alone and with
/// seven links busy on one gateway.
double throughput(int links, std::size_t bytesPerLink) {
    Directory directory;
    Applied applied;
    Gateway gateway("tput" + std::to_string(links), directory, applied);
    const std::vector<std::string> at{gateway.address()};
    std::vector<std::unique_ptr<link::HandheldLink>> hs;
    for (int i = 0; i < links; ++i) {
        hs.push_back(
            std::make_unique<link::HandheldLink>(handheldOptions("tp-" + std::to_string(i))));
        if (!hs.back()->connect(at)) throw Error("bench gateway: a throughput link was refused");
    }
    const std::size_t size = 1000;
    const std::uint32_t count = static_cast<std::uint32_t>(bytesPerLink / size);
    std::vector<std::uint32_t> next(static_cast<std::size_t>(links), 0);
    std::vector<Echoes> echoes(static_cast<std::size_t>(links));
    const std::vector<std::byte> payload = message(0, size);
    const auto start = Clock::now();
    for (bool busy = true; busy;) {
        busy = false;
        for (std::size_t h = 0; h < hs.size(); ++h) {
            while (next[h] < count && hs[h]->send(payload) == link::LinkEndpoint::Offer::Accepted)
                ++next[h];
            hs[h]->pump(echoes[h]);
            if (next[h] < count || !hs[h]->endpoint().idle()) busy = true;
        }
        if (msSince(start) > 60000) throw Error("bench gateway: throughput stalled");
    }
    const double seconds = msSince(start) / 1000.0;
    return static_cast<double>(count) * size / seconds;
}

/// Forced roams between two gateways with messages in flight at each.
void roams(int count, int kills) {
    Directory directory;
    Applied applied;
    auto a = std::make_unique<Gateway>("roam-a", directory, applied);
    auto b = std::make_unique<Gateway>("roam-b", directory, applied);
    const std::string aAddress = a->address(), bAddress = b->address();
    link::HandheldLink l(handheldOptions("roamer"));
    Echoes echoes;
    const std::vector<std::string> both{aAddress, bAddress};
    if (!l.connect(both)) throw Error("bench gateway: the roaming handheld was not linked");
    std::uint32_t sent = 0;
    std::vector<double> resume;
    resume.reserve(static_cast<std::size_t>(count));
    const auto sendSome = [&](int n) {
        for (int i = 0; i < n;) {
            if (l.send(message(sent, 300)) == link::LinkEndpoint::Offer::Accepted) {
                ++sent;
                ++i;
            }
            l.pump(echoes);
        }
    };
    // Resume: from dropping the old link to the new gateway having relayed
    // the first message the handheld sent after the drop.
    const auto relayedUpTo = [&](std::uint32_t id) {
        const std::lock_guard lock(applied.mutex);
        const auto& ids = applied.ids["roamer"];
        return std::find(ids.begin(), ids.end(), id) != ids.end();
    };
    const auto roamTo = [&](const std::string& address, std::vector<double>& times) {
        const auto t = Clock::now();
        if (!l.connect(std::span(&address, 1)))
            throw Error("bench gateway: roam to " + address + " failed");
        const std::uint32_t probe = sent;
        sendSome(1);
        while (!relayedUpTo(probe)) {
            l.pump(echoes);
            if (msSince(t) > 5000) throw Error("bench gateway: a resumed session relays nothing");
        }
        times.push_back(msSince(t));
    };
    for (int r = 0; r < count; ++r) {
        sendSome(5);
        roamTo(r % 2 == 0 ? bAddress : aAddress, resume);
    }
    // Killed gateways: the handheld's gateway dies with frames in flight.
    std::vector<double> killResume;
    for (int k = 0; k < kills; ++k) {
        sendSome(5);
        const bool onA = l.gateway() == aAddress;
        (onA ? a : b).reset();
        while (l.pump(echoes) != link::IoStatus::Closed) ::usleep(50);
        roamTo(onA ? bAddress : aAddress, killResume);
        (onA ? a : b) = std::make_unique<Gateway>(onA ? "roam-a" : "roam-b", directory, applied);
    }
    for (int i = 0; i < 200000 && !l.endpoint().idle(); ++i) {
        l.pump(echoes);
        ::usleep(50);
    }
    std::uint64_t lost = 0, duplicated = 0;
    {
        const std::lock_guard lock(applied.mutex);
        countLoss(applied.ids["roamer"], sent, lost, duplicated);
    }
    char what[96];
    std::snprintf(what, sizeof(what), "%d forced roams + %d killed gateways: lost / duplicated",
                  count, kills);
    printRow(what,
             format("%.0f / %.0f", static_cast<double>(lost), static_cast<double>(duplicated)));
    std::snprintf(what, sizeof(what), "  messages sent (5 in flight at each roam)");
    printRow(what, format("%.0f", sent));
    std::vector<double> copy = resume;
    printRow("resume on the neighbour after a roam, p50 / p95 ms",
             format("%.2f / %.2f", percentileOf(copy, 0.5), percentileOf(resume, 0.95)));
    if (!killResume.empty()) {
        copy = killResume;
        printRow("resume after the gateway was killed (50 ms settle), p50 / p95 ms",
                 format("%.1f / %.1f", percentileOf(copy, 0.5), percentileOf(killResume, 0.95)));
    }
}

}  // namespace

int benchGateway(int argc, char** argv) {
    ArgParser args("marq bench gateway",
                   "The handheld-gateway link protocol on loopback (AF_UNIX, 512-byte frames):\n"
                   "round trips with 7 handhelds per gateway, throughput per link, and lost or\n"
                   "duplicated messages and resume times across forced roams and killed gateways.");
    args.integerOption("round-trips", "N", "round trips per handheld (default 500)");
    args.integerOption("roams", "N", "forced roams between two gateways (default 1000)");
    args.integerOption("kills", "N", "gateways killed under the handheld (default 20)");
    args.integerOption("megabytes", "N", "bytes per link in the throughput rows (default 8 MB)");
    if (!args.parse(argc, argv)) return kExitOk;
    std::fputs(benchHeader("gateway", argc, argv).c_str(), stdout);
    std::printf("| %-64s | %24s |\n", "what (loopback, link protocol only)", "value");
    std::printf("|%s|%s|\n", std::string(66, '-').c_str(), std::string(26, '-').c_str());
    try {
        roundTrips(static_cast<int>(args.integer("round-trips", 500)));
        const auto bytes = static_cast<std::size_t>(args.integer("megabytes", 8)) << 20;
        printRow("throughput, one link alone (1000 B messages), MB/s",
                 format("%.1f", throughput(1, bytes) / 1e6));
        printRow("throughput per link, 7 links on one gateway, MB/s",
                 format("%.1f", throughput(7, bytes / 4) / 1e6));
        roams(static_cast<int>(args.integer("roams", 1000)),
              static_cast<int>(args.integer("kills", 20)));
    } catch (const Error& e) {
        std::fprintf(stderr, "marq bench gateway: %s\n", e.what());
        return kExitFailure;
    }
    return kExitOk;
}

}  // namespace marq::app
