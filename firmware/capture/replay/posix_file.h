#pragma once
/// \file
/// Private helpers shared by the file-backed (replay) sources.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <utility>

#include "marq/base/error.h"
#include "marq/base/unique_fd.h"
#include "marq/capture/frame_pool.h"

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

/// A slot for the next frame of a file-backed source. Its frames are views of
/// the mapping, so a full pool means a consumer holds on to every frame.
inline std::size_t takeFreeSlot(const FramePool& pool, const std::filesystem::path& file) {
    const std::size_t slot = pool.findFree();
    if (slot == pool.size()) {
        throw Error::inFile(file, "all " + std::to_string(pool.size()) +
                                      " frames are still held by their consumers");
    }
    return slot;
}

}  // namespace marq::capture::detail
