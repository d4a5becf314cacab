// The HTTP layer (libmicrohttpd) on loopback: requests reach the handler
// with their headers and bodies, an oversized body is answered 413 (not a
// reset), an event stream delivers a snapshot within a second of its
// publication, and TLS serves the certificate the venue CA issued, which a
// client trusting only the venue CA accepts (curl, as a browser would).

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "http_server.h"
#include "marq/base/error.h"
#include "marq/net/security_provisioning.h"
#include "net/net_test_util.h"
#include "support/run_program.h"

namespace marq::console {
namespace {

using std::chrono::milliseconds;

/// A plain HTTP/1.1 exchange on 127.0.0.1:port; reads until the server
/// closes or `until` appears, at most `limit`.
std::string exchange(std::uint16_t port, const std::string& request, const std::string& until = "",
                     milliseconds limit = milliseconds(3000)) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        ::close(fd);
        return "connect failed";
    }
    timeval tv{0, 100000};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    std::string reply;
    const auto deadline = std::chrono::steady_clock::now() + limit;
    char buf[4096];
    while (std::chrono::steady_clock::now() < deadline) {
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n == 0) break;
        if (n > 0) reply.append(buf, static_cast<std::size_t>(n));
        if (!until.empty() && reply.find(until) != std::string::npos) break;
    }
    ::close(fd);
    return reply;
}

HttpResponse echo(const HttpRequest& r) {
    HttpResponse out;
    out.contentType = "text/plain";
    out.body = r.method + " " + r.path + " body=" + std::to_string(r.body.size()) +
               " large=" + (r.bodyTooLarge ? "yes" : "no") +
               " x=" + (r.headers.count("x-thing") ? r.headers.at("x-thing") : "-") + " from " +
               r.remote;
    out.status = r.bodyTooLarge ? 413 : 200;
    out.headers.emplace_back("X-Seen", "1");
    return out;
}

TEST(ConsoleHttp, RequestsReachTheHandlerWithHeadersAndBodies) {
    HttpServerOptions o;
    o.port = 0;
    o.maxBody = 100;
    HttpServer server(o, echo);
    ASSERT_NE(server.port(), 0);
    EXPECT_FALSE(server.tls());
    const std::string body(40, 'a');
    const std::string reply = exchange(
        server.port(), "POST /api/x HTTP/1.1\r\nHost: t\r\nX-Thing: hello\r\nContent-Length: " +
                           std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
    EXPECT_NE(reply.find("HTTP/1.1 200"), std::string::npos) << reply;
    EXPECT_NE(reply.find("X-Seen: 1"), std::string::npos) << reply;
    EXPECT_NE(reply.find("POST /api/x body=40 large=no x=hello from 127.0.0.1"), std::string::npos)
        << reply;
}

TEST(ConsoleHttp, AnOversizedBodyIsAnsweredNotKept) {
    HttpServerOptions o;
    o.port = 0;
    o.maxBody = 100;
    HttpServer server(o, echo);
    const std::string body(100000, 'a');
    const std::string reply = exchange(
        server.port(), "POST /api/x HTTP/1.1\r\nHost: t\r\nContent-Length: " +
                           std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
    EXPECT_NE(reply.find("HTTP/1.1 413"), std::string::npos) << reply.substr(0, 200);
    EXPECT_NE(reply.find("body=0 large=yes"), std::string::npos) << reply.substr(0, 300);
}

TEST(ConsoleHttp, AnEventStreamDeliversASnapshotWithinASecond) {
    EventHub hub;
    hub.publish("first");
    HttpServerOptions o;
    o.port = 0;
    auto handler = [&](const HttpRequest&) {
        HttpResponse r;
        r.contentType = "text/event-stream";
        auto version = std::make_shared<std::uint64_t>(0);
        r.stream = [&hub, version](milliseconds wait) -> std::optional<std::string> {
            auto s = *version == 0 ? std::optional(hub.latest()) : hub.waitNewer(*version, wait);
            if (hub.closed()) return std::nullopt;
            if (!s) return std::string();
            *version = s->version;
            return "data: " + s->json + "\n\n";
        };
        return r;
    };
    auto server = std::make_unique<HttpServer>(o, handler);
    std::chrono::steady_clock::time_point published;
    std::thread publisher([&] {
        std::this_thread::sleep_for(milliseconds(300));
        published = std::chrono::steady_clock::now();
        hub.publish("second");
    });
    const std::string reply =
        exchange(server->port(), "GET /api/events HTTP/1.1\r\nHost: t\r\n\r\n", "data: second\n\n");
    const auto arrived = std::chrono::steady_clock::now();
    publisher.join();
    EXPECT_NE(reply.find("Content-Type: text/event-stream"), std::string::npos) << reply;
    EXPECT_NE(reply.find("data: first\n\n"), std::string::npos) << reply;
    ASSERT_NE(reply.find("data: second\n\n"), std::string::npos) << reply;
    EXPECT_LT(arrived - published, milliseconds(1000));
    // Shutdown ends the streams and joins their threads promptly.
    hub.close();
    const auto stopping = std::chrono::steady_clock::now();
    server.reset();
    EXPECT_LT(std::chrono::steady_clock::now() - stopping, std::chrono::seconds(3));
}

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(ConsoleHttp, TlsServesTheVenueCertificateThatTheVenueCaVouchesFor) {
    const net::test::ScratchDir dir;
    net::ProvisionOptions p;
    p.directory = dir.path() / "venue";
    p.devices = {"console"};
    p.httpsNames = {"127.0.0.1", "console.venue.test"};
    net::provisionVenue(p);
    HttpServerOptions o;
    o.port = 0;
    o.certificatePem = slurp(p.directory / "console.https.pem");
    o.privateKeyPem = slurp(p.directory / "console.https.key");
    HttpServer server(o, echo);
    EXPECT_TRUE(server.tls());
    const std::string url = "https://127.0.0.1:" + std::to_string(server.port()) + "/tls";
    const auto trusted = marq::testing::runProgram(
        {"/usr/bin/curl", "-sS", "--cacert", (p.directory / "identity_ca.pem").string(), url}, {},
        marq::testing::Runs::OnThisMachine);
    EXPECT_EQ(trusted.exitCode, 0) << trusted.err;
    EXPECT_NE(trusted.out.find("GET /tls"), std::string::npos) << trusted.out;
    // By its host name too (subjectAltName), mapped to loopback.
    const auto byName = marq::testing::runProgram(
        {"/usr/bin/curl", "-sS", "--cacert", (p.directory / "identity_ca.pem").string(),
         "--resolve", "console.venue.test:" + std::to_string(server.port()) + ":127.0.0.1",
         "https://console.venue.test:" + std::to_string(server.port()) + "/tls"},
        {}, marq::testing::Runs::OnThisMachine);
    EXPECT_EQ(byName.exitCode, 0) << byName.err;
    // A client that does not trust the venue CA refuses the connection.
    const auto untrusted = marq::testing::runProgram(
        {"/usr/bin/curl", "-sS", "--capath", "/nonexistent", "--cacert", "/dev/null", url}, {},
        marq::testing::Runs::OnThisMachine);
    EXPECT_NE(untrusted.exitCode, 0);
    // Plain HTTP to the TLS port gets no page.
    const std::string plain =
        exchange(server.port(), "GET /tls HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(plain.find("GET /tls"), std::string::npos) << plain;
}

TEST(ConsoleHttp, HttpsNamesBecomeSubjectAltNames) {
    EXPECT_EQ(net::subjectAltName("10.0.0.5"), "IP:10.0.0.5");
    EXPECT_EQ(net::subjectAltName("::1"), "IP:::1");
    EXPECT_EQ(net::subjectAltName("console.museum.example"), "DNS:console.museum.example");
    for (const char* bad : {"", "a b", "a,DNS:evil", "-x", "con\nsole"})
        EXPECT_THROW(net::subjectAltName(bad), Error) << bad;
}

TEST(ConsoleHttp, ABadCertificateOrAddressIsAClearError) {
    HttpServerOptions o;
    o.port = 0;
    o.certificatePem = "not a certificate";
    o.privateKeyPem = "not a key";
    EXPECT_THROW(HttpServer(o, echo), Error);
    HttpServerOptions half;
    half.certificatePem = "x";
    EXPECT_THROW(HttpServer(half, echo), Error);
    HttpServerOptions bad;
    bad.address = "console.local";
    try {
        HttpServer s(bad, echo);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("not an IPv4 or IPv6 address"), std::string::npos);
    }
}

}  // namespace
}  // namespace marq::console
