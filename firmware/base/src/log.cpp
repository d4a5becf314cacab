#include "marq/base/log.h"

#include <unistd.h>

#include <atomic>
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

// journald parses "<N>" prefixes on a service's stderr; JOURNAL_STREAM tells
// us stderr is connected to it.
bool stderrIsJournal() {
    static const bool journal = std::getenv("JOURNAL_STREAM") != nullptr;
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
    std::string line;
    line.reserve(message.size() + 32);
    if (stderrIsJournal()) {
        line += '<';
        line += std::to_string(static_cast<int>(level));
        line += '>';
    } else {
        line += programName();
        line += ": ";
        line += levelWord(level);
        line += ": ";
    }
    line += message;
    line += '\n';
    // One write per line keeps concurrent lines whole; a failed log write has
    // nowhere better to be reported.
    [[maybe_unused]] ssize_t written = ::write(STDERR_FILENO, line.data(), line.size());
}

}  // namespace marq
