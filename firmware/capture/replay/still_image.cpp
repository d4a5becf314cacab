#include "marq/capture/still_image.h"

#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <string>

#include "marq/base/error.h"
#include "replay/posix_file.h"
#include "replay/still_file.h"

namespace marq::capture {

std::vector<std::uint8_t> detail::readWholeFile(const std::filesystem::path& file) {
    auto [fd, size] = detail::openRegularFile(file);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t got = ::read(fd.get(), bytes.data() + done, bytes.size() - done);
        if (got < 0) {
            if (errno == EINTR) continue;
            throw Error::fromErrno(file.string() + ": cannot read", errno);
        }
        if (got == 0) break;  // shrank since fstat; the parser reports truncation
        done += static_cast<std::size_t>(got);
    }
    bytes.resize(done);
    return bytes;
}

namespace {

using detail::kMaxStillDimension;
using detail::readWholeFile;

// Whitespace as netpbm defines it for headers.
bool isPnmSpace(std::uint8_t c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

std::string describeByte(std::uint8_t c) {
    if (c >= 0x20 && c < 0x7f) return "'" + std::string(1, static_cast<char>(c)) + "'";
    static constexpr char kHex[] = "0123456789abcdef";
    return std::string("byte 0x") + kHex[c >> 4] + kHex[c & 0xf];
}

class PgmHeaderParser {
public:
    PgmHeaderParser(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes)
        : file_(file), b_(bytes) {}

    std::size_t pos() const { return pos_; }
    /// Where the digits of the last number() began, for messages about its value.
    std::size_t numberAt() const { return numberAt_; }

    void expectMagic() {
        if (b_.size() >= 2 && b_[0] == 'P' && b_[1] == '5') {
            pos_ = 2;
            if (atEnd() || !(isPnmSpace(b_[pos_]) || b_[pos_] == '#')) {
                throw Error::atByte(file_, pos_, "expected whitespace after magic 'P5'");
            }
            return;
        }
        if (b_.empty()) throw Error::atByte(file_, 0, "empty file (expected a binary PGM, 'P5')");
        if (b_.size() >= 2 && b_[0] == 'P' && b_[1] == '2') {
            throw Error::atByte(file_, 0,
                                "plain (ASCII) PGM 'P2' is not supported (expected binary 'P5')");
        }
        throw Error::atByte(file_, 0, "not a binary PGM file (expected magic 'P5')");
    }

    // A header number, preceded by whitespace and comments and followed by
    // whitespace or a comment, as netpbm reads it.
    int number(const char* what, int limit) {
        skipSpaceAndComments();
        if (atEnd()) throw Error::atByte(file_, pos_, std::string("truncated: expected ") + what);
        if (b_[pos_] < '0' || b_[pos_] > '9') {
            throw Error::atByte(file_, pos_,
                                std::string("expected ") + what + " (a decimal number), found " +
                                    describeByte(b_[pos_]));
        }
        numberAt_ = pos_;
        long long value = 0;
        while (!atEnd() && b_[pos_] >= '0' && b_[pos_] <= '9') {
            value = value * 10 + (b_[pos_] - '0');
            if (value > limit) {
                throw Error::atByte(
                    file_, numberAt_,
                    std::string(what) + " is too large (limit " + std::to_string(limit) + ")");
            }
            ++pos_;
        }
        if (atEnd()) {
            throw Error::atByte(file_, pos_,
                                std::string("truncated: expected whitespace after ") + what);
        }
        if (!isPnmSpace(b_[pos_]) && b_[pos_] != '#') {
            throw Error::atByte(file_, pos_,
                                std::string("expected whitespace after ") + what + ", found " +
                                    describeByte(b_[pos_]));
        }
        return static_cast<int>(value);
    }

    // The raster starts after exactly one whitespace character (a comment
    // there counts as that character, as in libnetpbm), so pixel values that
    // look like whitespace are not skipped.
    void endOfHeader() {
        if (b_[pos_] == '#') {
            skipComment();
        } else {
            ++pos_;
        }
    }

private:
    bool atEnd() const { return pos_ >= b_.size(); }

    void skipComment() {
        while (!atEnd() && b_[pos_] != '\n' && b_[pos_] != '\r') ++pos_;
        if (!atEnd()) ++pos_;
    }

    void skipSpaceAndComments() {
        while (!atEnd()) {
            if (isPnmSpace(b_[pos_])) {
                ++pos_;
            } else if (b_[pos_] == '#') {
                skipComment();
            } else {
                break;
            }
        }
    }

    const std::filesystem::path& file_;
    const std::vector<std::uint8_t>& b_;
    std::size_t pos_ = 0;
    std::size_t numberAt_ = 0;
};

std::string lowerCase(std::string text) {
    for (char& c : text)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    return text;
}

}  // namespace

std::optional<StillFormat> StillImage::formatOf(const std::filesystem::path& file) {
    const std::string extension = lowerCase(file.extension().string());
    if (extension == ".pgm") return StillFormat::Pgm;
    if (extension == ".png") return StillFormat::Png;
    if (extension == ".jpg" || extension == ".jpeg") return StillFormat::Jpeg;
    return std::nullopt;
}

StillImage StillImage::load(const std::filesystem::path& file) {
    const std::optional<StillFormat> format = formatOf(file);
    if (!format) {
        throw Error::inFile(file, "not a still image (expected .pgm, .png, .jpg or .jpeg)");
    }
    switch (*format) {
        case StillFormat::Pgm: return loadPgm(file);
        case StillFormat::Png: return loadPng(file);
        case StillFormat::Jpeg: return loadJpeg(file);
    }
    throw Error::inFile(file, "unknown still format");  // unreachable: the switch covers all
}

StillImage::StillImage(int width, int height, std::vector<std::uint8_t> pixels)
    : width_(width), height_(height), pixels_(std::move(pixels)) {
    if (width <= 0 || height <= 0 ||
        pixels_.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
        throw Error("StillImage: " + std::to_string(pixels_.size()) + " pixels for " +
                    std::to_string(width) + "x" + std::to_string(height));
    }
}

StillImage StillImage::loadPgm(const std::filesystem::path& file) {
    std::vector<std::uint8_t> bytes = readWholeFile(file);
    PgmHeaderParser parser(file, bytes);
    parser.expectMagic();
    const int width = parser.number("width", kMaxStillDimension);
    if (width == 0) throw Error::atByte(file, parser.numberAt(), "width must be positive");
    const int height = parser.number("height", kMaxStillDimension);
    if (height == 0) throw Error::atByte(file, parser.numberAt(), "height must be positive");
    const int maxval = parser.number("maxval", 65535);
    const std::size_t maxvalAt = parser.numberAt();
    if (maxval == 0) throw Error::atByte(file, maxvalAt, "maxval must be 1..255");
    if (maxval > 255) {
        throw Error::atByte(file, maxvalAt,
                            "16-bit PGM (maxval " + std::to_string(maxval) +
                                ") is not supported (expected maxval 1..255)");
    }
    parser.endOfHeader();

    const std::size_t rasterAt = parser.pos();
    const std::size_t pixelCount =
        static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    const std::size_t remaining = bytes.size() - rasterAt;
    if (remaining < pixelCount) {
        throw Error::atByte(file, rasterAt,
                            "truncated: expected " + std::to_string(pixelCount) +
                                " bytes of pixels (" + std::to_string(width) + "x" +
                                std::to_string(height) + "), " + std::to_string(remaining) +
                                " remain");
    }

    StillImage image;
    image.width_ = width;
    image.height_ = height;
    image.pixels_.assign(bytes.begin() + static_cast<std::ptrdiff_t>(rasterAt),
                         bytes.begin() + static_cast<std::ptrdiff_t>(rasterAt + pixelCount));
    if (maxval != 255) {
        // Consumers assume 0..255 luminance; scale so white stays white.
        for (std::size_t i = 0; i < pixelCount; ++i) {
            const int v = image.pixels_[i];
            if (v > maxval) {
                throw Error::atByte(file, rasterAt + i,
                                    "pixel value " + std::to_string(v) + " exceeds maxval " +
                                        std::to_string(maxval));
            }
            image.pixels_[i] = static_cast<std::uint8_t>((v * 255 + maxval / 2) / maxval);
        }
    }
    return image;
}

Frame StillImage::frame() const {
    Frame frame;
    frame.width = width_;
    frame.height = height_;
    frame.format = PixelFormat::Grey;
    frame.planes[0] = Plane{pixels_.data(), width_};
    frame.planeCount = 1;
    return frame;
}

}  // namespace marq::capture
