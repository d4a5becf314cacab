#pragma once
// Logged-in staff and the login rate limit (docs/console.md, "Security").
//
// A session is a 256-bit random token in a Secure, HttpOnly, SameSite=Strict
// cookie, with its own 256-bit CSRF token that the page sends back in the
// X-CSRF-Token header of every state-changing request (the page reads it
// from the login answer; another site can neither read it nor, with
// SameSite=Strict, ride the cookie). A session ends at a fixed lifetime
// from login (default a shift, 8 h), at logout, or when its account is gone.
//
// Thread safety: both classes lock internally (HTTP threads share them).
// Time is passed in, so tests need not wait.

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "accounts.h"

namespace marq::console {

using Clock = std::chrono::steady_clock;

struct Session {
    std::string token;
    std::string csrf;
    std::string user;
    Role role = Role::Viewer;
    Clock::time_point expires;
};

/// 32 random bytes as 64 hex digits (libsodium's randombytes_buf).
std::string randomToken();
/// Compares in time independent of where the strings differ.
bool sameSecret(const std::string& a, const std::string& b);

class SessionTable {
public:
    /// At most `maxSessions` live sessions: the oldest is dropped beyond
    /// (a script logging in in a loop cannot grow the table).
    SessionTable(std::chrono::seconds lifetime, std::size_t maxSessions = 1024);

    Session open(const Account& account, Clock::time_point now);
    /// The live session of `token`; expired ones are forgotten here.
    std::optional<Session> find(const std::string& token, Clock::time_point now);
    void close(const std::string& token);
    std::chrono::seconds lifetime() const { return lifetime_; }
    std::size_t size();

private:
    std::chrono::seconds lifetime_;
    std::size_t maxSessions_;
    std::mutex mutex_;
    std::map<std::string, Session> sessions_;
};

/// Failed logins per client address and per account name: after
/// `maxFailures` within `window` the key is refused until the oldest failure
/// leaves the window. With the defaults (5 in 5 min) a guesser gets 60 tries
/// an hour per address, and Argon2id makes each cost 0.1 s of server CPU
/// only when allowed.
class LoginLimiter {
public:
    LoginLimiter(int maxFailures = 5, std::chrono::seconds window = std::chrono::minutes(5));

    /// 0 when `key` may try now, else the seconds until it may.
    std::chrono::seconds retryAfter(const std::string& key, Clock::time_point now);
    void failed(const std::string& key, Clock::time_point now);
    void succeeded(const std::string& key);

private:
    void forgetOld(const std::string& key, Clock::time_point now);

    int maxFailures_;
    std::chrono::seconds window_;
    std::mutex mutex_;
    std::map<std::string, std::vector<Clock::time_point>> failures_;
};

}  // namespace marq::console
