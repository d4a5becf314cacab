#include "marq/net/snapshot.h"

#include "file_io.h"
#include "marq/base/error.h"

namespace marq::net {
namespace {
constexpr std::size_t kHeaderSize = 8 + 8 + 8 + 4;
}  // namespace

void writeSnapshot(const std::filesystem::path& file, std::uint64_t seq, std::string_view xml) {
    std::string data;
    data.reserve(kHeaderSize + xml.size());
    data.append(kSnapshotMagic);
    detail::putU64(data, seq);
    detail::putU64(data, xml.size());
    detail::putU32(data, detail::crc32c(xml));
    data.append(xml);

    std::filesystem::path temp = file;
    temp += ".tmp";
    {
        const detail::UniqueFd fd(
            ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640));
        if (fd.get() < 0) throw Error::fromErrno(temp.string() + ": cannot create", errno);
        detail::writeAll(fd.get(), data, temp);
        // The data must be on disk before the rename makes it the snapshot.
        if (::fsync(fd.get()) != 0) throw Error::fromErrno(temp.string() + ": fsync", errno);
    }
    if (::rename(temp.c_str(), file.c_str()) != 0) {
        throw Error::fromErrno(temp.string() + ": rename", errno);
    }
    detail::fsyncDirectory(file.parent_path().empty() ? "." : file.parent_path());
}

std::optional<Snapshot> readSnapshot(const std::filesystem::path& file) {
    std::string data;
    if (!detail::readFile(file, data)) return std::nullopt;
    if (data.size() < kHeaderSize || std::string_view(data).substr(0, 8) != kSnapshotMagic) {
        throw Error::atByte(file, 0, "not a marq snapshot (expected header MARQSNP1)");
    }
    Snapshot snapshot;
    snapshot.seq = detail::getLE(data, 8, 8);
    const std::uint64_t length = detail::getLE(data, 16, 8);
    const auto crc = static_cast<std::uint32_t>(detail::getLE(data, 24, 4));
    if (length != data.size() - kHeaderSize) {
        throw Error::atByte(file, 16,
                            "snapshot says " + std::to_string(length) +
                                " bytes of XML, the file has " +
                                std::to_string(data.size() - kHeaderSize));
    }
    snapshot.xml = data.substr(kHeaderSize);
    if (detail::crc32c(snapshot.xml) != crc) {
        throw Error::atByte(file, 24, "snapshot checksum mismatch: the file is damaged");
    }
    return snapshot;
}

}  // namespace marq::net
