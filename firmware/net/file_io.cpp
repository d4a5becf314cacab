#include "file_io.h"

#include <sys/stat.h>

#include <array>

namespace marq::net::detail {

bool readFile(const std::filesystem::path& file, std::string& out) {
    const UniqueFd fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0) {
        if (errno == ENOENT) return false;
        throw Error::fromErrno(file.string() + ": cannot open", errno);
    }
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0) throw Error::fromErrno(file.string() + ": cannot stat", errno);
    if (!S_ISREG(st.st_mode)) throw Error::inFile(file, "not a regular file");
    out.resize(static_cast<std::size_t>(st.st_size));
    std::size_t done = 0;
    while (done < out.size()) {
        const ssize_t n = ::read(fd.get(), out.data() + done, out.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error::fromErrno(file.string() + ": read", errno);
        }
        if (n == 0) break;  // shrank while reading: keep what is there
        done += static_cast<std::size_t>(n);
    }
    out.resize(done);
    return true;
}

namespace {
constexpr std::array<std::uint32_t, 256> makeCrcTable() {
    std::array<std::uint32_t, 256> table{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? (c >> 1) ^ 0x82F63B78U : c >> 1;
        table[i] = c;
    }
    return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = makeCrcTable();
}  // namespace

std::uint32_t crc32c(std::string_view data, std::uint32_t crc) {
    crc = ~crc;
    for (const char ch : data) {
        crc = kCrcTable[(crc ^ static_cast<unsigned char>(ch)) & 0xFFU] ^ (crc >> 8);
    }
    return ~crc;
}

}  // namespace marq::net::detail
