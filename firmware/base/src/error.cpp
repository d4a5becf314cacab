#include "marq/base/error.h"

#include <cstring>

namespace marq {

Error Error::atLine(const std::filesystem::path& file, int line, const std::string& message) {
    return Error(file.string() + ":" + std::to_string(line) + ": " + message);
}

Error Error::atByte(const std::filesystem::path& file, std::uint64_t offset,
                    const std::string& message) {
    return Error(file.string() + ": byte " + std::to_string(offset) + ": " + message);
}

Error Error::inFile(const std::filesystem::path& file, const std::string& message) {
    return Error(file.string() + ": " + message);
}

Error Error::fromErrno(const std::string& what, int errnum) {
    return Error(what + ": " + std::strerror(errnum));
}

}  // namespace marq
