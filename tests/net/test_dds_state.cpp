// The shared state over real DDS traffic: marq-stated runs as its own
// process, clients talk to it over loopback (unicast discovery, a domain id
// per test process).

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "dds_test_util.h"
#include "marq/base/error.h"
#include "marq/net/dds_entity.h"
#include "marq/net/security_provisioning.h"
#include "marq/net/shared_element.h"
#include "marq/net/state_client.h"
#include "marq/net/telemetry.h"
#include "marq/net/wire.h"
#include "marq_state.h"
#include "state_protocol.h"

namespace marq::net {
namespace {

using std::chrono::milliseconds;
using test::eventually;
using test::loopbackTransport;
using test::ScratchDir;
using test::ServerProcess;

std::shared_ptr<StateConnection> connect(const TransportConfig& transport = loopbackTransport()) {
    auto connection = std::make_shared<StateConnection>(transport);
    EXPECT_TRUE(connection->waitForServer(milliseconds(10000))) << "no server within 10 s";
    return connection;
}

ClientOptions inGroup(const std::string& group) {
    ClientOptions o;
    o.group = group;
    o.timeout = milliseconds(8000);
    return o;
}

struct RawRequest {
    std::uint64_t id = 0, answeredBelow = 0, after = 0;
    std::string body;
    std::string group = "default";
};

struct RawReply {
    bool outOfOrder = false;
    BatchResult result;
};

/// Speaks the wire protocol directly, for requests the client library would
/// never send in that order or shape.
class RawSession {
public:
    /// Writes as `device` (its partition; with security on, the transport's
    /// certificate must be that device's) and reads replies in its partition.
    explicit RawSession(std::string session, TransportConfig transport = loopbackTransport(),
                        const std::string& device = "raw", const std::string& connection = "raw")
        : replyTo(protocol::replyPartition(device, connection)),
          session_(std::move(session)),
          connection_(connection),
          transport_(std::move(transport)),
          participant_(dds::Domain::acquire(transport_.domain, cycloneConfigXml(transport_)),
                       dds::Qos()),
          requestTopic_(dds::createTopic(participant_, marq_state_RequestBatch_desc,
                                         protocol::requestTopic("marq"), protocol::requestQos())),
          replyTopic_(dds::createTopic(participant_, marq_state_ReplyBatch_desc,
                                       protocol::replyTopic("marq"), protocol::replyWriterQos())),
          publisher_(dds::createPublisher(
              participant_, dds::Qos().partitions({protocol::devicePartition(device)}))),
          writer_(publisher_.get(), requestTopic_, protocol::requestQos()),
          subscriber_(dds::createSubscriber(participant_, dds::Qos().partitions({replyTo}))),
          replies_(subscriber_.get(), replyTopic_, protocol::replyReaderQos()) {
        EXPECT_TRUE(eventually([&] { return writer_.matchedReaders() > 0; }));
    }

    /// One sample holding `requests`, in order.
    void send(const std::vector<RawRequest>& requests, const std::string& to) {
        std::vector<marq_state_Request> raw(requests.size());
        for (std::size_t i = 0; i < requests.size(); ++i) {
            marq_state_Request& r = raw[i];
            r.session = protocol::cstr(session_);
            r.id = requests[i].id;
            r.answered_below = requests[i].answeredBelow;
            r.after = requests[i].after;
            r.group = protocol::cstr(requests[i].group);
            r.text = protocol::cstr(empty_);
            r.body = protocol::octetsOf(requests[i].body);
        }
        marq_state_RequestBatch sample{};
        sample.connection = protocol::cstr(connection_);
        sample.reply_to = protocol::cstr(to);
        sample.requests._length = sample.requests._maximum = static_cast<uint32_t>(raw.size());
        sample.requests._buffer = raw.data();
        sample.requests._release = false;
        writer_.write(sample);
    }
    void send(const std::vector<RawRequest>& requests) { send(requests, replyTo); }

    /// Waits for `count` replies, by request id.
    std::map<std::uint64_t, RawReply> collect(std::size_t count) {
        std::map<std::uint64_t, RawReply> got = tryCollect(count, milliseconds(5000));
        EXPECT_GE(got.size(), count) << got.size() << " of " << count << " replies";
        return got;
    }
    std::map<std::uint64_t, RawReply> tryCollect(std::size_t count, milliseconds timeout) {
        std::map<std::uint64_t, RawReply> got;
        eventually(
            [&] {
                replies_.take([&](const marq_state_ReplyBatch& b, const dds_sample_info_t&) {
                    for (std::uint32_t i = 0; i < b.replies._length; ++i) {
                        const marq_state_Reply& r = b.replies._buffer[i];
                        RawReply& reply = got[r.id];
                        reply.outOfOrder = r.out_of_order;
                        if (!r.out_of_order)
                            reply.result = decodeBatchResult(protocol::bytesOf(r.body));
                    }
                });
                return got.size() >= count;
            },
            timeout);
        return got;
    }

    const std::string replyTo;

private:
    std::string session_, connection_, empty_;
    TransportConfig transport_;
    dds::Participant participant_;
    dds::Entity requestTopic_, replyTopic_, publisher_;
    dds::Writer<marq_state_RequestBatch> writer_;
    dds::Entity subscriber_;
    dds::Reader<marq_state_ReplyBatch> replies_;
};

class DdsState : public ::testing::Test {
protected:
    void SetUp() override {
        MARQ_SKIP_DDS_UNDER_EMULATOR();
        server_ = std::make_unique<ServerProcess>(dir_.path() / "state");
        server_->start();
    }
    ScratchDir dir_;
    std::unique_ptr<ServerProcess> server_;
};

TEST_F(DdsState, SingleOperationsRoundTripAndTheServerStopsCleanly) {
    auto connection = connect();
    StateClient client(connection, inGroup("default"));
    ASSERT_TRUE(client.addElement("/", test::kDungeonXml).ok());
    const Result hp = client.getAttribute("/Game/Enemy[@name='Dragon']/@hp");
    ASSERT_TRUE(hp.ok()) << hp.message;
    EXPECT_EQ(hp.values, std::vector<std::string>{"120"});
    EXPECT_TRUE(client.updateAttribute("/Game/Enemy[@name='Dragon']/@state", "dead").ok());
    EXPECT_EQ(client.getAttribute("/Game/Enemy[@name='Dragon']/@state").values,
              std::vector<std::string>{"dead"});
    const auto stopped = server_->stop(SIGTERM);
    EXPECT_EQ(stopped.exitCode, 0) << stopped.err;
    EXPECT_NE(stopped.err.find("stopping at unit 2"), std::string::npos) << stopped.err;
}

TEST_F(DdsState, MultiOperationRequestIsSentEarlyAndCollectedLate) {
    auto connection = connect();
    StateClient client(connection, inGroup("default"));
    ASSERT_TRUE(client.addElement("/", test::kDungeonXml).ok());
    StateRequest request;
    request.updateAttribute("/Game/Player[@name='ann']/@x", "4")
        .addElement("/Game/Player[@name='ann']/Inventory", "<Item kind='sword'/>")
        .getElement("/Game/Player[@name='ann']");
    const StateClient::Ticket ticket = client.send(request);
    // Nothing blocks: the frame goes on while the reply travels.
    std::optional<BatchResult> result;
    ASSERT_TRUE(eventually([&] {
        connection->poll();
        return (result = client.receive(ticket)).has_value();
    }));
    ASSERT_TRUE(result->ok());
    ASSERT_EQ(result->results.size(), 3u);
    EXPECT_EQ(result->results[2].values.front(),
              "<Player name=\"ann\" x=\"4\" y=\"0\"><Inventory><Item "
              "kind=\"sword\"/></Inventory></Player>");
    EXPECT_FALSE(client.receive(ticket).has_value()) << "a result is handed out once";
}

struct BossEnemy : SharedElement {
    explicit BossEnemy(StateClient& c) : SharedElement(c, "/MyApp/Boss") {}
    SharedAttribute<std::string> name{*this, "name"};
    SharedAttribute<int> healthpoints{*this, "healthpoints"};
    SharedAttribute<bool> active{*this, "active"};
};

TEST_F(DdsState, TypedProxiesShareAnElementBetweenClients) {
    auto connection = connect();
    StateClient a(connection, inGroup("default"));
    ASSERT_TRUE(
        a.addElement("/", "<MyApp><Boss name='Dragon' healthpoints='120' active='true'/></MyApp>")
            .ok());
    BossEnemy mine(a);
    EXPECT_EQ(mine.name.get(), "Dragon");
    EXPECT_EQ(static_cast<int>(mine.healthpoints), 120);
    EXPECT_TRUE(mine.active.get());

    auto other = std::make_shared<StateConnection>(loopbackTransport());
    ASSERT_TRUE(other->waitForServer(milliseconds(10000)));
    StateClient b(other, inGroup("default"));
    BossEnemy theirs(b);
    mine.healthpoints = 100;
    mine.active = false;
    ASSERT_TRUE(eventually([&] {
        connection->poll();
        other->poll();
        return theirs.healthpoints.get() == 100 && !theirs.active.get();
    }));
    EXPECT_EQ(b.getAttribute("/MyApp/Boss/@healthpoints").values, std::vector<std::string>{"100"});
}

TEST_F(DdsState, LateJoinerSeesTheCurrentStateWithoutAsking) {
    {
        auto connection = connect();
        StateClient writer(connection, inGroup("hall"));
        ASSERT_TRUE(writer.addElement("/", "<Game round='1'/>").ok());
        int calls = 0;
        std::vector<std::string> rounds;
        writer.watch("/Game/@round", WatchMode::Async, [&](const auto& v) {
            ++calls;
            rounds.push_back(v.at(0));
        });
        for (const char* round : {"2", "3"})
            ASSERT_TRUE(writer.updateAttribute("/Game/@round", round).ok());
        ASSERT_TRUE(eventually([&] {
            connection->poll();
            return calls >= 2;
        }));
        EXPECT_EQ(rounds, (std::vector<std::string>{"2", "3"}));
    }
    // A participant joining afterwards, that sends nothing at all, reads the
    // last notice of the group from the transient-local topic.
    const TransportConfig transport = loopbackTransport();
    dds::Participant participant(
        dds::Domain::acquire(transport.domain, cycloneConfigXml(transport)), dds::Qos());
    const dds::Entity topic =
        dds::createTopic(participant, marq_state_Notice_desc, protocol::noticeTopic("marq"),
                         protocol::noticeWriterQos());
    const dds::Entity subscriber = dds::createSubscriber(
        participant, dds::Qos().partitions({protocol::groupPartition("hall")}));
    const dds::Reader<marq_state_Notice> reader(subscriber.get(), topic,
                                                protocol::noticeReaderQos());
    std::vector<std::string> seen;
    ASSERT_TRUE(eventually([&] {
        reader.take([&](const marq_state_Notice& n, const dds_sample_info_t&) {
            seen.assign({protocol::str(n.xpath), protocol::str(n.values._buffer[0])});
        });
        return !seen.empty();
    })) << "no transient-local notice for the late joiner";
    EXPECT_EQ(seen, (std::vector<std::string>{"/Game/@round", "3"}));
    // And a late client's watch starts from the current value.
    auto connection = connect();
    StateClient late(connection, inGroup("hall"));
    late.watch("/Game/@round", WatchMode::Async, [](const auto&) {});
    EXPECT_EQ(late.replica("/Game/@round"), std::vector<std::string>{"3"});
}

TEST_F(DdsState, TwoProcessesRacingForALockExactlyOneWins) {
    auto connection = connect();
    StateClient setup(connection, inGroup("default"));
    ASSERT_TRUE(setup.addElement("/", test::kDungeonXml).ok());
    const std::string domain = std::to_string(test::testDomain());
    for (int round = 0; round < 3; ++round) {
        ASSERT_TRUE(setup.updateAttribute("/Game/Key/@holder", "none").ok());
        std::vector<pid_t> racers;
        std::vector<std::string> tags;
        for (const char* who : {"ann", "bob"}) {
            tags.push_back(std::string("race-") + who + std::to_string(round));
            racers.push_back(marq::testing::startProgram(
                {MARQ_BINARY, "state", "--domain", domain, "--peer", "127.0.0.1", "--interface",
                 "lo", "--json", "set", "/Game/Key/@holder", who, "--expect", "none"},
                {}, tags.back()));
        }
        int winners = 0, losers = 0;
        for (std::size_t i = 0; i < racers.size(); ++i) {
            const auto r = marq::testing::waitProgram(racers[i], tags[i]);
            if (r.exitCode == 0 && r.out.find("\"status\":\"Ok\"") != std::string::npos) ++winners;
            if (r.exitCode == 1 &&
                r.out.find("\"status\":\"ConditionFailed\"") != std::string::npos)
                ++losers;
            ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.err;
        }
        EXPECT_EQ(winners, 1) << "round " << round;
        EXPECT_EQ(losers, 1) << "round " << round;
        const auto holder = setup.getAttribute("/Game/Key/@holder").values;
        ASSERT_EQ(holder.size(), 1u);
        EXPECT_TRUE(holder[0] == "ann" || holder[0] == "bob") << holder[0];
    }
}

TEST_F(DdsState, BatchStopsAtTheFirstFailureAndAppliesNothing) {
    auto connection = connect();
    StateClient client(connection, inGroup("default"));
    ASSERT_TRUE(client.addElement("/", test::kDungeonXml).ok());
    StateRequest request;
    request.addElement("/Game", "<Torch lit='yes'/>")
        .updateAttribute("/Game/Key/@holder", "ann", {"bob"})  // fails: held by none
        .addElement("/Game", "<Chest/>");
    const BatchResult b = client.apply(request);
    EXPECT_EQ(b.status, Status::ConditionFailed);
    EXPECT_EQ(b.failedIndex, 1u);
    ASSERT_EQ(b.results.size(), 2u) << "nothing after the failed operation ran";
    EXPECT_EQ(client.getElementExists("/Game/Torch").values, std::vector<std::string>{"false"})
        << "the first operation was undone";
    EXPECT_EQ(client.getElementExists("/Game/Chest").values, std::vector<std::string>{"false"});
}

TEST_F(DdsState, WatchesFireOncePerChangeOnlyInsideTheirGroup) {
    auto connection = connect();
    StateClient red(connection, inGroup("red"));
    StateClient redSync(connection, inGroup("red"));
    StateClient blue(connection, inGroup("blue"));
    ASSERT_TRUE(red.addElement("/", "<Game><Flag color='white'/></Game>").ok());
    std::vector<std::string> redSeen, syncSeen, blueSeen;
    red.watch("/Game/Flag/@color", WatchMode::Async,
              [&](const auto& v) { redSeen.push_back(v.at(0)); });
    redSync.watch("/Game/Flag/@color", WatchMode::Sync,
                  [&](const auto& v) { syncSeen.push_back(v.at(0)); });
    blue.watch("/Game/Flag/@color", WatchMode::Async,
               [&](const auto& v) { blueSeen.push_back(v.at(0)); });

    // Another process of group red makes three changes and one non-change.
    auto other = std::make_shared<StateConnection>(loopbackTransport());
    ASSERT_TRUE(other->waitForServer(milliseconds(10000)));
    StateClient painter(other, inGroup("red"));
    for (const char* color : {"green", "green", "gold", "black"})
        ASSERT_TRUE(painter.updateAttribute("/Game/Flag/@color", color).ok());
    ASSERT_TRUE(eventually([&] {
        connection->poll();
        return redSeen.size() >= 3;
    }));
    // Synchronous notes come with the session's next reply, and only the latest state.
    EXPECT_TRUE(syncSeen.empty());
    redSync.ping();
    EXPECT_EQ(syncSeen, std::vector<std::string>{"black"});
    std::this_thread::sleep_for(milliseconds(300));
    connection->poll();
    EXPECT_EQ(redSeen, (std::vector<std::string>{"green", "gold", "black"}))
        << "once per change; rewriting the same value is no change";
    EXPECT_TRUE(blueSeen.empty()) << "group blue's watches are not evaluated for red's changes";
    EXPECT_EQ(blue.replica("/Game/Flag/@color"), std::vector<std::string>{"white"});

    // A change made from blue reaches blue's watch (with the current state).
    ASSERT_TRUE(blue.updateAttribute("/Game/Flag/@color", "blue").ok());
    ASSERT_TRUE(eventually([&] {
        connection->poll();
        return !blueSeen.empty();
    }));
    EXPECT_EQ(blueSeen, std::vector<std::string>{"blue"});
}

TEST_F(DdsState, BadInputGetsClearErrorsAndTheServerKeepsServing) {
    auto connection = connect();
    StateClient client(connection, inGroup("default"));
    ASSERT_TRUE(client.addElement("/", test::kDungeonXml).ok());

    const Result xml = client.addElement("/Game", "<Chest><Gold></Chest>");
    EXPECT_EQ(xml.status, Status::InvalidXml);
    EXPECT_NE(xml.message.find("byte"), std::string::npos) << xml.message;
    const Result xpath = client.getElement("/Game/Enemy[@name=");
    EXPECT_EQ(xpath.status, Status::InvalidXPath);
    EXPECT_NE(xpath.message.find("offset"), std::string::npos) << xpath.message;
    const Result script = client.invokeScript("openTheGate");
    EXPECT_EQ(script.status, Status::UnknownScript);
    EXPECT_NE(script.message.find("openTheGate"), std::string::npos);
    const Result badScript = client.registerScript("<ActionXor name='x'/>");
    EXPECT_FALSE(badScript.ok());
    EXPECT_NE(badScript.message.find("ActionXor"), std::string::npos) << badScript.message;
    EXPECT_THROW(client.watch("/Game/[", WatchMode::Async, {}), Error);
    // Too large to send: refused before anything leaves the device.
    StateRequest huge;
    huge.addElement("/Game", "<Blob data='" + std::string(kMaxMessageBytes, 'x') + "'/>");
    EXPECT_THROW(client.send(huge), Error);
    // A script too large for one message reaches the server, which refuses it.
    const Result hugeScript = client.registerScript("<ActionOr name='big' pad='" +
                                                    std::string(kMaxMessageBytes, 'x') + "'/>");
    EXPECT_EQ(hugeScript.status, Status::InvalidArgument);
    EXPECT_NE(hugeScript.message.find("at most 1048576"), std::string::npos)
        << hugeScript.message.substr(0, 200);

    // Raw requests no client library would send: oversized, garbage, a bad group.
    RawSession raw("raw-test");
    const auto sendRaw = [&](std::uint64_t id, const std::string& body, const std::string& group,
                             const std::string& to) {
        raw.send({RawRequest{id, 0, 0, body, group}}, to);
    };
    const std::string replyTo = raw.replyTo;
    // No valid reply partition: dropped without an answer (nowhere to send it).
    sendRaw(1, "garbage", "default", "not-a-partition");
    const std::string oversized(kMaxMessageBytes + 100, 'B');
    sendRaw(2, oversized, "default", replyTo);
    sendRaw(3, "garbage", "default", replyTo);
    sendRaw(4, encodeBatch(std::vector<Operation>{Operation{}}), "no*wildcards", replyTo);
    std::map<std::uint64_t, RawReply> got = raw.collect(3);
    EXPECT_EQ(got.count(1), 0u) << "a request without a reply partition is not answered";
    EXPECT_EQ(got[2].result.status, Status::InvalidArgument);
    EXPECT_NE(got[2].result.results.at(0).message.find("at most 1048576"), std::string::npos)
        << got[2].result.results.at(0).message;
    EXPECT_EQ(got[3].result.status, Status::InvalidArgument);
    EXPECT_NE(got[3].result.results.at(0).message.find("expected tag 'B'"), std::string::npos)
        << got[3].result.results.at(0).message;
    EXPECT_NE(got[4].result.results.at(0).message.find("interest group"), std::string::npos);

    // Still serving, and nothing of the above changed the document.
    EXPECT_EQ(client.getAttribute("/Game/Enemy[@name='Dragon']/@hp").values,
              std::vector<std::string>{"120"});
    EXPECT_TRUE(server_->running());
}

// What a kill -9 leaves behind, played out deterministically: request 1 of
// a session was lost with the killed server, request 2 reaches the new one.
// The server must neither apply 2 before 1 nor take 1, when it comes, for a
// duplicate because a newer id was seen.
TEST_F(DdsState, ARequestLostWithAKilledServerIsNeitherOvertakenNorTakenForADuplicate) {
    auto connection = connect();
    StateClient client(connection, inGroup("default"));
    ASSERT_TRUE(client.addElement("/", "<Log/>").ok());
    RawSession raw("lost-one");
    const auto item = [](int i) {
        Operation op;
        op.kind = OpKind::AddElement;
        op.xpath = "/Log";
        op.value = "<e i='" + std::to_string(i) + "'/>";
        return encodeBatch(std::vector<Operation>{op});
    };
    raw.send({RawRequest{2, 1, 1, item(2)}});
    std::map<std::uint64_t, RawReply> got = raw.collect(1);
    ASSERT_EQ(got.count(2), 1u);
    EXPECT_TRUE(got[2].outOfOrder) << "request 2 names request 1, which the server never saw";
    EXPECT_EQ(client.getAttribute("/Log/e/@i").status, Status::NoMatch) << "nothing applied";

    raw.send({RawRequest{1, 1, 0, item(1)}, RawRequest{2, 1, 1, item(2)}});
    got = raw.collect(2);
    ASSERT_EQ(got.size(), 2u);
    for (const std::uint64_t id : {1, 2}) {
        EXPECT_FALSE(got[id].outOfOrder) << id;
        EXPECT_TRUE(got[id].result.ok()) << id;
    }
    EXPECT_EQ(client.getAttribute("/Log/e/@i").values, (std::vector<std::string>{"1", "2"}))
        << "applied once each, in order";

    // Request 4 is answered; request 3, older, was lost and comes late (its
    // client sends no `after`): it is applied, not answered as a duplicate.
    raw.send({RawRequest{4, 3, 0, item(4)}});
    ASSERT_TRUE(raw.collect(1)[4].result.ok());
    raw.send({RawRequest{3, 3, 0, item(3)}});
    ASSERT_TRUE(raw.collect(1)[3].result.ok());
    EXPECT_EQ(client.getAttribute("/Log/e/@i").values,
              (std::vector<std::string>{"1", "2", "4", "3"}));

    // The same survives a kill -9: the store knows exactly which were applied.
    server_->stop(SIGKILL);
    server_->start();
    // Until the raw writer has found the new server, what it sends is lost,
    // so it sends again, as a client would: the answers must not change.
    got.clear();
    for (int attempt = 0; attempt < 40 && got.size() < 3; ++attempt) {
        raw.send({RawRequest{3, 3, 0, item(3)}, RawRequest{4, 3, 0, item(4)},
                  RawRequest{5, 3, 0, item(5)}});
        got = raw.tryCollect(3, milliseconds(500));
    }
    ASSERT_EQ(got.size(), 3u);
    for (const std::uint64_t id : {3, 4, 5}) EXPECT_TRUE(got[id].result.ok()) << id;
    EXPECT_NE(got[3].result.results.at(0).message.find("handled before"), std::string::npos)
        << got[3].result.results.at(0).message;
    EXPECT_EQ(client.getAttribute("/Log/e/@i").values,
              (std::vector<std::string>{"1", "2", "4", "3", "5"}));
}

/// The kill -9 test with DDS Security off and on (true): a server that
/// re-authenticates every device after each restart must still lose and
/// double nothing.
class DdsKill : public ::testing::TestWithParam<bool> {
protected:
    void SetUp() override {
        MARQ_SKIP_DDS_UNDER_EMULATOR();
        std::string yaml;
        if (GetParam()) {
            test::provisionTestVenue(dir_.path() / "venue", {"kiosk"});
            yaml = test::securityYaml(provisionedSecurity(dir_.path() / "venue", "server"));
            transport_.security = provisionedSecurity(dir_.path() / "venue", "kiosk");
        }
        server_ = std::make_unique<ServerProcess>(dir_.path() / "state", test::testDomain(), yaml);
        server_->start();
    }
    ScratchDir dir_;
    TransportConfig transport_ = loopbackTransport();
    std::unique_ptr<ServerProcess> server_;
};

TEST_P(DdsKill, KilledServerLosesNoAcknowledgedOperationAndAppliesNoneTwice) {
    auto connection = connect(transport_);
    ClientOptions options = inGroup("default");
    options.timeout = milliseconds(15000);
    options.retry = milliseconds(300);
    StateClient client(connection, options);
    ASSERT_TRUE(client.addElement("/", "<Log/>").ok());
    const unsigned seed = std::random_device{}();
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<int> acked;
    int next = 0;
    constexpr int kKills = 15;
    for (int kill = 0; kill < kKills; ++kill) {
        // Write asynchronously while the server is killed at a random moment.
        const auto killAt = std::chrono::steady_clock::now() + milliseconds(100 + rng() % 400);
        std::map<StateClient::Ticket, int> inFlight;
        bool killed = false;
        while (!killed || !inFlight.empty()) {
            if (!killed && std::chrono::steady_clock::now() >= killAt) {
                server_->stop(SIGKILL);
                killed = true;
                server_->start();
            }
            if (!killed && inFlight.size() < 8) {
                const int i = next++;
                inFlight[client.send(
                    StateRequest().addElement("/Log", "<e i='" + std::to_string(i) + "'/>"))] = i;
            }
            connection->wait(milliseconds(killed ? 50 : 1));
            for (auto it = inFlight.begin(); it != inFlight.end();) {
                if (auto r = client.receive(it->first)) {
                    ASSERT_TRUE(r->ok()) << r->results.back().message;
                    acked.push_back(it->second);
                    it = inFlight.erase(it);
                } else {
                    ++it;
                }
            }
        }
    }
    ASSERT_GT(acked.size(), 20u);
    RecordProperty("acknowledged", static_cast<int>(acked.size()));
    std::printf("%zu acknowledged operations across %d kills\n", acked.size(), kKills);
    // Larger than one reply may hold (4096 values): the server says so and keeps serving.
    const Result all = client.getAttribute("/Log/e/@i");
    if (next > 4096) {
        EXPECT_EQ(all.status, Status::InvalidArgument);
        EXPECT_NE(all.message.find("does not fit in one reply"), std::string::npos) << all.message;
    }
    std::vector<int> inDocumentOrder;
    for (int from = 0; from < next + 2000; from += 2000) {
        const Result part =
            client.getAttribute("/Log/e[position() > " + std::to_string(from) +
                                " and position() <= " + std::to_string(from + 2000) + "]/@i");
        ASSERT_TRUE(part.ok() || part.status == Status::NoMatch) << part.message;
        for (const auto& v : part.values) inDocumentOrder.push_back(std::stoi(v));
    }
    const std::multiset<int> present(inDocumentOrder.begin(), inDocumentOrder.end());
    for (const int i : acked) EXPECT_EQ(present.count(i), 1u) << "acknowledged item " << i;
    EXPECT_EQ(present.size(), static_cast<std::size_t>(next)) << "every request applied once";
    // The items were sent in order by one session: they were applied in order.
    const auto misplaced = std::is_sorted_until(inDocumentOrder.begin(), inDocumentOrder.end());
    EXPECT_EQ(misplaced, inDocumentOrder.end())
        << "item " << *misplaced << " applied after a newer one";
}

INSTANTIATE_TEST_SUITE_P(Security, DdsKill, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& param) {
                             return param.param ? std::string("On") : std::string("Off");
                         });

// Scripts are server state like the document: registered once, invocable
// after a crash (kill -9) and after a clean restart, by any client.
TEST_F(DdsState, AScriptRegisteredBeforeARestartIsInvocableAfterIt) {
    {
        auto connection = connect();
        StateClient author(connection, inGroup("default"));
        ASSERT_TRUE(author.addElement("/", "<Game><Gate open='no'/><Log/></Game>").ok());
        const Result registered = author.registerScript(
            "<ActionAnd name='openGate'>"
            "<ActionExecute operation='updateAttribute' xpath='/Game/Gate/@open' value='yes'/>"
            "<ActionExecute operation='addElement' xpath='/Game/Log' value=\"&lt;Opened/&gt;\"/>"
            "</ActionAnd>");
        ASSERT_TRUE(registered.ok()) << registered.message;
    }
    server_->stop(SIGKILL);
    server_->start();
    {
        auto connection = connect();
        StateClient player(connection, inGroup("default"));
        const Result opened = player.invokeScript("openGate");
        ASSERT_TRUE(opened.ok()) << opened.message;
        EXPECT_EQ(player.getAttribute("/Game/Gate/@open").values, std::vector<std::string>{"yes"});
    }
    const auto stopped = server_->stop(SIGTERM);
    ASSERT_EQ(stopped.exitCode, 0) << stopped.err;
    server_->start();
    auto connection = connect();
    StateClient player(connection, inGroup("default"));
    ASSERT_TRUE(player.invokeScript("openGate").ok());
    EXPECT_EQ(player.getElement("/Game/Log/Opened").values.size(), 2U);
    EXPECT_EQ(player.invokeScript("closeGate").status, Status::UnknownScript);
}

// The session table is bounded: sessions idle for session_idle_s are
// forgotten by the running server and, after a kill -9, by recovery too,
// while an active session keeps exactly-once across the kill.
TEST(DdsSessions, IdleSessionsAreForgottenAndActiveOnesKeepExactlyOnceAcrossAKill) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    test::ScratchDir dir;
    ServerProcess server(dir.path() / "state", test::testDomain(), {}, "  session_idle_s: 2\n");
    server.start();
    auto connection = connect();
    ClientOptions kioskOptions = inGroup("default");
    kioskOptions.session = "kiosk";
    kioskOptions.retry = milliseconds(300);
    StateClient kiosk(connection, kioskOptions);
    ASSERT_TRUE(kiosk.addElement("/", "<Log/>").ok());
    for (int i = 0; i < 30; ++i) {
        ClientOptions once = inGroup("default");
        once.session = "once-" + std::to_string(i);
        StateClient visitor(connection, once);
        ASSERT_TRUE(visitor.addElement("/Log", "<v/>").ok());
    }
    // The kiosk stays active for longer than the visitors may stay idle.
    int sent = 0;
    std::vector<StateClient::Ticket> tickets;
    const auto until = std::chrono::steady_clock::now() + milliseconds(3500);
    while (std::chrono::steady_clock::now() < until) {
        tickets.push_back(
            kiosk.send(StateRequest().addElement("/Log", "<k i='" + std::to_string(sent) + "'/>")));
        ++sent;
        connection->wait(milliseconds(100));
    }
    // Killed with requests in flight: they are resent to the new server,
    // which must recognise the ones applied before the kill.
    for (int i = 0; i < 5; ++i, ++sent)
        tickets.push_back(
            kiosk.send(StateRequest().addElement("/Log", "<k i='" + std::to_string(sent) + "'/>")));
    server.stop(SIGKILL);
    server.start();
    for (const auto t : tickets) {
        const BatchResult r = kiosk.wait(t);
        ASSERT_TRUE(r.ok()) << r.results.back().message;
    }
    for (int i = 0; i < sent; ++i) {
        EXPECT_EQ(kiosk.getElement("/Log/k[@i='" + std::to_string(i) + "']").values.size(), 1U)
            << "kiosk item " << i << " applied exactly once";
    }
    EXPECT_EQ(kiosk.getElement("/Log/v").values.size(), 30U);
    const auto stopped = server.stop(SIGTERM);
    ASSERT_EQ(stopped.exitCode, 0) << stopped.err;
    // Recovery after the kill kept the kiosk only: the visitors were idle
    // for over 2 s, whether the running server had forgotten them before the
    // kill (not in the snapshot's table) or recovery did (journal replay).
    EXPECT_NE(stopped.err.find(" 1 sessions, "), std::string::npos) << stopped.err;
}

TEST_F(DdsState, OfflineJournalIsReplayedOnceAndTheDeviceLearnsWhatFailed) {
    {
        auto connection = connect();
        StateClient setup(connection, inGroup("default"));
        ASSERT_TRUE(setup.addElement("/", "<Game><Key holder='none'/><Log/></Game>").ok());
    }
    server_->stop(SIGTERM);
    ClientOptions device = inGroup("default");
    device.offlineDirectory = dir_.path() / "device";
    {
        // No server: everything is queued and journaled; then the device is switched off.
        auto connection = std::make_shared<StateConnection>(loopbackTransport());
        StateClient client(connection, device);
        for (int i = 0; i < 10; ++i)
            client.send(
                StateRequest().addElement("/Game/Log", "<e i='" + std::to_string(i) + "'/>"));
        client.send(StateRequest().updateAttribute("/Game/Key/@holder", "device", {"none"}));
        connection->wait(milliseconds(200));
        EXPECT_FALSE(connection->serverReachable());
        EXPECT_EQ(client.pending(), 11u);
    }
    // Meanwhile the server is back and a kiosk takes the key.
    server_->start();
    {
        auto connection = connect();
        StateClient kiosk(connection, inGroup("default"));
        ASSERT_TRUE(kiosk.updateAttribute("/Game/Key/@holder", "kiosk", {"none"}).ok());
    }
    std::string session;
    {
        auto connection = std::make_shared<StateConnection>(loopbackTransport());
        StateClient client(connection, device);
        session = client.session();
        EXPECT_EQ(client.pending(), 11u) << "the journal survived the power-off";
        std::vector<Completion> done;
        ASSERT_TRUE(eventually(
            [&] {
                connection->poll();
                for (auto& c : client.takeCompletions()) done.push_back(std::move(c));
                return done.size() == 11;
            },
            milliseconds(10000)));
        std::sort(done.begin(), done.end(),
                  [](const Completion& a, const Completion& b) { return a.ticket < b.ticket; });
        for (int i = 0; i < 10; ++i) EXPECT_TRUE(done[i].result.ok()) << i;
        EXPECT_EQ(done[10].result.status, Status::ConditionFailed)
            << "the device learns its lock request lost to the kiosk";
        EXPECT_NE(done[10].result.results.back().message.find("kiosk"), std::string::npos);
        EXPECT_EQ(client.pending(), 0u);
        // Sent again (a retry, a second replay): applied once all the same.
        const Result log = client.getAttribute("/Game/Log/e/@i");
        std::vector<std::string> expected;
        for (int i = 0; i < 10; ++i) expected.push_back(std::to_string(i));
        EXPECT_EQ(log.values, expected);
    }
    {
        auto connection = std::make_shared<StateConnection>(loopbackTransport());
        StateClient client(connection, device);
        EXPECT_EQ(client.session(), session) << "the session name is kept with the journal";
        EXPECT_EQ(client.pending(), 0u) << "nothing is replayed twice";
    }
}

TEST(DdsSecurity, ADeviceWithoutAVenueCertificateIsRefused) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    const ScratchDir dir;
    const auto venue = dir.path() / "venue", rogue = dir.path() / "laptop";
    const auto provision = [](const std::filesystem::path& where, std::vector<std::string> names) {
        const auto r = marq::testing::runProgram([&] {
            std::vector<std::string> args{MARQ_BINARY, "state", "provision", where.string()};
            args.insert(args.end(), names.begin(), names.end());
            return args;
        }());
        ASSERT_EQ(r.exitCode, 0) << r.err;
    };
    provision(venue, {"server", "kiosk"});
    provision(rogue, {"kiosk"});  // same name, another CA: what a laptop could make itself
    for (const char* f :
         {"identity_ca.pem", "governance.p7s", "server.pem", "server.key", "kiosk.permissions.p7s"})
        EXPECT_TRUE(std::filesystem::exists(venue / f)) << f;

    const SecurityConfig server = provisionedSecurity(venue, "server");
    std::string yaml = "  security:\n";
    for (const auto& [key, path] : std::vector<std::pair<std::string, std::filesystem::path>>{
             {"identity_ca", server.identityCa},
             {"certificate", server.certificate},
             {"private_key", server.privateKey},
             {"permissions_ca", server.permissionsCa},
             {"governance", server.governance},
             {"permissions", server.permissions}})
        yaml += "    " + key + ": " + path.string() + "\n";
    ServerProcess process(dir.path() / "state", test::testDomain(), yaml);
    process.start();

    TransportConfig good = loopbackTransport();
    good.security = provisionedSecurity(venue, "kiosk");
    {
        auto connection = std::make_shared<StateConnection>(good);
        ASSERT_TRUE(connection->waitForServer(milliseconds(10000)))
            << "the venue's kiosk is refused";
        StateClient kiosk(connection, inGroup("default"));
        ASSERT_TRUE(kiosk.addElement("/", "<Game secret='42'/>").ok());
        EXPECT_EQ(kiosk.getAttribute("/Game/@secret").values, std::vector<std::string>{"42"});
    }
    TransportConfig laptop = loopbackTransport();
    laptop.security = provisionedSecurity(rogue, "kiosk");
    auto connection = std::make_shared<StateConnection>(laptop);
    EXPECT_FALSE(connection->waitForServer(milliseconds(3000)))
        << "a certificate from another CA must not authenticate";
    EXPECT_TRUE(process.running());
    const auto stopped = process.stop(SIGTERM);
    EXPECT_EQ(stopped.exitCode, 0) << stopped.err;
    EXPECT_NE(stopped.err.find("with DDS Security"), std::string::npos) << stopped.err;
}

// Rights per device (docs/state.md, "Per-device rights"): kiosk1 and
// kiosk2 both hold valid venue certificates; kiosk2 tries to speak for
// kiosk1. The server runs with the venue's security. A process has one DDS
// domain, so one identity: each device runs as its own process
// (DdsPermissionsDevice.Acts, started by the tests below).
std::filesystem::path permissionsVenue() { return std::getenv("MARQ_PERMISSIONS_VENUE"); }

TransportConfig as(const std::filesystem::path& venue, const std::string& device) {
    TransportConfig t = loopbackTransport();
    t.security = provisionedSecurity(venue, device);
    return t;
}

std::string itemBy(const std::string& by) {
    Operation op;
    op.kind = OpKind::AddElement;
    op.xpath = "/Log";
    op.value = "<e by='" + by + "'/>";
    return encodeBatch(std::vector<Operation>{op});
}

/// kiosk1's heartbeats, for 4 s.
void publishOwnTelemetry() {
    TelemetryPublisher kiosk1(as(permissionsVenue(), "kiosk1"), "kiosk1");
    for (int i = 0; i < 80; ++i) {
        kiosk1.heartbeat(1, 30, 0, "kiosk1's own");
        std::this_thread::sleep_for(milliseconds(50));
    }
}

/// kiosk2 forging kiosk1's telemetry every way it can, for 4 s.
void forgeTelemetry() {
    const TransportConfig kiosk2 = as(permissionsVenue(), "kiosk2");
    // The library refuses to publish under another device's name...
    EXPECT_THROW(TelemetryPublisher(kiosk2, "kiosk1"), Error);
    // ...and DDS Security refuses a writer in kiosk1's partition.
    dds::Participant forger(dds::Domain::acquire(kiosk2.domain, cycloneConfigXml(kiosk2)),
                            dds::Qos());
    const dds::Entity topic =
        dds::createTopic(forger, marq_state_Heartbeat_desc, protocol::heartbeatTopic("marq"),
                         protocol::telemetryQos());
    const dds::Entity theirs =
        dds::createPublisher(forger, dds::Qos().partitions({protocol::devicePartition("kiosk1")}));
    EXPECT_THROW(dds::Writer<marq_state_Heartbeat>(theirs.get(), topic, protocol::telemetryQos()),
                 Error)
        << "kiosk2's permissions must not allow writing in kiosk1's partition";
    // In its own partition it may write, and it claims to be kiosk1.
    const dds::Entity own =
        dds::createPublisher(forger, dds::Qos().partitions({protocol::devicePartition("kiosk2")}));
    const dds::Writer<marq_state_Heartbeat> writer(own.get(), topic, protocol::telemetryQos());
    const std::string forged = "forged", honest = "kiosk2's own", kiosk1 = "kiosk1",
                      kiosk2Name = "kiosk2";
    for (int i = 0; i < 80; ++i) {
        marq_state_Heartbeat h{};
        h.frame = 7;
        h.device = protocol::cstr(kiosk1);
        h.status = protocol::cstr(forged);
        writer.write(h);
        h.device = protocol::cstr(kiosk2Name);
        h.status = protocol::cstr(honest);
        writer.write(h);
        std::this_thread::sleep_for(milliseconds(50));
    }
}

/// kiosk2 claiming kiosk1's session "kiosk1/game".
void forgeSession() {
    const TransportConfig kiosk2 = as(permissionsVenue(), "kiosk2");
    {
        // kiosk2 cannot read kiosk1's replies.
        dds::Participant p(dds::Domain::acquire(kiosk2.domain, cycloneConfigXml(kiosk2)),
                           dds::Qos());
        const dds::Entity topic =
            dds::createTopic(p, marq_state_ReplyBatch_desc, protocol::replyTopic("marq"),
                             protocol::replyWriterQos());
        const dds::Entity sub = dds::createSubscriber(
            p, dds::Qos().partitions({protocol::replyPartition("kiosk1", "*")}));
        EXPECT_THROW(
            dds::Reader<marq_state_ReplyBatch>(sub.get(), topic, protocol::replyReaderQos()), Error)
            << "kiosk2's permissions must not allow reading kiosk1's replies";
    }
    // Each session below has a participant of its own, one at a time: with
    // two secure participants alive in one process, Cyclone 0.10.2's
    // access-control plugin leaks what it allocated for them (LeakSanitizer,
    // docs/testing.md), and a device has one participant anyway.
    {
        // Its own session, from its own partition, is served...
        RawSession own("kiosk2/own", kiosk2, "kiosk2", "own");
        own.send({RawRequest{1, 0, 0, itemBy("kiosk2-own")}});
        const auto ownReplies = own.collect(1);
        ASSERT_EQ(ownReplies.count(1), 1u);
        EXPECT_TRUE(ownReplies.at(1).result.ok());
    }
    // ...but what it sends in kiosk1's session name from that partition is
    // not. kiosk1's ids are (1 << 32) + n (boot epoch 1, no offline
    // directory): +2 is its last (a forger answered for it reads kiosk1's
    // reply), +3 its next (a forger let through makes kiosk1's next request a
    // duplicate), +100.. are new (a forger let through applies them).
    RawSession forger("kiosk1/game", kiosk2, "kiosk2", "forger");
    std::vector<RawRequest> claims;
    constexpr std::uint64_t kEpoch = std::uint64_t{1} << 32;
    for (const std::uint64_t n : {2, 3, 100, 101, 102, 103})
        claims.push_back(RawRequest{kEpoch + n, 0, 0, itemBy("kiosk2")});
    forger.send(claims);
    EXPECT_TRUE(forger.tryCollect(1, milliseconds(1500)).empty())
        << "a request in kiosk1's session from kiosk2 was answered";
}

TEST(DdsPermissionsDevice, Acts) {
    const char* role = std::getenv("MARQ_PERMISSIONS_ROLE");
    if (role == nullptr) GTEST_SKIP() << "run by the DdsPermissions tests";
    const std::string r = role;
    if (r == "kiosk1-telemetry") publishOwnTelemetry();
    if (r == "kiosk2-forges-telemetry") forgeTelemetry();
    if (r == "kiosk2-forges-session") forgeSession();
}

class DdsPermissions : public ::testing::Test {
protected:
    void SetUp() override {
        MARQ_SKIP_DDS_UNDER_EMULATOR();
        test::provisionTestVenue(venue(), {"kiosk1", "kiosk2"});
        server_ = std::make_unique<ServerProcess>(
            dir_.path() / "state", test::testDomain(),
            test::securityYaml(provisionedSecurity(venue(), "server")));
        server_->start();
    }
    std::filesystem::path venue() const { return dir_.path() / "venue"; }
    /// DdsPermissionsDevice.Acts as `role`, in this test's domain.
    pid_t startDevice(const std::string& role) const {
        char self[4096] = {};
        EXPECT_GT(::readlink("/proc/self/exe", self, sizeof self - 1), 0);
        return marq::testing::startProgram(
            {self, "--gtest_filter=DdsPermissionsDevice.Acts"},
            {{"MARQ_PERMISSIONS_ROLE", role},
             {"MARQ_PERMISSIONS_VENUE", venue().string()},
             {"MARQ_TEST_DOMAIN", std::to_string(test::testDomain())}},
            role);
    }
    static void expectPassed(pid_t device, const std::string& role) {
        const auto r = marq::testing::waitProgram(device, role);
        EXPECT_EQ(r.exitCode, 0) << role << ":\n" << r.out << r.err;
        EXPECT_NE(r.out.find("[  PASSED  ] 1 test"), std::string::npos) << role << ":\n" << r.out;
    }
    ScratchDir dir_;
    std::unique_ptr<ServerProcess> server_;
};

TEST_F(DdsPermissions, ADeviceForgingAnothersTelemetryIsRefused) {
    TelemetryListener listener(as(venue(), "server"));
    const pid_t kiosk1 = startDevice("kiosk1-telemetry");
    const pid_t kiosk2 = startDevice("kiosk2-forges-telemetry");
    std::map<std::string, std::set<std::string>> heard;  // device -> statuses
    const bool both = eventually(
        [&] {
            for (const auto& h : listener.takeHeartbeats()) heard[h.device].insert(h.status);
            return heard["kiosk1"].count("kiosk1's own") && heard["kiosk2"].count("kiosk2's own") &&
                   listener.refused() >= 3;
        },
        milliseconds(7000));
    // Keep listening while both write: a forged sample must never get in.
    for (int i = 0; i < 20; ++i) {
        for (const auto& h : listener.takeHeartbeats()) heard[h.device].insert(h.status);
        std::this_thread::sleep_for(milliseconds(50));
    }
    EXPECT_TRUE(both) << "kiosk1 heard " << heard["kiosk1"].size() << ", kiosk2 heard "
                      << heard["kiosk2"].size() << ", refused " << listener.refused();
    EXPECT_EQ(heard["kiosk1"].count("forged"), 0u)
        << "a heartbeat claiming kiosk1 from kiosk2's partition was taken for kiosk1's";
    expectPassed(kiosk1, "kiosk1-telemetry");
    expectPassed(kiosk2, "kiosk2-forges-telemetry");
}

TEST_F(DdsPermissions, ADeviceClaimingAnothersSessionIsRefused) {
    auto connection = connect(as(venue(), "kiosk1"));
    ClientOptions options = inGroup("default");
    options.session = "game";
    StateClient kiosk1(connection, options);
    EXPECT_EQ(kiosk1.session(), "kiosk1/game") << "a session is named after its device";
    ASSERT_TRUE(kiosk1.addElement("/", "<Log/>").ok());
    ASSERT_TRUE(kiosk1.addElement("/Log", "<e by='kiosk1'/>").ok());

    expectPassed(startDevice("kiosk2-forges-session"), "kiosk2-forges-session");
    // Not applied, and kiosk1's own requests are not taken for duplicates.
    ASSERT_TRUE(kiosk1.addElement("/Log", "<e by='kiosk1'/>").ok());
    EXPECT_EQ(kiosk1.getAttribute("/Log/e/@by").values,
              (std::vector<std::string>{"kiosk1", "kiosk2-own", "kiosk1"}))
        << "only kiosk1's items and kiosk2's own";
    const auto stopped = server_->stop(SIGTERM);
    EXPECT_EQ(stopped.exitCode, 0) << stopped.err;
    EXPECT_NE(stopped.err.find("claimed session 'kiosk1/game'"), std::string::npos) << stopped.err;
}

// The server does not serve unauthenticated unless told so, and then says
// so at every start.
TEST(DdsSecurityOff, TheServerRefusesAConfigurationWithoutSecurity) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    const ScratchDir dir;
    const auto config = dir.path() / "server.yaml";
    std::ofstream(config) << "# no security\ndds:\n  domain: " << test::testDomain()
                          << "\nstate:\n  directory: " << (dir.path() / "state").string() << "\n";
    const auto refused =
        marq::testing::runProgram({MARQ_STATED_BINARY, "--config", config.string()});
    EXPECT_EQ(refused.exitCode, 1);
    EXPECT_NE(refused.err.find(config.string() + ":2: 'dds' has no 'security' key"),
              std::string::npos)
        << refused.err;
    EXPECT_NE(refused.err.find("security: off"), std::string::npos) << refused.err;
    std::ofstream(config) << "dds:\n  domain: " << test::testDomain()
                          << "\n  security: of\nstate:\n  directory: "
                          << (dir.path() / "state").string() << "\n";
    const auto typo = marq::testing::runProgram({MARQ_STATED_BINARY, "--config", config.string()});
    EXPECT_EQ(typo.exitCode, 1);
    EXPECT_NE(typo.err.find(config.string() + ":3: 'dds.security' is either 'off' or a mapping"),
              std::string::npos)
        << typo.err;

    ServerProcess server(dir.path() / "state");  // says `security: off`
    for (int start = 0; start < 2; ++start) {
        server.start();
        auto connection = connect();
        const auto stopped = server.stop(SIGTERM);
        EXPECT_EQ(stopped.exitCode, 0) << stopped.err;
        EXPECT_NE(
            stopped.err.find("serving WITHOUT DDS Security (" + server.configFile().string() + ":"),
            std::string::npos)
            << "start " << start << ": " << stopped.err;
    }
}

}  // namespace
}  // namespace marq::net
