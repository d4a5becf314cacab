#include "sessions.h"

#include <sodium.h>

#include <algorithm>

#include "marq/base/error.h"

namespace marq::console {

std::string randomToken() {
    if (sodium_init() < 0) throw Error("libsodium: cannot initialise (no random source?)");
    unsigned char bytes[32];
    randombytes_buf(bytes, sizeof bytes);
    char hex[sizeof bytes * 2 + 1];
    sodium_bin2hex(hex, sizeof hex, bytes, sizeof bytes);
    return hex;
}

bool sameSecret(const std::string& a, const std::string& b) {
    if (a.size() != b.size() || a.empty()) return false;
    return sodium_memcmp(a.data(), b.data(), a.size()) == 0;
}

SessionTable::SessionTable(std::chrono::seconds lifetime, std::size_t maxSessions)
    : lifetime_(lifetime), maxSessions_(maxSessions) {}

Session SessionTable::open(const Account& account, Clock::time_point now) {
    Session s{randomToken(), randomToken(), account.name, account.role, now + lifetime_};
    const std::lock_guard lock(mutex_);
    while (sessions_.size() >= maxSessions_) {
        const auto oldest = std::min_element(
            sessions_.begin(), sessions_.end(),
            [](const auto& x, const auto& y) { return x.second.expires < y.second.expires; });
        sessions_.erase(oldest);
    }
    sessions_[s.token] = s;
    return s;
}

std::optional<Session> SessionTable::find(const std::string& token, Clock::time_point now) {
    const std::lock_guard lock(mutex_);
    const auto it = sessions_.find(token);
    if (it == sessions_.end()) return std::nullopt;
    if (now >= it->second.expires) {
        sessions_.erase(it);
        return std::nullopt;
    }
    return it->second;
}

void SessionTable::close(const std::string& token) {
    const std::lock_guard lock(mutex_);
    sessions_.erase(token);
}

std::size_t SessionTable::size() {
    const std::lock_guard lock(mutex_);
    return sessions_.size();
}

LoginLimiter::LoginLimiter(int maxFailures, std::chrono::seconds window)
    : maxFailures_(maxFailures), window_(window) {}

void LoginLimiter::forgetOld(const std::string& key, Clock::time_point now) {
    auto it = failures_.find(key);
    if (it == failures_.end()) return;
    auto& times = it->second;
    times.erase(std::remove_if(times.begin(), times.end(),
                               [&](Clock::time_point t) { return now - t >= window_; }),
                times.end());
    if (times.empty()) failures_.erase(it);
}

std::chrono::seconds LoginLimiter::retryAfter(const std::string& key, Clock::time_point now) {
    const std::lock_guard lock(mutex_);
    forgetOld(key, now);
    const auto it = failures_.find(key);
    if (it == failures_.end() || static_cast<int>(it->second.size()) < maxFailures_)
        return std::chrono::seconds(0);
    const auto free = it->second.front() + window_;
    return std::max(std::chrono::seconds(1), std::chrono::ceil<std::chrono::seconds>(free - now));
}

void LoginLimiter::failed(const std::string& key, Clock::time_point now) {
    const std::lock_guard lock(mutex_);
    forgetOld(key, now);
    failures_[key].push_back(now);
    // Bounded memory: a flood of distinct keys drops the whole table
    // rather than growing it (each key then starts over, still limited by
    // Argon2id's cost).
    if (failures_.size() > 100000) failures_.clear();
}

void LoginLimiter::succeeded(const std::string& key) {
    const std::lock_guard lock(mutex_);
    failures_.erase(key);
}

}  // namespace marq::console
