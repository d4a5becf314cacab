#pragma once
/// \file
/// Levelled logging to the systemd journal. When stderr is the journal
/// (JOURNAL_STREAM names stderr's file, see isJournalStream) each line carries an sd-daemon "<N>"
/// priority prefix that journald turns into the entry's level; on a terminal lines read "marq:
/// warning: ...". One write(2) per line, so lines from different threads never interleave.

#include <sstream>
#include <string_view>

namespace marq {

enum class LogLevel : int { Error = 3, Warning = 4, Notice = 5, Info = 6, Debug = 7 };

/// Messages above this level are dropped. Default Notice; MARQ_LOG_LEVEL
/// (error|warning|notice|info|debug) overrides it at start-up.
void setLogLevel(LogLevel level);
LogLevel logLevel();
/// Parses "error", "warning", "notice", "info", "debug"; throws marq::Error otherwise.
LogLevel parseLogLevel(std::string_view name);
/// The program name printed before each line on a terminal.
void setLogProgramName(std::string_view name);

void logLine(LogLevel level, std::string_view message);

/// True when `journalStream` (JOURNAL_STREAM's value, "DEVICE:INODE" in
/// decimal, or null) names the file open on `fd`: systemd.exec(5) says to
/// compare it with fstat(2), since a child whose stderr was redirected
/// inherits the variable. Decided once per process for stderr, at the first
/// logged line.
bool isJournalStream(int fd, const char* journalStream);

class LogMessage {
public:
    explicit LogMessage(LogLevel level) : level_(level) {}
    LogMessage(const LogMessage&) = delete;
    LogMessage& operator=(const LogMessage&) = delete;
    ~LogMessage() { logLine(level_, stream_.str()); }
    template <typename T>
    LogMessage& operator<<(const T& value) {
        stream_ << value;
        return *this;
    }

private:
    LogLevel level_;
    std::ostringstream stream_;
};

}  // namespace marq

/// MARQ_LOG(Info) << "opened " << path;  — the message is not even formatted
/// when the level is filtered out.
#define MARQ_LOG(level)                                 \
    if (::marq::LogLevel::level > ::marq::logLevel()) { \
    } else                                              \
        ::marq::LogMessage(::marq::LogLevel::level)
