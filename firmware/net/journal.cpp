#include "marq/net/journal.h"

#include <algorithm>
#include <utility>

#include "file_io.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/wire.h"

namespace marq::net {
namespace {

using detail::getLE;

std::uint32_t recordCrc(std::string_view seqAndPayload) { return detail::crc32c(seqAndPayload); }

bool allZero(std::string_view bytes) {
    return std::all_of(bytes.begin(), bytes.end(), [](char c) { return c == 0; });
}

}  // namespace

JournalContents readJournal(const std::filesystem::path& file) {
    JournalContents contents;
    std::string data;
    if (!detail::readFile(file, data)) return contents;
    const std::string_view bytes(data);
    if (bytes.size() < kJournalMagic.size()) {
        // Cut while being created: nothing was ever acknowledged from it.
        if (kJournalMagic.substr(0, bytes.size()) != bytes) {
            throw Error::atByte(file, 0, "not a marq journal (bad header)");
        }
        contents.discardedBytes = bytes.size();
        return contents;
    }
    if (bytes.substr(0, kJournalMagic.size()) != kJournalMagic) {
        throw Error::atByte(file, 0, "not a marq journal (expected header MARQJNL1)");
    }
    std::size_t pos = kJournalMagic.size();
    while (pos < bytes.size()) {
        const std::size_t left = bytes.size() - pos;
        const char* problem = nullptr;
        std::uint64_t length = 0;
        if (left < kJournalRecordHeader) {
            problem = "incomplete record header";
        } else {
            length = getLE(bytes, pos, 4);
            const auto crc = static_cast<std::uint32_t>(getLE(bytes, pos + 4, 4));
            if (length > kJournalLimits.bytes) {
                problem = "record length beyond the limit";
            } else if (length > left - kJournalRecordHeader) {
                problem = "record runs past the end of the file";
            } else if (recordCrc(bytes.substr(pos + 8, 8 + length)) != crc) {
                problem = "record checksum mismatch";
            }
        }
        if (problem != nullptr) {
            // A torn write only ever hits the end: the record reaches the end
            // of the file, or the rest is the zeros of unwritten blocks.
            const bool reachesEnd =
                left < kJournalRecordHeader || kJournalRecordHeader + length >= left;
            if (!reachesEnd && !allZero(bytes.substr(pos))) {
                throw Error::atByte(
                    file, pos, std::string(problem) + " with data after it: corrupt, not torn");
            }
            MARQ_LOG(Warning) << file.string() << ": byte " << pos << ": discarding a torn last "
                              << "record (" << left << " bytes, " << problem
                              << "), left by an interrupted write";
            contents.discardedBytes = left;
            break;
        }
        JournalRecord record;
        record.seq = getLE(bytes, pos + 8, 8);
        if (!contents.records.empty() && record.seq != contents.records.back().seq + 1) {
            throw Error::atByte(file, pos,
                                "record " + std::to_string(record.seq) + " follows record " +
                                    std::to_string(contents.records.back().seq) + ": sequence gap");
        }
        record.payload = bytes.substr(pos + kJournalRecordHeader, length);
        contents.records.push_back(std::move(record));
        pos += kJournalRecordHeader + length;
    }
    contents.validBytes = pos;
    return contents;
}

JournalWriter::JournalWriter(std::filesystem::path file, std::uint64_t validBytes, bool sync)
    : file_(std::move(file)), sync_(sync) {
    openForAppend(validBytes);
}

JournalWriter::~JournalWriter() {
    if (fd_ >= 0) ::close(fd_);
}

void JournalWriter::openForAppend(std::uint64_t validBytes) {
    fd_ = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0640);
    if (fd_ < 0) throw Error::fromErrno(file_.string() + ": cannot open journal", errno);
    if (validBytes < kJournalMagic.size()) {
        // New (or cut while being created): write the header and make the
        // file's existence durable before any record is acknowledged.
        if (::ftruncate(fd_, 0) != 0) throw Error::fromErrno(file_.string() + ": truncate", errno);
        detail::writeAll(fd_, kJournalMagic, file_);
        if (::fsync(fd_) != 0) throw Error::fromErrno(file_.string() + ": fsync", errno);
        detail::fsyncDirectory(file_.parent_path().empty() ? "." : file_.parent_path());
        size_ = kJournalMagic.size();
        return;
    }
    // Cut off a torn tail so new records follow the last complete one.
    if (::ftruncate(fd_, static_cast<off_t>(validBytes)) != 0) {
        throw Error::fromErrno(file_.string() + ": truncate", errno);
    }
    if (::fsync(fd_) != 0) throw Error::fromErrno(file_.string() + ": fsync", errno);
    if (::lseek(fd_, static_cast<off_t>(validBytes), SEEK_SET) < 0) {
        throw Error::fromErrno(file_.string() + ": seek", errno);
    }
    size_ = validBytes;
}

void JournalWriter::append(std::uint64_t seq, std::string_view payload) {
    if (payload.size() > kJournalLimits.bytes) {
        throw Error::inFile(file_, "journal record of " + std::to_string(payload.size()) +
                                       " bytes exceeds the limit");
    }
    std::string record;
    record.reserve(kJournalRecordHeader + payload.size());
    detail::putU32(record, static_cast<std::uint32_t>(payload.size()));
    detail::putU32(record, 0);  // crc, filled below
    detail::putU64(record, seq);
    record.append(payload);
    const std::uint32_t crc = recordCrc(std::string_view(record).substr(8));
    for (int i = 0; i < 4; ++i) record[4 + i] = static_cast<char>(crc >> (8 * i));
    // One write per record: a crash tears at most this record.
    detail::writeAll(fd_, record, file_);
    // fdatasync also writes the new file size, which is all the metadata an
    // append needs; it skips the timestamps fsync would flush.
    size_ += record.size();
    dirty_ = true;
    if (!deferred_) flush();
}

void JournalWriter::flush() {
    if (!dirty_) return;
    if (sync_ && ::fdatasync(fd_) != 0) {
        throw Error::fromErrno(file_.string() + ": fdatasync", errno);
    }
    dirty_ = false;
}

void JournalWriter::reset() {
    std::filesystem::path temp = file_;
    temp += ".tmp";
    detail::UniqueFd fd(::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640));
    if (fd.get() < 0) throw Error::fromErrno(temp.string() + ": cannot create", errno);
    detail::writeAll(fd.get(), kJournalMagic, temp);
    if (::fsync(fd.get()) != 0) throw Error::fromErrno(temp.string() + ": fsync", errno);
    if (::rename(temp.c_str(), file_.c_str()) != 0) {
        throw Error::fromErrno(temp.string() + ": rename", errno);
    }
    ::close(fd_);
    fd_ = fd.release();  // the descriptor now names the renamed file, at its end
    size_ = kJournalMagic.size();
    dirty_ = false;  // what was written before is in the (fsync'ed) snapshot
    detail::fsyncDirectory(file_.parent_path().empty() ? "." : file_.parent_path());
}

}  // namespace marq::net
