#pragma once
/// \file
/// The append-only journal of applied modifying operations. Each record is
/// one committed unit (a batch, or what a script changed), fdatasync'ed before
/// the store acknowledges it:
///
///     file   = "MARQJNL1" record*
///     record = length:u32 crc:u32 seq:u64 payload       (little endian)
///
/// `length` counts the payload (an encoded batch, wire.h), `crc` is CRC-32C
/// over seq and payload, `seq` numbers the units from 1 without gaps. A power
/// cut may leave the last record torn (short, or garbled where the file ends);
/// reading discards it with a warning. A bad record with intact data after it
/// is corruption, not a torn write, and is an error.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace marq::net {

struct JournalRecord {
    std::uint64_t seq = 0;
    std::string payload;
};

struct JournalContents {
    std::vector<JournalRecord> records;
    std::uint64_t validBytes = 0;      ///< where the last complete record ends
    std::uint64_t discardedBytes = 0;  ///< the torn tail's size (0 if none)
};

/// Reads `file` (a missing file is an empty journal). Throws marq::Error
/// naming the byte offset on a bad header or corruption before the tail.
JournalContents readJournal(const std::filesystem::path& file);

class JournalWriter {
public:
    /// Opens `file` for appending after its first `validBytes` bytes (cutting
    /// off a torn tail), creating it with its header when missing. With
    /// `sync` false records are not fdatasync'ed (benchmarks only).
    JournalWriter(std::filesystem::path file, std::uint64_t validBytes, bool sync);
    ~JournalWriter();
    JournalWriter(const JournalWriter&) = delete;
    JournalWriter& operator=(const JournalWriter&) = delete;

    /// Appends one record in a single write and waits until it is on disk.
    /// Throws marq::Error; the record may then be partly written.
    void append(std::uint64_t seq, std::string_view payload);
    /// Group commit: while deferred, append() only writes and flush() makes
    /// everything written so far durable with one fdatasync.
    void deferSync(bool deferred) { deferred_ = deferred; }
    void flush();
    /// Replaces the journal by an empty one, atomically (after a snapshot).
    void reset();
    std::uint64_t size() const { return size_; }

private:
    void openForAppend(std::uint64_t validBytes);

    std::filesystem::path file_;
    bool sync_;
    bool deferred_ = false;
    bool dirty_ = false;
    int fd_ = -1;
    std::uint64_t size_ = 0;
};

/// The header every journal starts with.
inline constexpr std::string_view kJournalMagic = "MARQJNL1";
/// Bytes before a record's payload.
inline constexpr std::size_t kJournalRecordHeader = 16;

}  // namespace marq::net
