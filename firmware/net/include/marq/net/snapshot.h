#pragma once
/// \file
/// Snapshots: the whole document at a journal sequence number, so recovery
/// replays only the journal after it. Written to FILE.tmp, fsync'ed, renamed
/// over FILE and the directory fsync'ed: after a crash FILE is either the old
/// snapshot or the new one, never a mix.
///
///     file = "MARQSNP1" seq:u64 length:u64 crc:u32 xml:byte*length   (little endian)
///
/// `seq` is the last journal unit the snapshot contains; crc is CRC-32C over
/// the XML.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace marq::net {

struct Snapshot {
    std::uint64_t seq = 0;
    std::string xml;
};

/// Throws marq::Error on I/O failure (the previous snapshot is then intact).
void writeSnapshot(const std::filesystem::path& file, std::uint64_t seq, std::string_view xml);
/// nullopt when `file` does not exist; throws marq::Error if it is damaged.
std::optional<Snapshot> readSnapshot(const std::filesystem::path& file);

inline constexpr std::string_view kSnapshotMagic = "MARQSNP1";

}  // namespace marq::net
