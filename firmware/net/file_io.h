#pragma once
/// \file
/// Private POSIX helpers for the journal and the snapshots: an owned
/// descriptor, complete writes, directory fsync, CRC-32C.

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>

#include "marq/base/error.h"
#include "marq/base/unique_fd.h"

namespace marq::net::detail {

using UniqueFd = marq::UniqueFd;

/// Writes all of `data`, resuming after signals and short writes; throws marq::Error.
inline void writeAll(int fd, std::string_view data, const std::filesystem::path& file) {
    while (!data.empty()) {
        const ssize_t n = ::write(fd, data.data(), data.size());
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error::fromErrno(file.string() + ": write", errno);
        }
        if (n == 0) throw Error::inFile(file, "write made no progress");
        data.remove_prefix(static_cast<std::size_t>(n));
    }
}

/// fsync of a directory, so a create or rename in it survives a power cut.
inline void fsyncDirectory(const std::filesystem::path& dir) {
    const UniqueFd fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (fd.get() < 0) throw Error::fromErrno(dir.string() + ": open directory", errno);
    if (::fsync(fd.get()) != 0) throw Error::fromErrno(dir.string() + ": fsync", errno);
}

/// The whole file, or nothing (and false) when it does not exist.
bool readFile(const std::filesystem::path& file, std::string& out);

/// CRC-32C (Castagnoli), bitwise-table; detects torn and garbled records.
std::uint32_t crc32c(std::string_view data, std::uint32_t crc = 0);

inline void putU32(std::string& out, std::uint32_t v) {
    for (int shift = 0; shift < 32; shift += 8) out.push_back(static_cast<char>(v >> shift));
}
inline void putU64(std::string& out, std::uint64_t v) {
    for (int shift = 0; shift < 64; shift += 8) out.push_back(static_cast<char>(v >> shift));
}
inline std::uint64_t getLE(std::string_view bytes, std::size_t at, int size) {
    std::uint64_t v = 0;
    for (int i = 0; i < size; ++i) {
        v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
    }
    return v;
}

}  // namespace marq::net::detail
