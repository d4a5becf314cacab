#include "marq/base/log.h"

#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <cstdlib>
#include <string>

#include "marq/base/error.h"

namespace marq {
namespace {

LogLevel initialLevel() {
    const char* env = std::getenv("MARQ_LOG_LEVEL");
    if (env == nullptr || *env == '\0') return LogLevel::Notice;
    try {
        return parseLogLevel(env);
    } catch (const Error&) {
        return LogLevel::Notice;
    }
}

std::atomic<int>& levelStorage() {
    static std::atomic<int> level{static_cast<int>(initialLevel())};
    return level;
}

std::string& programName() {
    static std::string name = "marq";
    return name;
}

// One decimal number of JOURNAL_STREAM; false unless the whole text is one.
bool parseDecimal(std::string_view text, unsigned long long& value) {
    if (text.empty()) return false;
    const char* last = text.data() + text.size();
    auto [rest, error] = std::from_chars(text.data(), last, value);
    return error == std::errc() && rest == last;
}

// journald parses "<N>" prefixes on a service's stderr. The variable is
// inherited by children whose stderr was redirected (a shell pipe, a file), so
// it only counts while it still names stderr's file; decided once, at the
// first line.
bool stderrIsJournal() {
    static const bool journal = isJournalStream(STDERR_FILENO, std::getenv("JOURNAL_STREAM"));
    return journal;
}

std::string_view levelWord(LogLevel level) {
    switch (level) {
        case LogLevel::Error: return "error";
        case LogLevel::Warning: return "warning";
        case LogLevel::Notice: return "notice";
        case LogLevel::Info: return "info";
        case LogLevel::Debug: return "debug";
    }
    return "log";
}

}  // namespace

bool isJournalStream(int fd, const char* journalStream) {
    if (journalStream == nullptr) return false;
    std::string_view value(journalStream);
    std::size_t colon = value.find(':');
    if (colon == std::string_view::npos) return false;
    unsigned long long device = 0, inode = 0;
    if (!parseDecimal(value.substr(0, colon), device) ||
        !parseDecimal(value.substr(colon + 1), inode)) {
        return false;
    }
    struct stat status {};
    if (::fstat(fd, &status) != 0) return false;
    return status.st_dev == device && status.st_ino == inode;
}

void setLogLevel(LogLevel level) { levelStorage().store(static_cast<int>(level)); }

LogLevel logLevel() {
    return static_cast<LogLevel>(levelStorage().load(std::memory_order_relaxed));
}

LogLevel parseLogLevel(std::string_view name) {
    for (LogLevel level :
         {LogLevel::Error, LogLevel::Warning, LogLevel::Notice, LogLevel::Info, LogLevel::Debug}) {
        if (name == levelWord(level)) return level;
    }
    throw Error("unknown log level '" + std::string(name) +
                "' (expected error, warning, notice, info or debug)");
}

void setLogProgramName(std::string_view name) { programName() = std::string(name); }

void logLine(LogLevel level, std::string_view message) {
    // One writev per line keeps concurrent lines whole (a pipe or socket
    // takes up to PIPE_BUF, 4096 bytes, atomically) and allocates nothing, so
    // a hot path may log a rate-limited warning without breaking its
    // no-allocation contract. A failed log write has nowhere better to go.
    char priority[4] = {'<', static_cast<char>('0' + static_cast<int>(level)), '>', '\0'};
    const std::string_view word = levelWord(level);
    const std::string& name = programName();
    auto piece = [](std::string_view text) {
        return iovec{const_cast<char*>(text.data()), text.size()};
    };
    iovec parts[6];
    int count = 0;
    if (stderrIsJournal()) {
        parts[count++] = piece(std::string_view(priority, 3));
    } else {
        parts[count++] = piece(name);
        parts[count++] = piece(": ");
        parts[count++] = piece(word);
        parts[count++] = piece(": ");
    }
    parts[count++] = piece(message);
    parts[count++] = piece("\n");
    [[maybe_unused]] ssize_t written = ::writev(STDERR_FILENO, parts, count);
}

}  // namespace marq
