#include "http_server.h"

#include <arpa/inet.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <vector>

#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::console {
namespace {

/// A keep-alive comment this often: a page behind a proxy that drops idle
/// connections after 30 s stays connected, and a closed page is noticed (the
/// write fails) within this time, freeing its thread.
constexpr std::chrono::milliseconds kStreamWait{10000};

/// What one connection's request has gathered between MHD's calls.
struct PendingRequest {
    HttpRequest request;
};

/// An event stream's state, owned by MHD's response (freed by its callback).
struct Stream {
    std::function<std::optional<std::string>(std::chrono::milliseconds)> next;
    std::string buffered;
    std::size_t offset = 0;
};

ssize_t readStream(void* cls, uint64_t /*pos*/, char* buf, size_t max) {
    auto* s = static_cast<Stream*>(cls);
    while (s->offset >= s->buffered.size()) {
        const auto chunk = s->next(kStreamWait);
        if (!chunk) return MHD_CONTENT_READER_END_OF_STREAM;
        // Nothing new within the wait: a comment line keeps the connection.
        s->buffered = chunk->empty() ? std::string(": keep-alive\n\n") : *chunk;
        s->offset = 0;
    }
    const std::size_t n = std::min(max, s->buffered.size() - s->offset);
    std::copy_n(s->buffered.data() + s->offset, n, buf);
    s->offset += n;
    return static_cast<ssize_t>(n);
}

void freeStream(void* cls) { delete static_cast<Stream*>(cls); }

MHD_Result collectHeader(void* cls, MHD_ValueKind /*kind*/, const char* key, const char* value) {
    auto* headers = static_cast<std::map<std::string, std::string>*>(cls);
    std::string name(key);
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    (*headers)[name] = value ? value : "";
    return MHD_YES;
}

std::string clientAddress(MHD_Connection* connection) {
    const MHD_ConnectionInfo* info =
        MHD_get_connection_info(connection, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
    if (!info || !info->client_addr) return "unknown";
    char text[INET6_ADDRSTRLEN] = "";
    const sockaddr* a = info->client_addr;
    if (a->sa_family == AF_INET)
        ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(a)->sin_addr, text, sizeof text);
    else if (a->sa_family == AF_INET6)
        ::inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6*>(a)->sin6_addr, text,
                    sizeof text);
    return text;
}

void logFromMhd(void* /*cls*/, const char* format, va_list args) {
    char line[512];
    std::vsnprintf(line, sizeof line, format, args);
    std::string text(line);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    MARQ_LOG(Info) << "http: " << text;
}

}  // namespace

struct HttpServer::Impl {
    HttpServerOptions options;
    Handler handler;
    MHD_Daemon* daemon = nullptr;
    sockaddr_storage address{};

    static MHD_Result access(void* cls, MHD_Connection* connection, const char* url,
                             const char* method, const char* /*version*/, const char* upload,
                             size_t* uploadSize, void** state) {
        auto* self = static_cast<Impl*>(cls);
        auto* pending = static_cast<PendingRequest*>(*state);
        if (pending == nullptr) {
            pending = new PendingRequest;
            pending->request.method = method;
            pending->request.path = url;
            pending->request.remote = clientAddress(connection);
            MHD_get_connection_values(connection, MHD_HEADER_KIND, collectHeader,
                                      &pending->request.headers);
            *state = pending;
            return MHD_YES;
        }
        if (*uploadSize != 0) {
            // The rest of an oversized body is read and dropped, so the
            // client gets the 413 instead of a reset connection.
            if (pending->request.body.size() + *uploadSize > self->options.maxBody)
                pending->request.bodyTooLarge = true;
            if (!pending->request.bodyTooLarge) pending->request.body.append(upload, *uploadSize);
            *uploadSize = 0;
            return MHD_YES;
        }
        if (pending->request.bodyTooLarge) pending->request.body.clear();
        HttpResponse answer;
        try {
            answer = self->handler(pending->request);
        } catch (const std::exception& e) {
            MARQ_LOG(Error) << "console: " << pending->request.method << " "
                            << pending->request.path << " failed: " << e.what();
            answer.status = 500;
            answer.body = R"json({"error":"internal error (see the service's journal)"})json";
        }
        MHD_Response* response = nullptr;
        if (answer.stream) {
            auto* s = new Stream{std::move(answer.stream), {}, 0};
            response = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 4096, readStream, s,
                                                         freeStream);
            MHD_add_response_header(response, "X-Accel-Buffering", "no");  // nginx: no buffering
        } else {
            response = MHD_create_response_from_buffer(answer.body.size(), answer.body.data(),
                                                       MHD_RESPMEM_MUST_COPY);
        }
        if (response == nullptr) return MHD_NO;
        MHD_add_response_header(response, "Content-Type", answer.contentType.c_str());
        for (const auto& [name, value] : answer.headers)
            MHD_add_response_header(response, name.c_str(), value.c_str());
        const MHD_Result queued =
            MHD_queue_response(connection, static_cast<unsigned>(answer.status), response);
        MHD_destroy_response(response);
        return queued;
    }

    static void completed(void* /*cls*/, MHD_Connection* /*connection*/, void** state,
                          MHD_RequestTerminationCode /*why*/) {
        delete static_cast<PendingRequest*>(*state);
        *state = nullptr;
    }
};

HttpServer::HttpServer(HttpServerOptions options, Handler handler)
    : impl_(std::make_unique<Impl>()) {
    impl_->options = std::move(options);
    impl_->handler = std::move(handler);
    const HttpServerOptions& o = impl_->options;
    unsigned flags =
        MHD_USE_THREAD_PER_CONNECTION | MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_ERROR_LOG;
    std::memset(&impl_->address, 0, sizeof impl_->address);
    auto* v4 = reinterpret_cast<sockaddr_in*>(&impl_->address);
    auto* v6 = reinterpret_cast<sockaddr_in6*>(&impl_->address);
    if (::inet_pton(AF_INET, o.address.c_str(), &v4->sin_addr) == 1) {
        v4->sin_family = AF_INET;
        v4->sin_port = htons(o.port);
    } else if (::inet_pton(AF_INET6, o.address.c_str(), &v6->sin6_addr) == 1) {
        v6->sin6_family = AF_INET6;
        v6->sin6_port = htons(o.port);
        flags |= MHD_USE_IPv6;
    } else {
        throw Error("console: listen address '" + o.address + "' is not an IPv4 or IPv6 address");
    }
    const bool tls = !o.certificatePem.empty() || !o.privateKeyPem.empty();
    if (tls && (o.certificatePem.empty() || o.privateKeyPem.empty()))
        throw Error("console: TLS needs both a certificate and a private key");
    if (tls) flags |= MHD_USE_TLS;
    // TLS 1.2 and 1.3 only (GnuTLS priority string): every browser of the
    // last ten years has them, and the older versions have known attacks.
    static const char* kPriorities = "NORMAL:-VERS-ALL:+VERS-TLS1.3:+VERS-TLS1.2";
    std::vector<MHD_OptionItem> items = {
        // First, so that MHD's own messages about the options below reach the journal.
        {MHD_OPTION_EXTERNAL_LOGGER, reinterpret_cast<intptr_t>(&logFromMhd), nullptr},
        {MHD_OPTION_SOCK_ADDR, 0, &impl_->address},
        {MHD_OPTION_CONNECTION_LIMIT, static_cast<intptr_t>(o.maxConnections), nullptr},
        {MHD_OPTION_PER_IP_CONNECTION_LIMIT, static_cast<intptr_t>(o.maxConnectionsPerAddress),
         nullptr},
        // Idle connections (no request, no stream write) end after 30 s.
        {MHD_OPTION_CONNECTION_TIMEOUT, 30, nullptr},
        {MHD_OPTION_CONNECTION_MEMORY_LIMIT, 64 * 1024, nullptr},
        {MHD_OPTION_NOTIFY_COMPLETED, reinterpret_cast<intptr_t>(&Impl::completed), nullptr}};
    if (tls) {
        // MHD keeps the pointers: the strings live in impl_->options.
        items.push_back(
            {MHD_OPTION_HTTPS_MEM_CERT, 0, const_cast<char*>(o.certificatePem.c_str())});
        items.push_back({MHD_OPTION_HTTPS_MEM_KEY, 0, const_cast<char*>(o.privateKeyPem.c_str())});
        items.push_back({MHD_OPTION_HTTPS_PRIORITIES, 0, const_cast<char*>(kPriorities)});
    }
    items.push_back({MHD_OPTION_END, 0, nullptr});
    impl_->daemon = MHD_start_daemon(flags, o.port, nullptr, nullptr, &Impl::access, impl_.get(),
                                     MHD_OPTION_ARRAY, items.data(), MHD_OPTION_END);
    if (impl_->daemon == nullptr)
        throw Error("console: cannot listen on " + o.address + " port " + std::to_string(o.port) +
                    (tls ? " with TLS (address in use, or a certificate or key GnuTLS cannot "
                           "read?)"
                         : " (address in use?)"));
}

HttpServer::~HttpServer() {
    if (impl_->daemon) MHD_stop_daemon(impl_->daemon);
}

std::uint16_t HttpServer::port() const {
    const MHD_DaemonInfo* info = MHD_get_daemon_info(impl_->daemon, MHD_DAEMON_INFO_BIND_PORT);
    return info ? info->port : impl_->options.port;
}

bool HttpServer::tls() const { return !impl_->options.certificatePem.empty(); }

}  // namespace marq::console
