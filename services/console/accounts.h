#pragma once
// Staff accounts of the console (docs/console.md, "Accounts"): one line per
// account in a file written by `marq-consoled user add`, shaped like
// /etc/shadow so an installer can read it:
//
//   NAME:ROLE:$argon2id$v=19$m=65536,t=2,p=1$SALT$HASH
//
// Passwords are hashed with libsodium's Argon2id (crypto_pwhash_str) at its
// INTERACTIVE limits (64 MiB, 2 passes: about 0.1 s on one core of the
// build machine), so a stolen file costs an attacker that much per guess.
//
// Thread safety: AccountFile is guarded by its own mutex (HTTP threads
// verify logins concurrently); hashPassword/verifyPassword are reentrant.

#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace marq::console {

/// What an account may do: viewer sees, staff also switches modes, admin
/// also sees the audit log of everybody. Ordered: a higher role has every
/// right of a lower one.
enum class Role { Viewer = 0, Staff = 1, Admin = 2 };

std::string_view roleName(Role role);
/// nullopt for anything but "viewer", "staff", "admin".
std::optional<Role> parseRole(std::string_view name);

struct Account {
    std::string name;
    Role role = Role::Viewer;
    std::string hash;  ///< crypto_pwhash_str's string
};

/// 1-32 letters, digits, '.', '-' or '_' (no ':' for the file, no markup
/// for the audit log).
bool validAccountName(std::string_view name);

/// Argon2id; throws marq::Error when libsodium cannot (out of memory).
std::string hashPassword(std::string_view password);
bool verifyPassword(const std::string& hash, std::string_view password);

class AccountFile {
public:
    explicit AccountFile(std::filesystem::path file);

    /// The account when `password` is its password; nullopt otherwise (also
    /// for an unknown name, after the same work as for a known one, so the
    /// answer time does not tell which names exist). Re-reads the file when
    /// it changed on disk, so `user add` needs no restart.
    std::optional<Account> verify(std::string_view name, std::string_view password);

    /// The role `name` has in the file now (re-read when it changed);
    /// nullopt when the account is gone. A session asks on every request,
    /// so a removed account or a lowered role takes effect at once.
    std::optional<Role> currentRole(std::string_view name);

    /// Reads the file now; throws marq::Error "FILE:LINE: reason".
    std::vector<Account> load() const;
    /// Adds or replaces `name`; writes the file atomically with mode 0640.
    void put(const std::string& name, Role role, std::string_view password);
    /// False when there was no such account.
    bool remove(const std::string& name);

    const std::filesystem::path& path() const { return file_; }

private:
    void save(const std::vector<Account>& accounts) const;
    void refresh();

    std::filesystem::path file_;
    std::mutex mutex_;
    std::vector<Account> cached_;
    std::filesystem::file_time_type cachedTime_{};
    bool loaded_ = false;
    std::string dummyHash_;  // verified against for unknown names
};

}  // namespace marq::console
