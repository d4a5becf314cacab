#include "marq/capture/y4m_source.h"

#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>
#include <string>
#include <string_view>

#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "replay/pacing.h"
#include "replay/posix_file.h"

namespace marq::capture {
namespace {

constexpr std::string_view kMagic = "YUV4MPEG2 ";
constexpr std::string_view kFrameMarker = "FRAME";
constexpr int kMaxDimension = 16384;
// FRAME parameters are rare and short in practice; the bound keeps a corrupt
// file from making open() search gigabytes for a newline.
constexpr std::size_t kMaxFrameHeader = 1024;
constexpr std::string_view kAcceptedColourSpaces = "Cmono, C420, C420jpeg, C420paldv, C420mpeg2";

// 128-bit intermediate so sequence * 1e9 * den cannot overflow for any
// sequence a stream will ever reach.
__extension__ typedef __int128 Int128;

// Shows a few bytes of the input in an error message, escaping unprintable
// ones so a binary blob does not garble the terminal.
std::string quoteBytes(const unsigned char* p, std::size_t n) {
    constexpr std::size_t kMaxShown = 12;
    std::string out = "'";
    for (std::size_t i = 0; i < std::min(n, kMaxShown); ++i) {
        const unsigned char c = p[i];
        if (c >= 0x20 && c < 0x7f && c != '\'' && c != '\\') {
            out += static_cast<char>(c);
        } else {
            static constexpr char kHex[] = "0123456789abcdef";
            out += "\\x";
            out += kHex[c >> 4];
            out += kHex[c & 0xf];
        }
    }
    out += n > kMaxShown ? "'..." : "'";
    return out;
}

bool parsePositiveInt(std::string_view text, int& value) {
    if (text.empty() || text.front() < '0' || text.front() > '9') return false;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    return ec == std::errc{} && end == text.data() + text.size() && value > 0;
}

struct StreamHeader {
    int width = 0;
    int height = 0;
    int fpsNumerator = 30;  // the Y4M convention when F is absent
    int fpsDenominator = 1;
    PixelFormat format = PixelFormat::Yuv420;  // no C tag means 4:2:0
    std::size_t firstFrameOffset = 0;
};

StreamHeader parseStreamHeader(const std::filesystem::path& file, const unsigned char* data,
                               std::size_t size) {
    if (size < kMagic.size() || std::memcmp(data, kMagic.data(), kMagic.size()) != 0) {
        throw Error::atByte(file, 0,
                            "not a YUV4MPEG2 file (expected 'YUV4MPEG2 ', found " +
                                quoteBytes(data, std::min(size, kMagic.size())) + ")");
    }
    const auto* newline = static_cast<const unsigned char*>(
        std::memchr(data + kMagic.size(), '\n', size - kMagic.size()));
    if (newline == nullptr) {
        throw Error::atByte(file, size, "stream header is not terminated by a newline");
    }
    const std::size_t end = static_cast<std::size_t>(newline - data);
    const std::string_view line(reinterpret_cast<const char*>(data), end);

    StreamHeader header;
    bool haveWidth = false, haveHeight = false;
    std::size_t pos = kMagic.size();
    while (pos < end) {
        if (line[pos] == ' ') {  // tolerate doubled separators
            ++pos;
            continue;
        }
        const std::size_t tokenEnd = std::min(line.find(' ', pos), end);
        const std::string_view token = line.substr(pos, tokenEnd - pos);
        const std::string_view value = token.substr(1);
        const auto fail = [&](const std::string& message) {
            return Error::atByte(file, pos, message);
        };
        switch (token.front()) {
            case 'W':
            case 'H': {
                int& dim = token.front() == 'W' ? header.width : header.height;
                const char* what = token.front() == 'W' ? "width" : "height";
                if (!parsePositiveInt(value, dim)) {
                    throw fail("invalid " + std::string(what) + " '" + std::string(token) +
                               "' (expected a positive integer)");
                }
                if (dim > kMaxDimension) {
                    throw fail(std::string(what) + " '" + std::string(token) +
                               "' exceeds the limit of " + std::to_string(kMaxDimension));
                }
                (token.front() == 'W' ? haveWidth : haveHeight) = true;
                break;
            }
            case 'F': {
                const std::size_t colon = value.find(':');
                if (colon == std::string_view::npos ||
                    !parsePositiveInt(value.substr(0, colon), header.fpsNumerator) ||
                    !parsePositiveInt(value.substr(colon + 1), header.fpsDenominator)) {
                    throw fail("invalid frame rate '" + std::string(token) +
                               "' (expected Fnum:den with both positive, e.g. F30000:1001)");
                }
                break;
            }
            case 'I':
                if (value == "p" || value == "?") break;
                if (value == "t" || value == "b" || value == "m") {
                    throw fail("interlaced video '" + std::string(token) +
                               "' is not supported (expected Ip or I?)");
                }
                throw fail("unknown interlacing '" + std::string(token) + "' (expected Ip or I?)");
            case 'C':
                if (value == "mono") {
                    header.format = PixelFormat::Grey;
                } else if (value == "420" || value == "420jpeg" || value == "420paldv" ||
                           value == "420mpeg2") {
                    header.format = PixelFormat::Yuv420;
                } else {
                    throw fail("unsupported colour space '" + std::string(token) +
                               "' (accepted: " + std::string(kAcceptedColourSpaces) + ")");
                }
                break;
            default:
                // A (aspect), X (application data) and tags from later spec
                // revisions do not change how the pixels are laid out.
                break;
        }
        pos = tokenEnd;
    }
    if (!haveWidth) throw Error::atByte(file, 0, "stream header has no width tag (W)");
    if (!haveHeight) throw Error::atByte(file, 0, "stream header has no height tag (H)");
    header.firstFrameOffset = end + 1;
    return header;
}

}  // namespace

struct Y4mSource::Impl {
    std::filesystem::path file;
    Pacing pacing = Pacing::AsFastAsPossible;
    bool loop = false;

    const unsigned char* data = nullptr;
    std::size_t size = 0;
    StreamInfo info;
    std::size_t firstFrameOffset = 0;
    std::size_t lumaBytes = 0;
    std::size_t chromaBytes = 0;  // per chroma plane; 0 for mono
    int chromaWidth = 0;
    std::size_t pictureBytes = 0;

    std::size_t position = 0;    // offset of the next FRAME marker
    std::int64_t fileIndex = 0;  // index of that frame within the file
    std::uint64_t sequence = 0;  // keeps counting across loops
    detail::PacingClock clock{Pacing::AsFastAsPossible};

    // Frames are views into the mapping, so slots cost nothing; eight lets a
    // consumer hold a few frames (e.g. a recorder) without stalling.
    FramePool pool{8, {}};

    ~Impl() {
        if (data != nullptr) ::munmap(const_cast<unsigned char*>(data), size);
    }

    // Offset of the picture data of frame `index`, whose marker is at `pos`.
    std::size_t pictureOffset(std::size_t pos, std::int64_t index) const {
        const unsigned char* p = data + pos;
        const std::size_t remaining = size - pos;
        if (remaining > kFrameMarker.size() &&
            std::memcmp(p, kFrameMarker.data(), kFrameMarker.size()) == 0 &&
            (p[5] == '\n' || p[5] == ' ')) {
            if (p[5] == '\n') return pos + kFrameMarker.size() + 1;
            const std::size_t searched = std::min(remaining, kMaxFrameHeader);
            const auto* newline = static_cast<const unsigned char*>(
                std::memchr(p + kFrameMarker.size(), '\n', searched - kFrameMarker.size()));
            if (newline != nullptr) return static_cast<std::size_t>(newline - data) + 1;
            throw Error::atByte(file, pos,
                                "frame " + std::to_string(index) +
                                    (remaining < kMaxFrameHeader
                                         ? ": truncated: frame header has no terminating newline"
                                         : ": frame header longer than " +
                                               std::to_string(kMaxFrameHeader) + " bytes"));
        }
        if (remaining <= kFrameMarker.size() &&
            std::memcmp(p, kFrameMarker.data(), remaining) == 0) {
            throw Error::atByte(file, pos,
                                "frame " + std::to_string(index) +
                                    ": truncated: frame header cut short at end of file");
        }
        throw Error::atByte(file, pos,
                            "frame " + std::to_string(index) + ": expected 'FRAME' marker, found " +
                                quoteBytes(p, remaining));
    }

    // Frames have a fixed size after their FRAME line, so counting them costs
    // one short header parse per frame and touches almost no picture pages.
    std::int64_t countFrames() const {
        std::int64_t count = 0;
        std::size_t pos = firstFrameOffset;
        while (pos < size) {
            const std::size_t picture = pictureOffset(pos, count);
            const std::size_t remaining = size - picture;
            if (remaining < pictureBytes) {
                throw Error::atByte(file, picture,
                                    "frame " + std::to_string(count) + ": truncated: expected " +
                                        std::to_string(pictureBytes) + " bytes of picture data, " +
                                        std::to_string(remaining) + " remain");
            }
            pos = picture + pictureBytes;
            ++count;
        }
        return count;
    }

    std::int64_t timestampNs(std::uint64_t seq) const {
        return static_cast<std::int64_t>(static_cast<Int128>(seq) * 1'000'000'000 *
                                         info.fpsDenominator / info.fpsNumerator);
    }
};

Y4mSource::Y4mSource(const std::filesystem::path& file, Pacing pacing, bool loop)
    : impl_(std::make_unique<Impl>()) {
    Impl& s = *impl_;
    s.file = file;
    s.pacing = pacing;
    s.clock = detail::PacingClock(pacing);
    s.loop = loop;

    auto [fd, fileSize] = detail::openRegularFile(file);
    if (fileSize == 0)
        throw Error::atByte(file, 0, "empty file (expected a YUV4MPEG2 stream header)");
    if (fileSize > SIZE_MAX) throw Error::inFile(file, "too large to map into memory");
    void* mapping =
        ::mmap(nullptr, static_cast<std::size_t>(fileSize), PROT_READ, MAP_PRIVATE, fd.get(), 0);
    if (mapping == MAP_FAILED) throw Error::fromErrno(file.string() + ": cannot mmap", errno);
    s.data = static_cast<const unsigned char*>(mapping);
    s.size = static_cast<std::size_t>(fileSize);
    // Only a hint: playback reads front to back, so aggressive read-ahead pays.
    ::madvise(mapping, s.size, MADV_SEQUENTIAL);

    const StreamHeader header = parseStreamHeader(file, s.data, s.size);
    s.info.width = header.width;
    s.info.height = header.height;
    s.info.format = header.format;
    s.info.fpsNumerator = header.fpsNumerator;
    s.info.fpsDenominator = header.fpsDenominator;
    s.firstFrameOffset = header.firstFrameOffset;
    s.lumaBytes = static_cast<std::size_t>(header.width) * static_cast<std::size_t>(header.height);
    if (header.format == PixelFormat::Yuv420) {
        s.chromaWidth = (header.width + 1) / 2;
        s.chromaBytes = static_cast<std::size_t>(s.chromaWidth) *
                        static_cast<std::size_t>((header.height + 1) / 2);
    }
    s.pictureBytes = s.lumaBytes + 2 * s.chromaBytes;
    s.info.frameCount = s.countFrames();
    s.position = s.firstFrameOffset;
}

Y4mSource::~Y4mSource() = default;

const StreamInfo& Y4mSource::info() const { return impl_->info; }

NextResult Y4mSource::next(FrameRef& out, std::chrono::milliseconds timeout) {
    Impl& s = *impl_;
    const std::size_t slot = detail::takeFreeSlot(s.pool, s.file);
    if (s.fileIndex == s.info.frameCount) {
        if (!s.loop || s.info.frameCount == 0) return NextResult::Ended;
        s.position = s.firstFrameOffset;
        s.fileIndex = 0;
    }
    if (!s.clock.due(s.timestampNs(s.sequence), timeout)) return NextResult::NotYet;
    // Validated by countFrames() at open, so this only throws if the file was
    // rewritten underneath the mapping.
    const std::size_t picture = s.pictureOffset(s.position, s.fileIndex);
    const unsigned char* pixels = s.data + picture;

    Frame& frame = s.pool.frameOf(slot);
    frame.sequence = s.sequence;
    frame.timestampNs = s.timestampNs(s.sequence);
    frame.width = s.info.width;
    frame.height = s.info.height;
    frame.format = s.info.format;
    frame.planes[0] = Plane{pixels, s.info.width};
    if (s.info.format == PixelFormat::Yuv420) {
        frame.planes[1] = Plane{pixels + s.lumaBytes, s.chromaWidth};
        frame.planes[2] = Plane{pixels + s.lumaBytes + s.chromaBytes, s.chromaWidth};
        frame.planeCount = 3;
    } else {
        frame.planes[1] = Plane{};
        frame.planes[2] = Plane{};
        frame.planeCount = 1;
    }

    s.position = picture + s.pictureBytes;
    ++s.fileIndex;
    ++s.sequence;
    out = s.pool.publish(slot);
    return NextResult::Frame;
}

int Y4mSource::waitFd() const { return impl_->clock.fd(); }

std::string Y4mSource::describe() const { return "y4m:" + impl_->file.string(); }

}  // namespace marq::capture
