#include "marq/capture/y4m_writer.h"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <exception>
#include <string>
#include <utility>

#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::capture {
namespace {

constexpr int kMaxDimension = 16384;  // as Y4mSource accepts

std::filesystem::path partialPath(const std::filesystem::path& file) {
    std::filesystem::path partial = file;
    partial += ".partial";
    return partial;
}

// Writes every byte of `iov`, resuming after signals and short writes (a pipe
// or a nearly full disk may take only part). Returns 0 or an errno value.
int writeAll(int fd, iovec* iov, int count) {
    for (;;) {
        while (count > 0 && iov->iov_len == 0) {
            ++iov;
            --count;
        }
        if (count == 0) return 0;
        const ssize_t written = ::writev(fd, iov, count);
        if (written < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        if (written == 0) return EIO;  // no progress on a non-empty write: give up
        auto left = static_cast<std::size_t>(written);
        while (left > 0 && left >= iov->iov_len) {
            left -= iov->iov_len;
            ++iov;
            --count;
        }
        if (left > 0) {
            iov->iov_base = static_cast<char*>(iov->iov_base) + left;
            iov->iov_len -= left;
        }
    }
}

// Collects rows into a fixed on-stack iovec array so a frame costs a few
// writev calls and no heap allocation, whatever the strides.
class IovBatch {
public:
    explicit IovBatch(int fd) : fd_(fd) {}
    void add(const void* data, std::size_t size) {
        if (count_ == static_cast<int>(iov_.size())) flush();
        // writev never writes through iov_base; the cast only satisfies its type.
        iov_[static_cast<std::size_t>(count_++)] = iovec{const_cast<void*>(data), size};
    }
    void flush() {
        if (error_ == 0) error_ = writeAll(fd_, iov_.data(), count_);
        count_ = 0;
    }
    int error() const { return error_; }

private:
    int fd_;
    std::array<iovec, 64> iov_{};
    int count_ = 0;
    int error_ = 0;
};

}  // namespace

Y4mWriter::Y4mWriter(const std::filesystem::path& file, int width, int height, PixelFormat format,
                     int fpsNumerator, int fpsDenominator)
    : path_(file), width_(width), height_(height), format_(format) {
    if (width <= 0 || height <= 0 || width > kMaxDimension || height > kMaxDimension) {
        throw Error::inFile(file, "invalid frame size " + std::to_string(width) + "x" +
                                      std::to_string(height) + " (expected 1.." +
                                      std::to_string(kMaxDimension) + " each)");
    }
    if (fpsNumerator <= 0 || fpsDenominator <= 0) {
        throw Error::inFile(file, "invalid frame rate " + std::to_string(fpsNumerator) + ":" +
                                      std::to_string(fpsDenominator) + " (expected both positive)");
    }
    if (format != PixelFormat::Grey && format != PixelFormat::Yuv420) {
        throw Error::inFile(file, std::string(pixelFormatName(format)) +
                                      " does not fit in Y4M (it holds grey and yuv420; "
                                      "record to a .raw recording instead)");
    }

    // Written under a temporary name and renamed by close(), so a crash leaves
    // at most FILE.partial, never a half video under the final name.
    const std::filesystem::path partial = partialPath(file);
    fd_ = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error::fromErrno(partial.string() + ": cannot create", errno);

    std::string header = "YUV4MPEG2 W" + std::to_string(width) + " H" + std::to_string(height) +
                         " F" + std::to_string(fpsNumerator) + ":" +
                         std::to_string(fpsDenominator) + " Ip A1:1 " +
                         (format == PixelFormat::Grey ? "Cmono" : "C420jpeg") + "\n";
    iovec iov{header.data(), header.size()};
    if (const int err = writeAll(fd_, &iov, 1); err != 0) {
        ::close(std::exchange(fd_, -1));
        ::unlink(partial.c_str());
        throw Error::fromErrno(partial.string() + ": cannot write header", err);
    }
}

Y4mWriter::~Y4mWriter() {
    if (fd_ < 0) return;
    try {
        close();
    } catch (const std::exception& e) {
        MARQ_LOG(Warning) << e.what();
    }
}

void Y4mWriter::write(const Frame& frame) {
    if (fd_ < 0) throw Error::inFile(path_, "write after close");
    if (frame.width != width_ || frame.height != height_) {
        throw Error::inFile(path_, "frame " + std::to_string(frames_) + " is " +
                                       std::to_string(frame.width) + "x" +
                                       std::to_string(frame.height) + ", the stream is " +
                                       std::to_string(width_) + "x" + std::to_string(height_));
    }
    if (frame.format != format_) {
        throw Error::inFile(path_, "frame " + std::to_string(frames_) + " is " +
                                       std::string(pixelFormatName(frame.format)) +
                                       ", the stream is " + std::string(pixelFormatName(format_)));
    }
    const int planeCount = format_ == PixelFormat::Grey ? 1 : 3;
    if (frame.planeCount < planeCount) {
        throw Error::inFile(path_, "frame " + std::to_string(frames_) + " has " +
                                       std::to_string(frame.planeCount) + " planes, " +
                                       std::string(pixelFormatName(format_)) + " needs " +
                                       std::to_string(planeCount));
    }
    const int chromaWidth = (width_ + 1) / 2;
    const int chromaHeight = (height_ + 1) / 2;
    for (int i = 0; i < planeCount; ++i) {
        const Plane& plane = frame.planes[static_cast<std::size_t>(i)];
        const int planeWidth = i == 0 ? width_ : chromaWidth;
        if (plane.data == nullptr || plane.stride < planeWidth) {
            throw Error::inFile(
                path_, "frame " + std::to_string(frames_) + ": plane " + std::to_string(i) +
                           " has no data or a stride (" + std::to_string(plane.stride) +
                           ") smaller than its width (" + std::to_string(planeWidth) + ")");
        }
    }

    // Where this frame starts, so a failed write can be cut back off and the
    // file stays a valid stream of whole frames.
    const off_t start = ::lseek(fd_, 0, SEEK_CUR);
    IovBatch batch(fd_);
    batch.add("FRAME\n", 6);
    for (int i = 0; i < planeCount; ++i) {
        const Plane& plane = frame.planes[static_cast<std::size_t>(i)];
        const auto planeWidth = static_cast<std::size_t>(i == 0 ? width_ : chromaWidth);
        const int planeHeight = i == 0 ? height_ : chromaHeight;
        if (static_cast<std::size_t>(plane.stride) == planeWidth) {
            batch.add(plane.data, planeWidth * static_cast<std::size_t>(planeHeight));
        } else {
            for (int row = 0; row < planeHeight; ++row) {
                batch.add(plane.data + static_cast<std::ptrdiff_t>(row) * plane.stride, planeWidth);
            }
        }
    }
    batch.flush();
    if (batch.error() != 0) {
        if (start >= 0 && ::ftruncate(fd_, start) == 0) ::lseek(fd_, start, SEEK_SET);
        throw Error::fromErrno(
            partialPath(path_).string() + ": cannot write frame " + std::to_string(frames_),
            batch.error());
    }
    ++frames_;
}

void Y4mWriter::close() {
    if (fd_ < 0) return;
    const int fd = std::exchange(fd_, -1);
    const std::filesystem::path partial = partialPath(path_);
    // On failure the data stays in FILE.partial for inspection; the final
    // name only ever appears for a complete, synced file.
    if (::fsync(fd) != 0) {
        const int err = errno;
        ::close(fd);
        throw Error::fromErrno(partial.string() + ": fsync failed (left as is)", err);
    }
    // Linux releases the descriptor even when close() reports EINTR.
    if (::close(fd) != 0 && errno != EINTR) {
        throw Error::fromErrno(partial.string() + ": close failed (left as is)", errno);
    }
    if (::rename(partial.c_str(), path_.c_str()) != 0) {
        throw Error::fromErrno("cannot rename " + partial.string() + " to " + path_.string(),
                               errno);
    }
    // The rename itself is durable only once the directory is synced.
    const std::filesystem::path dir = path_.has_parent_path() ? path_.parent_path() : ".";
    const int dirFd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirFd < 0 || ::fsync(dirFd) != 0) {
        MARQ_LOG(Warning) << dir.string() << ": cannot sync directory after writing "
                          << path_.string() << ": " << std::strerror(errno);
    }
    if (dirFd >= 0) ::close(dirFd);
}

}  // namespace marq::capture
