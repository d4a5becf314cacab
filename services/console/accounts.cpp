#include "accounts.h"

#include <sodium.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <fstream>

#include "marq/base/error.h"

namespace marq::console {
namespace {

void initSodium() {
    // Idempotent and thread-safe after the first call; -1 only when the
    // system's random source is missing.
    if (sodium_init() < 0) throw Error("libsodium: cannot initialise (no random source?)");
}

}  // namespace

std::string_view roleName(Role role) {
    switch (role) {
        case Role::Viewer: return "viewer";
        case Role::Staff: return "staff";
        case Role::Admin: return "admin";
    }
    return "viewer";
}

std::optional<Role> parseRole(std::string_view name) {
    if (name == "viewer") return Role::Viewer;
    if (name == "staff") return Role::Staff;
    if (name == "admin") return Role::Admin;
    return std::nullopt;
}

bool validAccountName(std::string_view name) {
    if (name.empty() || name.size() > 32) return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               c == '.' || c == '-' || c == '_';
    });
}

std::string hashPassword(std::string_view password) {
    initSodium();
    char out[crypto_pwhash_STRBYTES];
    if (crypto_pwhash_str(out, password.data(), password.size(), crypto_pwhash_OPSLIMIT_INTERACTIVE,
                          crypto_pwhash_MEMLIMIT_INTERACTIVE) != 0)
        throw Error("libsodium: hashing a password failed (out of memory?)");
    return out;
}

bool verifyPassword(const std::string& hash, std::string_view password) {
    initSodium();
    return crypto_pwhash_str_verify(hash.c_str(), password.data(), password.size()) == 0;
}

AccountFile::AccountFile(std::filesystem::path file) : file_(std::move(file)) {}

std::vector<Account> AccountFile::load() const {
    std::ifstream in(file_);
    if (!in) throw Error::inFile(file_, "cannot open the account file");
    std::vector<Account> accounts;
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (line.empty() || line[0] == '#') continue;
        const auto first = line.find(':');
        const auto second = first == std::string::npos ? first : line.find(':', first + 1);
        if (second == std::string::npos)
            throw Error::atLine(file_, number, "expected NAME:ROLE:HASH");
        Account a;
        a.name = line.substr(0, first);
        const auto role = parseRole(line.substr(first + 1, second - first - 1));
        a.hash = line.substr(second + 1);
        if (!validAccountName(a.name))
            throw Error::atLine(file_, number, "bad account name '" + a.name + "'");
        if (!role)
            throw Error::atLine(file_, number,
                                "role must be viewer, staff or admin (account " + a.name + ")");
        if (a.hash.rfind("$argon2id$", 0) != 0)
            throw Error::atLine(file_, number,
                                "the hash of " + a.name +
                                    " is not an Argon2id string (use marq-consoled user add)");
        a.role = *role;
        accounts.push_back(std::move(a));
    }
    return accounts;
}

void AccountFile::refresh() {
    std::error_code ec;
    const auto time = std::filesystem::last_write_time(file_, ec);
    if (ec) {
        cached_.clear();  // no file: nobody can log in
        loaded_ = false;
        return;
    }
    if (loaded_ && time == cachedTime_) return;
    cached_ = load();
    cachedTime_ = time;
    loaded_ = true;
}

std::optional<Account> AccountFile::verify(std::string_view name, std::string_view password) {
    Account found;
    {
        const std::lock_guard lock(mutex_);
        refresh();
        if (dummyHash_.empty()) dummyHash_ = hashPassword("no such account");
        const auto it = std::find_if(cached_.begin(), cached_.end(),
                                     [&](const Account& a) { return a.name == name; });
        found = it != cached_.end() ? *it : Account{{}, Role::Viewer, dummyHash_};
    }
    // Outside the lock: 0.1 s of Argon2id must not hold up other logins' file check.
    const bool ok = verifyPassword(found.hash, password);
    if (!ok || found.name.empty()) return std::nullopt;
    return found;
}

std::optional<Role> AccountFile::currentRole(std::string_view name) {
    const std::lock_guard lock(mutex_);
    refresh();
    const auto it = std::find_if(cached_.begin(), cached_.end(),
                                 [&](const Account& a) { return a.name == name; });
    if (it == cached_.end()) return std::nullopt;
    return it->role;
}

void AccountFile::save(const std::vector<Account>& accounts) const {
    const std::filesystem::path tmp = file_.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << "# marq-consoled accounts (NAME:ROLE:ARGON2ID); edit with marq-consoled user\n";
        for (const auto& a : accounts)
            out << a.name << ':' << roleName(a.role) << ':' << a.hash << '\n';
        if (!out) throw Error::fromErrno("cannot write " + tmp.string(), errno);
    }
    // Readable by the service's group only: the hashes are what an
    // attacker would grind offline.
    if (::chmod(tmp.c_str(), 0640) != 0)
        throw Error::fromErrno("cannot chmod " + tmp.string(), errno);
    if (std::rename(tmp.c_str(), file_.c_str()) != 0)
        throw Error::fromErrno("cannot rename " + tmp.string(), errno);
}

void AccountFile::put(const std::string& name, Role role, std::string_view password) {
    if (!validAccountName(name))
        throw Error("account name '" + name + "' must be 1-32 letters, digits, '.', '-' or '_'");
    if (password.size() < 8) throw Error("the password must have at least 8 characters");
    const std::lock_guard lock(mutex_);
    std::vector<Account> accounts =
        std::filesystem::exists(file_) ? load() : std::vector<Account>{};
    const std::string hash = hashPassword(password);
    const auto it = std::find_if(accounts.begin(), accounts.end(),
                                 [&](const Account& a) { return a.name == name; });
    if (it != accounts.end()) {
        it->role = role;
        it->hash = hash;
    } else {
        accounts.push_back({name, role, hash});
    }
    save(accounts);
    loaded_ = false;
}

bool AccountFile::remove(const std::string& name) {
    const std::lock_guard lock(mutex_);
    std::vector<Account> accounts = load();
    const auto end = std::remove_if(accounts.begin(), accounts.end(),
                                    [&](const Account& a) { return a.name == name; });
    if (end == accounts.end()) return false;
    accounts.erase(end, accounts.end());
    save(accounts);
    loaded_ = false;
    return true;
}

}  // namespace marq::console
