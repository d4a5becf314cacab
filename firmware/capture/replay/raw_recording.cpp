#include "marq/capture/raw_recording.h"

#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "replay/pacing.h"
#include "replay/posix_file.h"

namespace marq::capture {
namespace {

struct PlaneShape {
    int rowBytes;
    int rows;
};

/// The planes of a frame as stored: tight rows, in order.
int planeShapes(int width, int height, PixelFormat format, PlaneShape* shapes) {
    const int chromaWidth = (width + 1) / 2;
    const int chromaHeight = (height + 1) / 2;
    switch (format) {
        case PixelFormat::Grey: shapes[0] = {width, height}; return 1;
        case PixelFormat::Yuyv:
        case PixelFormat::Rgb24:
        case PixelFormat::Bgr24:
        case PixelFormat::Rgb565: shapes[0] = {bytesPerPixel(format) * width, height}; return 1;
        case PixelFormat::Nv12:
            shapes[0] = {width, height};
            shapes[1] = {2 * chromaWidth, chromaHeight};
            return 2;
        case PixelFormat::Yuv420:
            shapes[0] = {width, height};
            shapes[1] = {chromaWidth, chromaHeight};
            shapes[2] = {chromaWidth, chromaHeight};
            return 3;
    }
    return 0;
}

std::filesystem::path indexPath(const std::filesystem::path& file) {
    return file.string() + ".idx";
}

}  // namespace

std::size_t rawFrameBytes(int width, int height, PixelFormat format) {
    PlaneShape shapes[3];
    const int planes = planeShapes(width, height, format, shapes);
    std::size_t bytes = 0;
    for (int p = 0; p < planes; ++p)
        bytes += static_cast<std::size_t>(shapes[p].rowBytes) * shapes[p].rows;
    return bytes;
}

struct RawRecorder::Files {
    std::filesystem::path data, index;
    std::FILE* dataFile = nullptr;
    std::FILE* indexFile = nullptr;
};

RawRecorder::RawRecorder(const std::filesystem::path& file, const StreamInfo& info)
    : files_(std::make_unique<Files>()), info_(info) {
    if (info.width <= 0 || info.height <= 0)
        throw Error::inFile(file, "raw recording needs a frame size");
    files_->data = file;
    files_->index = indexPath(file);
    files_->dataFile = std::fopen(file.c_str(), "wb");
    if (files_->dataFile == nullptr)
        throw Error::fromErrno("cannot create " + file.string(), errno);
    files_->indexFile = std::fopen(files_->index.c_str(), "w");
    if (files_->indexFile == nullptr) {
        std::fclose(files_->dataFile);
        throw Error::fromErrno("cannot create " + files_->index.string(), errno);
    }
    std::fprintf(files_->indexFile, "marq-raw 1 %d %d %s %d %d %zu\n", info.width, info.height,
                 std::string(pixelFormatName(info.format)).c_str(), info.fpsNumerator,
                 info.fpsDenominator, rawFrameBytes(info.width, info.height, info.format));
    std::fflush(files_->indexFile);
}

RawRecorder::~RawRecorder() {
    try {
        close();
    } catch (const Error& e) {
        MARQ_LOG(Warning) << e.what();
    }
}

void RawRecorder::write(const Frame& frame) {
    if (files_->dataFile == nullptr) throw Error::inFile(files_->data, "write after close");
    if (frame.width != info_.width || frame.height != info_.height ||
        frame.format != info_.format) {
        throw Error::inFile(
            files_->data,
            "frame " + std::to_string(frame.sequence) + " is " + std::to_string(frame.width) + "x" +
                std::to_string(frame.height) + " " + std::string(pixelFormatName(frame.format)) +
                ", the recording is " + std::to_string(info_.width) + "x" +
                std::to_string(info_.height) + " " + std::string(pixelFormatName(info_.format)));
    }
    PlaneShape shapes[3];
    const int planes = planeShapes(frame.width, frame.height, frame.format, shapes);
    for (int p = 0; p < planes; ++p) {
        const Plane& plane = frame.planes[p];
        for (int row = 0; row < shapes[p].rows; ++row) {
            const std::size_t n = static_cast<std::size_t>(shapes[p].rowBytes);
            if (std::fwrite(plane.data + static_cast<std::ptrdiff_t>(row) * plane.stride, 1, n,
                            files_->dataFile) != n) {
                throw Error::fromErrno("cannot write " + files_->data.string(), errno);
            }
        }
    }
    // Pixels first: the index line is the commit record of the frame.
    std::fflush(files_->dataFile);
    std::fprintf(files_->indexFile, "%llu %lld\n", static_cast<unsigned long long>(frame.sequence),
                 static_cast<long long>(frame.timestampNs));
    std::fflush(files_->indexFile);
    ++frames_;
}

void RawRecorder::close() {
    if (files_->dataFile == nullptr) return;
    bool ok = std::fflush(files_->dataFile) == 0 && ::fsync(fileno(files_->dataFile)) == 0;
    ok = (std::fclose(files_->dataFile) == 0) && ok;
    files_->dataFile = nullptr;
    ok = std::fflush(files_->indexFile) == 0 && ::fsync(fileno(files_->indexFile)) == 0 && ok;
    ok = (std::fclose(files_->indexFile) == 0) && ok;
    files_->indexFile = nullptr;
    if (!ok) throw Error::fromErrno("cannot finish " + files_->data.string(), errno);
}

struct RawSource::Impl {
    std::filesystem::path file;
    Pacing pacing = Pacing::AsFastAsPossible;
    bool loop = false;
    StreamInfo info;
    std::size_t frameBytes = 0;
    std::vector<std::int64_t> timestamps;
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    std::size_t nextIndex = 0;
    std::uint64_t sequence = 0;
    detail::PacingClock clock{Pacing::AsFastAsPossible};
    std::int64_t loopOffsetNs = 0;
    FramePool pool{8, {}};

    ~Impl() {
        if (data != nullptr) ::munmap(const_cast<std::uint8_t*>(data), size);
    }
};

RawSource::RawSource(const std::filesystem::path& file, Pacing pacing, bool loop)
    : impl_(std::make_unique<Impl>()) {
    Impl& s = *impl_;
    s.file = file;
    s.pacing = pacing;
    s.clock = detail::PacingClock(pacing);
    s.loop = loop;
    const std::filesystem::path index = indexPath(file);
    std::ifstream in(index);
    if (!in) throw Error::inFile(index, "cannot open the index of the raw recording");
    std::string line;
    std::getline(in, line);
    {
        std::istringstream header(line);
        std::string magic, format;
        int version = 0;
        header >> magic >> version >> s.info.width >> s.info.height >> format >>
            s.info.fpsNumerator >> s.info.fpsDenominator >> s.frameBytes;
        if (magic != "marq-raw" || !header)
            throw Error::atLine(
                index, 1, "expected 'marq-raw 1 WIDTH HEIGHT FORMAT FPS_NUM FPS_DEN FRAME_BYTES'");
        if (version != 1)
            throw Error::atLine(index, 1, "unsupported version " + std::to_string(version));
        try {
            s.info.format = parsePixelFormat(format);
        } catch (const Error& e) {
            throw Error::atLine(index, 1, e.what());
        }
        if (s.info.width <= 0 || s.info.height <= 0 ||
            s.frameBytes != rawFrameBytes(s.info.width, s.info.height, s.info.format)) {
            throw Error::atLine(index, 1, "frame size does not match width, height and format");
        }
    }
    int number = 1;
    while (std::getline(in, line)) {
        ++number;
        if (in.eof()) break;  // no newline: a line cut by a crash, not a frame
        std::istringstream fields(line);
        unsigned long long sequence = 0;
        long long timestamp = 0;
        if (!(fields >> sequence >> timestamp)) {
            throw Error::atLine(index, number, "expected 'SEQUENCE TIMESTAMP_NS'");
        }
        s.timestamps.push_back(timestamp);
    }

    auto [fd, size] = detail::openRegularFile(file);
    const std::uint64_t needed = static_cast<std::uint64_t>(s.frameBytes) * s.timestamps.size();
    if (size < needed) {
        throw Error::atByte(file, size,
                            "truncated: the index lists " + std::to_string(s.timestamps.size()) +
                                " frames (" + std::to_string(needed) + " bytes)");
    }
    s.size = static_cast<std::size_t>(size);
    if (s.size > 0) {
        void* map = ::mmap(nullptr, s.size, PROT_READ, MAP_PRIVATE, fd.get(), 0);
        if (map == MAP_FAILED) throw Error::fromErrno("cannot map " + file.string(), errno);
        s.data = static_cast<const std::uint8_t*>(map);
    }
    s.info.frameCount = static_cast<std::int64_t>(s.timestamps.size());
}

RawSource::~RawSource() = default;

const StreamInfo& RawSource::info() const { return impl_->info; }

std::string RawSource::describe() const { return "raw:" + impl_->file.string(); }

NextResult RawSource::next(FrameRef& out, std::chrono::milliseconds timeout) {
    Impl& s = *impl_;
    if (s.nextIndex == s.timestamps.size()) {
        if (!s.loop || s.timestamps.empty()) return NextResult::Ended;
        s.loopOffsetNs += s.timestamps.back() + 1'000'000'000LL * s.info.fpsDenominator /
                                                    std::max(1, s.info.fpsNumerator);
        s.nextIndex = 0;
    }
    const std::size_t slot = detail::takeFreeSlot(s.pool, s.file);
    const std::int64_t timestampNs =
        s.loopOffsetNs + s.timestamps[s.nextIndex] - s.timestamps.front();
    if (!s.clock.due(timestampNs, timeout)) return NextResult::NotYet;
    Frame& frame = s.pool.frameOf(slot);
    const std::uint8_t* pixels = s.data + s.nextIndex * s.frameBytes;
    frame.sequence = s.sequence++;
    frame.timestampNs = timestampNs;
    frame.width = s.info.width;
    frame.height = s.info.height;
    frame.format = s.info.format;
    PlaneShape shapes[3];
    frame.planeCount = planeShapes(s.info.width, s.info.height, s.info.format, shapes);
    frame.planes = {};
    for (int p = 0; p < frame.planeCount; ++p) {
        frame.planes[p] =
            Plane{pixels, shapes[p].rowBytes, p == 0 ? bytesPerPixel(frame.format) : 1};
        pixels += static_cast<std::size_t>(shapes[p].rowBytes) * shapes[p].rows;
    }
    ++s.nextIndex;
    out = s.pool.publish(slot);
    return NextResult::Frame;
}

int RawSource::waitFd() const { return impl_->clock.fd(); }

}  // namespace marq::capture
