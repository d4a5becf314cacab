// Raw recordings: every pixel format back bit-exactly, in place, with the
// recorded timestamps; what a crash leaves behind still plays.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "marq/base/error.h"
#include "marq/capture/raw_recording.h"

namespace {

using marq::capture::Frame;
using marq::capture::FrameRef;
using marq::capture::PixelFormat;
using marq::capture::RawRecorder;
using marq::capture::RawSource;
using ::testing::HasSubstr;

std::filesystem::path temp(const std::string& name) {
    const auto dir = std::filesystem::path(::testing::TempDir()) / "raw_recording";
    std::filesystem::create_directories(dir);
    return dir / name;
}

/// A frame whose planes have padded strides and contents derived from the
/// frame number, plane and position.
struct PaddedFrame {
    PaddedFrame(int width, int height, PixelFormat format, int number) {
        frame.width = width;
        frame.height = height;
        frame.format = format;
        frame.sequence = static_cast<std::uint64_t>(number);
        frame.timestampNs = 1'000'000'000LL + number * 33'366'700LL;
        const int cw = (width + 1) / 2, ch = (height + 1) / 2;
        std::vector<std::pair<int, int>> shapes;  // row bytes, rows
        if (format == PixelFormat::Grey) shapes = {{width, height}};
        if (format == PixelFormat::Yuyv || format == PixelFormat::Rgb565)
            shapes = {{2 * width, height}};
        if (format == PixelFormat::Rgb24 || format == PixelFormat::Bgr24)
            shapes = {{3 * width, height}};
        if (format == PixelFormat::Nv12) shapes = {{width, height}, {2 * cw, ch}};
        if (format == PixelFormat::Yuv420) shapes = {{width, height}, {cw, ch}, {cw, ch}};
        frame.planeCount = static_cast<int>(shapes.size());
        storage.resize(shapes.size());
        for (std::size_t p = 0; p < shapes.size(); ++p) {
            const int stride = shapes[p].first + 7;
            storage[p].assign(static_cast<std::size_t>(stride) * shapes[p].second, 0xEE);
            for (int y = 0; y < shapes[p].second; ++y) {
                for (int x = 0; x < shapes[p].first; ++x) {
                    storage[p][y * stride + x] =
                        static_cast<std::uint8_t>(number * 31 + p * 7 + x * 3 + y);
                }
            }
            frame.planes[p] = {storage[p].data(), stride,
                               p == 0 ? marq::capture::bytesPerPixel(format) : 1};
            rows.push_back(shapes[p]);
        }
    }
    Frame frame;
    std::vector<std::vector<std::uint8_t>> storage;
    std::vector<std::pair<int, int>> rows;
};

marq::capture::StreamInfo infoFor(int width, int height, PixelFormat format) {
    marq::capture::StreamInfo info;
    info.width = width;
    info.height = height;
    info.format = format;
    info.fpsNumerator = 30000;
    info.fpsDenominator = 1001;
    return info;
}

TEST(RawRecording, EveryFormatComesBackBitExactWithItsTimestamps) {
    for (PixelFormat format : marq::capture::kAllPixelFormats) {
        const auto file = temp(std::string(marq::capture::pixelFormatName(format)) + ".raw");
        std::vector<PaddedFrame> frames;
        {
            RawRecorder recorder(file, infoFor(7, 5, format));
            for (int n = 0; n < 4; ++n) {
                frames.emplace_back(7, 5, format, n);
                recorder.write(frames.back().frame);
            }
            recorder.close();
            EXPECT_EQ(recorder.framesWritten(), 4u);
        }
        EXPECT_EQ(std::filesystem::file_size(file), 4 * marq::capture::rawFrameBytes(7, 5, format));
        RawSource source(file);
        EXPECT_EQ(source.info().frameCount, 4);
        EXPECT_EQ(source.info().format, format);
        EXPECT_EQ(source.info().fpsNumerator, 30000);
        FrameRef got;
        for (int n = 0; n < 4; ++n) {
            ASSERT_TRUE(nextFrame(source, got));
            EXPECT_EQ(got->timestampNs, n * 33'366'700LL) << "relative to the first frame";
            ASSERT_EQ(got->planeCount, frames[n].frame.planeCount);
            for (int p = 0; p < got->planeCount; ++p) {
                const auto [rowBytes, rows] = frames[n].rows[p];
                EXPECT_EQ(got->planes[p].stride, rowBytes);
                for (int y = 0; y < rows; ++y) {
                    ASSERT_EQ(std::memcmp(got->planes[p].data + y * got->planes[p].stride,
                                          frames[n].frame.planes[p].data +
                                              y * frames[n].frame.planes[p].stride,
                                          rowBytes),
                              0)
                        << marq::capture::pixelFormatName(format) << " frame " << n << " plane "
                        << p;
                }
            }
            EXPECT_EQ(got->planes[0].pixelStep, marq::capture::bytesPerPixel(format))
                << marq::capture::pixelFormatName(format);
        }
        EXPECT_FALSE(nextFrame(source, got));
    }
}

TEST(RawRecording, FramesAreReadInPlace) {
    const auto file = temp("inplace.raw");
    {
        RawRecorder recorder(file, infoFor(16, 8, PixelFormat::Grey));
        for (int n = 0; n < 3; ++n) recorder.write(PaddedFrame(16, 8, PixelFormat::Grey, n).frame);
    }
    RawSource source(file, marq::capture::Pacing::AsFastAsPossible, true);
    FrameRef frame;
    std::vector<const std::uint8_t*> first;
    for (int n = 0; n < 3; ++n) {
        ASSERT_TRUE(nextFrame(source, frame));
        first.push_back(frame->luma().data);
    }
    EXPECT_EQ(first[1] - first[0], 16 * 8);
    for (int n = 0; n < 3; ++n) {
        ASSERT_TRUE(nextFrame(source, frame));
        EXPECT_EQ(frame->luma().data, first[n]) << "the loop serves the same mapped bytes";
        EXPECT_EQ(frame->sequence, static_cast<std::uint64_t>(3 + n));
        EXPECT_GT(frame->timestampNs, 2 * 33'366'700LL);
    }
}

TEST(RawRecording, ACrashLeavesAPlayableRecording) {
    const auto file = temp("crash.raw");
    {
        RawRecorder recorder(file, infoFor(8, 4, PixelFormat::Grey));
        for (int n = 0; n < 3; ++n) recorder.write(PaddedFrame(8, 4, PixelFormat::Grey, n).frame);
    }
    // A power cut during frame 3: half its pixels, half its index line.
    {
        std::ofstream data(file, std::ios::app | std::ios::binary);
        data << std::string(10, 'x');
        std::ofstream index(file.string() + ".idx", std::ios::app);
        index << "3 1100";
    }
    RawSource source(file);
    EXPECT_EQ(source.info().frameCount, 3);
}

TEST(RawRecording, BrokenFilesAreClearErrors) {
    const auto file = temp("broken.raw");
    {
        RawRecorder recorder(file, infoFor(8, 4, PixelFormat::Grey));
        for (int n = 0; n < 3; ++n) recorder.write(PaddedFrame(8, 4, PixelFormat::Grey, n).frame);
    }
    std::filesystem::resize_file(file, 40);
    EXPECT_THAT(
        [&] { RawSource source(file); },
        ::testing::ThrowsMessage<marq::Error>(HasSubstr("truncated: the index lists 3 frames")));
    std::ofstream(file.string() + ".idx") << "marq-raw 1 8 4 rgb 30 1 32\n";
    EXPECT_THAT(
        [&] { RawSource source(file); },
        ::testing::ThrowsMessage<marq::Error>(HasSubstr(".idx:1: unknown pixel format 'rgb'")));
    std::ofstream(file.string() + ".idx") << "marq-raw 1 8 4 grey 30 1 32\n0 0\nzero\n1 5\n";
    EXPECT_THAT([&] { RawSource source(file); }, ::testing::ThrowsMessage<marq::Error>(HasSubstr(
                                                     ".idx:3: expected 'SEQUENCE TIMESTAMP_NS'")));
    EXPECT_THAT([&] { RawSource source(temp("missing.raw")); },
                ::testing::ThrowsMessage<marq::Error>(HasSubstr("cannot open the index")));
    RawRecorder recorder(temp("mismatch.raw"), infoFor(8, 4, PixelFormat::Grey));
    EXPECT_THAT([&] { recorder.write(PaddedFrame(8, 4, PixelFormat::Yuyv, 0).frame); },
                ::testing::ThrowsMessage<marq::Error>(HasSubstr("the recording is 8x4 grey")));
}

}  // namespace

TEST(RawRecording, PacedReplaySaysNotYetUntilTheRecordedTimeThenEnded) {
    const auto file = temp("paced.raw");
    {
        // Timestamps 33.4 ms apart (infoFor's 30000/1001 fps).
        RawRecorder recorder(file, infoFor(8, 4, PixelFormat::Grey));
        for (int n = 0; n < 2; ++n) recorder.write(PaddedFrame(8, 4, PixelFormat::Grey, n).frame);
    }
    RawSource source(file, marq::capture::Pacing::RealTime);
    ASSERT_GE(source.waitFd(), 0);
    FrameRef frame;
    ASSERT_EQ(source.next(frame, std::chrono::milliseconds(0)), marq::capture::NextResult::Frame);
    EXPECT_EQ(source.next(frame, std::chrono::milliseconds(0)), marq::capture::NextResult::NotYet);
    EXPECT_EQ(frame->sequence, 0U);
    ASSERT_EQ(source.next(frame, std::chrono::milliseconds(1000)),
              marq::capture::NextResult::Frame);
    EXPECT_EQ(frame->sequence, 1U);
    EXPECT_EQ(source.next(frame, std::chrono::milliseconds(0)), marq::capture::NextResult::Ended);
}
