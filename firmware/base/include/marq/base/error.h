#pragma once
/// \file
/// Errors with context. Anything that fails because of bad input (a file, a
/// configuration value, a command-line option) throws marq::Error whose
/// message names the place (file, line or byte offset) and what was expected.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace marq {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}

    /// "FILE:LINE: message" — for text formats.
    static Error atLine(const std::filesystem::path& file, int line, const std::string& message);
    /// "FILE: byte OFFSET: message" — for binary formats.
    static Error atByte(const std::filesystem::path& file, std::uint64_t offset,
                        const std::string& message);
    /// "FILE: message" — for errors that concern the whole file.
    static Error inFile(const std::filesystem::path& file, const std::string& message);
    /// "what: strerror(errno)" for a failed system call.
    static Error fromErrno(const std::string& what, int errnum);
};

}  // namespace marq
