#pragma once
/// \file
/// Private POSIX helpers shared by the replay backends.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <utility>

#include "marq/base/error.h"
#include "marq/base/unique_fd.h"

namespace marq::capture::detail {

using UniqueFd = marq::UniqueFd;

/// Opens `file` for reading and checks that it is a regular file, so that a
/// directory or a device gets a clear message instead of a confusing mmap or
/// read failure later. Returns the descriptor and the file's size.
inline std::pair<UniqueFd, std::uint64_t> openRegularFile(const std::filesystem::path& file) {
    // O_NONBLOCK: opening a FIFO by mistake must fail below, not hang here.
    UniqueFd fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
    if (fd.get() < 0) throw Error::fromErrno(file.string() + ": cannot open", errno);
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0) throw Error::fromErrno(file.string() + ": cannot stat", errno);
    if (S_ISDIR(st.st_mode)) throw Error::inFile(file, "is a directory, expected a file");
    if (!S_ISREG(st.st_mode)) throw Error::inFile(file, "not a regular file");
    return {std::move(fd), static_cast<std::uint64_t>(st.st_size)};
}

}  // namespace marq::capture::detail
