#pragma once
// The console's HTTP(S) server: libmicrohttpd (Debian 12: 0.9.75, TLS by
// GnuTLS) in thread-per-connection mode, handing each request to a handler
// (ConsoleApp::handle) and streaming Server-Sent Events from its response's
// stream function. docs/console.md, "Why libmicrohttpd", says why this
// library.
//
// Thread per connection: an event stream blocks its own thread waiting for
// the next snapshot (EventHub), so no stream delays another and a request
// never waits behind a stream; 50 open consoles are 50 threads of 8 MiB
// virtual, ~100 KiB resident stack each. Connections are capped (total and
// per client address) so a client cannot exhaust threads.
//
// Thread safety: the handler runs on many threads at once. Construct and
// destroy on one thread; the destructor stops accepting, ends the streams
// (their stream functions must return within their wait) and joins.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "console_app.h"

namespace marq::console {

struct HttpServerOptions {
    /// IPv4 or IPv6 address to listen on.
    std::string address = "127.0.0.1";
    /// 0: any free port (tests); port() tells which.
    std::uint16_t port = 8443;
    /// PEM certificate (chain) and private key; both empty: plain HTTP.
    std::string certificatePem;
    std::string privateKeyPem;
    std::size_t maxBody = 4096;
    unsigned maxConnections = 200;
    unsigned maxConnectionsPerAddress = 32;
};

class HttpServer {
public:
    using Handler = std::function<HttpResponse(const HttpRequest&)>;

    /// Listening when it returns; throws marq::Error (address in use, bad
    /// certificate or key, ...).
    HttpServer(HttpServerOptions options, Handler handler);
    ~HttpServer();
    HttpServer(const HttpServer&) = delete;
    HttpServer& operator=(const HttpServer&) = delete;

    std::uint16_t port() const;
    bool tls() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace marq::console
