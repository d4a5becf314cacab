#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "capture_test_util.h"
#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/capture/y4m_source.h"
#include "marq/capture/y4m_writer.h"
#include "support/alloc_counter.h"

namespace marq::capture {
namespace {

using test::readFile;
using test::ScratchDir;
using test::writeFile;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

std::uint8_t pattern(int plane, int frame, int x, int y) {
    return static_cast<std::uint8_t>(plane * 70 + frame * 13 + x * 7 + y * 3);
}

// A frame that owns its planes, each row padded to `stride` bytes.
struct TestFrame {
    std::array<std::vector<std::uint8_t>, 3> storage;
    Frame frame;

    TestFrame(int width, int height, PixelFormat format, int index, int padding = 0) {
        frame.width = width;
        frame.height = height;
        frame.format = format;
        frame.planeCount = format == PixelFormat::Grey ? 1 : 3;
        for (int p = 0; p < frame.planeCount; ++p) {
            const int w = p == 0 ? width : (width + 1) / 2;
            const int h = p == 0 ? height : (height + 1) / 2;
            const int stride = w + padding;
            auto& bytes = storage[static_cast<std::size_t>(p)];
            const auto rowBytes = static_cast<std::size_t>(stride);
            bytes.assign(rowBytes * static_cast<std::size_t>(h), 0xEE);  // padding marker
            for (int y = 0; y < h; ++y) {
                std::uint8_t* row = bytes.data() + rowBytes * static_cast<std::size_t>(y);
                for (int x = 0; x < w; ++x) row[x] = pattern(p, index, x, y);
            }
            frame.planes[static_cast<std::size_t>(p)] = Plane{bytes.data(), stride};
        }
    }
};

void expectPattern(const Frame& frame, int index) {
    for (int p = 0; p < frame.planeCount; ++p) {
        const int w = p == 0 ? frame.width : (frame.width + 1) / 2;
        const int h = p == 0 ? frame.height : (frame.height + 1) / 2;
        const Plane& plane = frame.planes[static_cast<std::size_t>(p)];
        ASSERT_NE(plane.data, nullptr);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                ASSERT_EQ(plane.data[y * plane.stride + x], pattern(p, index, x, y))
                    << "plane " << p << " x " << x << " y " << y << " frame " << index;
            }
        }
    }
}

std::filesystem::path writeVideo(const std::filesystem::path& file, int width, int height,
                                 PixelFormat format, int frames, int fpsNum = 25, int fpsDen = 1,
                                 int padding = 0) {
    Y4mWriter writer(file, width, height, format, fpsNum, fpsDen);
    for (int i = 0; i < frames; ++i)
        writer.write(TestFrame(width, height, format, i, padding).frame);
    EXPECT_EQ(writer.framesWritten(), static_cast<std::uint64_t>(frames));
    writer.close();
    return file;
}

// Hand-made Y4M for the malformed-input tests.
std::string frameBlock(std::size_t pictureBytes, char fill = 'x') {
    return "FRAME\n" + std::string(pictureBytes, fill);
}

template <typename F>
void expectError(F&& f, const std::vector<std::string>& fragments) {
    try {
        f();
        ADD_FAILURE() << "expected marq::Error";
    } catch (const Error& e) {
        for (const auto& fragment : fragments) EXPECT_THAT(e.what(), HasSubstr(fragment));
    }
}

// ---------------------------------------------------------------- round trips

TEST(Y4m, RoundTripMono) {
    ScratchDir dir;
    const auto file = writeVideo(dir / "mono.y4m", 6, 4, PixelFormat::Grey, 3);
    EXPECT_THAT(readFile(file), StartsWith("YUV4MPEG2 W6 H4 F25:1 Ip A1:1 Cmono\nFRAME\n"));

    Y4mSource source(file);
    EXPECT_EQ(source.describe(), "y4m:" + file.string());
    const StreamInfo& info = source.info();
    EXPECT_EQ(info.width, 6);
    EXPECT_EQ(info.height, 4);
    EXPECT_EQ(info.format, PixelFormat::Grey);
    EXPECT_EQ(info.fpsNumerator, 25);
    EXPECT_EQ(info.fpsDenominator, 1);
    EXPECT_EQ(info.frameCount, 3);

    FrameRef frame;
    for (int i = 0; i < 3; ++i) {
        ASSERT_TRUE(nextFrame(source, frame));
        EXPECT_EQ(frame->sequence, static_cast<std::uint64_t>(i));
        EXPECT_EQ(frame->width, 6);
        EXPECT_EQ(frame->height, 4);
        EXPECT_EQ(frame->format, PixelFormat::Grey);
        EXPECT_EQ(frame->planeCount, 1);
        EXPECT_EQ(frame->luma().stride, 6);
        EXPECT_EQ(frame->planes[1].data, nullptr);
        expectPattern(*frame, i);
    }
    EXPECT_FALSE(nextFrame(source, frame));
    EXPECT_FALSE(nextFrame(source, frame));
}

TEST(Y4m, RoundTrip420OddSizeRoundsChromaUp) {
    ScratchDir dir;
    // 7x5 luma -> 4x3 chroma.
    const auto file = writeVideo(dir / "odd.y4m", 7, 5, PixelFormat::Yuv420, 2, 30000, 1001);
    const std::string header = "YUV4MPEG2 W7 H5 F30000:1001 Ip A1:1 C420jpeg\n";
    const std::string bytes = readFile(file);
    EXPECT_THAT(bytes, StartsWith(header + "FRAME\n"));
    EXPECT_EQ(bytes.size(), header.size() + 2 * (6 + 35 + 2 * 12));

    Y4mSource source(file);
    EXPECT_EQ(source.info().format, PixelFormat::Yuv420);
    EXPECT_EQ(source.info().frameCount, 2);
    FrameRef frame;
    for (int i = 0; i < 2; ++i) {
        ASSERT_TRUE(nextFrame(source, frame));
        EXPECT_EQ(frame->planeCount, 3);
        EXPECT_EQ(frame->planes[0].stride, 7);
        EXPECT_EQ(frame->planes[1].stride, 4);
        EXPECT_EQ(frame->planes[2].stride, 4);
        // The planes are consecutive in the file: Y, then Cb, then Cr.
        EXPECT_EQ(frame->planes[1].data, frame->planes[0].data + 35);
        EXPECT_EQ(frame->planes[2].data, frame->planes[1].data + 12);
        expectPattern(*frame, i);
    }
    EXPECT_FALSE(nextFrame(source, frame));
}

TEST(Y4m, WriterHonoursStride) {
    ScratchDir dir;
    const auto file = writeVideo(dir / "padded.y4m", 5, 3, PixelFormat::Yuv420, 2, 25, 1, 11);
    EXPECT_EQ(readFile(file).find('\xEE'), std::string::npos) << "row padding was written";
    Y4mSource source(file);
    FrameRef frame;
    for (int i = 0; i < 2; ++i) {
        ASSERT_TRUE(nextFrame(source, frame));
        expectPattern(*frame, i);
    }
}

TEST(Y4m, WriterUsesPartialNameUntilClosed) {
    ScratchDir dir;
    const auto file = dir / "out.y4m";
    auto partial = file;
    partial += ".partial";
    {
        Y4mWriter writer(file, 4, 2, PixelFormat::Grey, 10, 1);
        writer.write(TestFrame(4, 2, PixelFormat::Grey, 0).frame);
        EXPECT_FALSE(std::filesystem::exists(file));
        EXPECT_TRUE(std::filesystem::exists(partial));
        writer.close();
        EXPECT_TRUE(std::filesystem::exists(file));
        EXPECT_FALSE(std::filesystem::exists(partial));
        writer.close();  // idempotent
        EXPECT_THAT([&] { writer.write(TestFrame(4, 2, PixelFormat::Grey, 0).frame); },
                    ThrowsMessage<Error>(HasSubstr("after close")));
    }
    EXPECT_EQ(Y4mSource(file).info().frameCount, 1);
}

TEST(Y4m, WriterDestructorCloses) {
    ScratchDir dir;
    const auto file = dir / "dtor.y4m";
    {
        Y4mWriter writer(file, 4, 2, PixelFormat::Grey, 10, 1);
        writer.write(TestFrame(4, 2, PixelFormat::Grey, 0).frame);
        writer.write(TestFrame(4, 2, PixelFormat::Grey, 1).frame);
    }
    Y4mSource source(file);
    EXPECT_EQ(source.info().frameCount, 2);
}

TEST(Y4m, WriterRejectsMismatchedFrames) {
    ScratchDir dir;
    Y4mWriter writer(dir / "w.y4m", 4, 2, PixelFormat::Grey, 10, 1);
    EXPECT_THAT([&] { writer.write(TestFrame(5, 2, PixelFormat::Grey, 0).frame); },
                ThrowsMessage<Error>(HasSubstr("frame 0 is 5x2, the stream is 4x2")));
    EXPECT_THAT([&] { writer.write(TestFrame(4, 2, PixelFormat::Yuv420, 0).frame); },
                ThrowsMessage<Error>(HasSubstr("frame 0 is yuv420, the stream is grey")));
    TestFrame narrow(4, 2, PixelFormat::Grey, 0);
    narrow.frame.planes[0].stride = 3;
    EXPECT_THAT([&] { writer.write(narrow.frame); },
                ThrowsMessage<Error>(HasSubstr("stride (3) smaller than its width (4)")));
    EXPECT_EQ(writer.framesWritten(), 0u);
}

TEST(Y4m, WriterRejectsBadParametersAndUncreatableFile) {
    ScratchDir dir;
    EXPECT_THAT([&] { Y4mWriter(dir / "a.y4m", 0, 2, PixelFormat::Grey, 10, 1); },
                ThrowsMessage<Error>(HasSubstr("invalid frame size 0x2")));
    EXPECT_THAT([&] { Y4mWriter(dir / "a.y4m", 4, 2, PixelFormat::Grey, 10, 0); },
                ThrowsMessage<Error>(HasSubstr("invalid frame rate 10:0")));
    EXPECT_THAT([&] { Y4mWriter(dir / "no" / "such" / "dir.y4m", 4, 2, PixelFormat::Grey, 10, 1); },
                ThrowsMessage<Error>(HasSubstr("cannot create")));
    // Y4M has no packed formats: the error says where such a camera records to.
    for (PixelFormat packed : {PixelFormat::Yuyv, PixelFormat::Rgb24, PixelFormat::Rgb565}) {
        EXPECT_THAT([&] { Y4mWriter(dir / "rgb.y4m", 4, 2, packed, 10, 1); },
                    ThrowsMessage<Error>(AllOf(
                        HasSubstr(std::string(pixelFormatName(packed)) + " does not fit in Y4M"),
                        HasSubstr("record to a .raw recording"))));
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "rgb.y4m.partial"));
}

// ------------------------------------------------------------ zero copy, time

TEST(Y4m, FramesPointIntoTheMapping) {
    ScratchDir dir;
    const auto file = writeVideo(dir / "loop.y4m", 8, 4, PixelFormat::Yuv420, 3);
    Y4mSource source(file, Pacing::AsFastAsPossible, /*loop=*/true);
    const std::size_t frameBytes = 6 + 32 + 2 * 8;  // "FRAME\n" + Y + Cb + Cr
    std::vector<const std::uint8_t*> luma;
    FrameRef frame;
    for (int i = 0; i < 7; ++i) {
        ASSERT_TRUE(nextFrame(source, frame));
        luma.push_back(frame->luma().data);
    }
    // Consecutive frames sit exactly one frame record apart: the file image.
    EXPECT_EQ(luma[1], luma[0] + frameBytes);
    EXPECT_EQ(luma[2], luma[1] + frameBytes);
    // The same file frame is delivered from the same address every loop.
    EXPECT_EQ(luma[3], luma[0]);
    EXPECT_EQ(luma[4], luma[1]);
    EXPECT_EQ(luma[6], luma[0]);
    // And that memory is the file's content.
    const std::string bytes = readFile(file);
    EXPECT_EQ(std::memcmp(luma[0], bytes.data() + bytes.find("FRAME\n") + 6, frameBytes - 6), 0);
}

TEST(Y4m, TimestampsAreExactForNtscRate) {
    ScratchDir dir;
    const auto file = writeVideo(dir / "ntsc.y4m", 2, 2, PixelFormat::Grey, 1, 30000, 1001);
    Y4mSource source(file, Pacing::AsFastAsPossible, /*loop=*/true);
    FrameRef frame;
    for (std::int64_t n = 0; n <= 30000; ++n) {
        ASSERT_TRUE(nextFrame(source, frame));
        ASSERT_EQ(frame->sequence, static_cast<std::uint64_t>(n));
        ASSERT_EQ(frame->timestampNs, n * 1'000'000'000 * 1001 / 30000) << "frame " << n;
    }
    // 30000 frames at 30000/1001 fps are exactly 1001 s: no accumulated drift.
    EXPECT_EQ(frame->timestampNs, 1001LL * 1'000'000'000);
}

TEST(Y4m, DefaultsWithoutOptionalTags) {
    ScratchDir dir;
    const auto file =
        writeFile(dir / "bare.y4m", "YUV4MPEG2 W2 H2\n" + frameBlock(6) + frameBlock(6));
    Y4mSource source(file);
    EXPECT_EQ(source.info().format, PixelFormat::Yuv420);
    EXPECT_EQ(source.info().fpsNumerator, 30);
    EXPECT_EQ(source.info().fpsDenominator, 1);
    FrameRef frame;
    ASSERT_TRUE(nextFrame(source, frame));
    ASSERT_TRUE(nextFrame(source, frame));
    EXPECT_EQ(frame->timestampNs, 33'333'333);
}

TEST(Y4m, AcceptsOptionalTagsAndFrameParameters) {
    ScratchDir dir;
    for (const char* colour : {"C420", "C420jpeg", "C420paldv", "C420mpeg2"}) {
        const auto file =
            writeFile(dir / "tags.y4m", std::string("YUV4MPEG2 W2 H2 F50:1 I? A10:11 ") + colour +
                                            " XYSCSS=420JPEG Zfuture\n" + "FRAME Ip XFOO=1\n" +
                                            std::string(6, 'a') + frameBlock(6, 'b'));
        Y4mSource source(file);
        EXPECT_EQ(source.info().format, PixelFormat::Yuv420) << colour;
        EXPECT_EQ(source.info().frameCount, 2) << colour;
        FrameRef frame;
        ASSERT_TRUE(nextFrame(source, frame));
        EXPECT_EQ(frame->planes[2].data[0], 'a');
        ASSERT_TRUE(nextFrame(source, frame));
        EXPECT_EQ(frame->planes[0].data[0], 'b');
    }
}

TEST(Y4m, ZeroFrameFileIsValid) {
    ScratchDir dir;
    const auto file = writeVideo(dir / "empty.y4m", 4, 4, PixelFormat::Grey, 0);
    Y4mSource source(file);
    EXPECT_EQ(source.info().frameCount, 0);
    FrameRef frame;
    EXPECT_FALSE(nextFrame(source, frame));
    Y4mSource looping(file, Pacing::AsFastAsPossible, /*loop=*/true);
    EXPECT_FALSE(nextFrame(looping, frame));
}

TEST(Y4m, LoopKeepsSequenceAndTimeIncreasing) {
    ScratchDir dir;
    const auto file = writeVideo(dir / "loop.y4m", 3, 3, PixelFormat::Grey, 2, 10, 1);
    Y4mSource source(file, Pacing::AsFastAsPossible, /*loop=*/true);
    EXPECT_EQ(source.info().frameCount, 2);
    FrameRef frame;
    for (int i = 0; i < 5; ++i) {
        ASSERT_TRUE(nextFrame(source, frame));
        EXPECT_EQ(frame->sequence, static_cast<std::uint64_t>(i));
        EXPECT_EQ(frame->timestampNs, i * 100'000'000LL);
        expectPattern(*frame, i % 2);
    }
}

TEST(Y4m, RealTimePacingWaitsForTimestamps) {
    ScratchDir dir;
    const auto file = writeVideo(dir / "fast.y4m", 4, 4, PixelFormat::Grey, 5, 200, 1);
    Y4mSource source(file, Pacing::RealTime);
    FrameRef frame;
    const std::int64_t start = monotonicNs();
    int frames = 0;
    while (nextFrame(source, frame)) ++frames;
    const std::int64_t elapsed = monotonicNs() - start;
    EXPECT_EQ(frames, 5);
    // Frame 4 is due 20 ms after the first next(); only a lower bound is
    // asserted, a loaded machine may always be slower.
    EXPECT_GE(elapsed, 20'000'000 - 100'000);
}

TEST(Y4m, PacedNextSaysNotYetWithinItsTimeoutAndEndedAtTheEnd) {
    ScratchDir dir;
    // 10 fps: frame 1 is due 100 ms after the first next().
    const auto file = writeVideo(dir / "paced.y4m", 4, 4, PixelFormat::Grey, 2, 10, 1);
    Y4mSource source(file, Pacing::RealTime);
    ASSERT_GE(source.waitFd(), 0) << "a paced file waits on a timerfd";
    pollfd first{source.waitFd(), POLLIN, 0};
    ASSERT_EQ(::poll(&first, 1, 0), 1) << "a loop waiting on it must ask for the first frame";
    FrameRef frame;
    ASSERT_EQ(source.next(frame, std::chrono::milliseconds(0)), NextResult::Frame);
    EXPECT_EQ(frame->sequence, 0U);

    // Not due yet: a zero timeout only looks, a short one waits that long.
    EXPECT_EQ(source.next(frame, std::chrono::milliseconds(0)), NextResult::NotYet);
    const std::int64_t start = monotonicNs();
    EXPECT_EQ(source.next(frame, std::chrono::milliseconds(20)), NextResult::NotYet);
    const std::int64_t waited = monotonicNs() - start;
    EXPECT_GE(waited, 19'000'000);
    EXPECT_LT(waited, 90'000'000) << "waited past its timeout for the frame";
    EXPECT_EQ(frame->sequence, 0U) << "NotYet leaves the frame alone";

    // The timerfd tells when the frame is due.
    pollfd p{source.waitFd(), POLLIN, 0};
    ASSERT_EQ(::poll(&p, 1, 1000), 1);
    EXPECT_GE(monotonicNs() - start, 70'000'000);
    ASSERT_EQ(source.next(frame, std::chrono::milliseconds(0)), NextResult::Frame);
    EXPECT_EQ(frame->sequence, 1U);
    EXPECT_EQ(source.next(frame, FrameSource::kForever), NextResult::Ended);
    EXPECT_EQ(source.next(frame, std::chrono::milliseconds(0)), NextResult::Ended);
}

TEST(Y4m, UnpacedSourceNeedsNoDescriptor) {
    ScratchDir dir;
    const auto file = writeVideo(dir / "free.y4m", 4, 4, PixelFormat::Grey, 1, 10, 1);
    Y4mSource source(file);
    EXPECT_EQ(source.waitFd(), -1);
    FrameRef frame;
    EXPECT_EQ(source.next(frame, std::chrono::milliseconds(0)), NextResult::Frame);
    EXPECT_EQ(source.next(frame, std::chrono::milliseconds(0)), NextResult::Ended);
    EXPECT_EQ(source.health().state, SourceState::Streaming);
}

TEST(Y4m, NextAndWriteDoNotAllocate) {
    ScratchDir dir;
    const auto file = dir / "alloc.y4m";
    TestFrame padded(9, 7, PixelFormat::Yuv420, 0, 3);
    {
        Y4mWriter writer(file, 9, 7, PixelFormat::Yuv420, 25, 1);
        marq::test::startCountingAllocations();
        for (int i = 0; i < 20; ++i) writer.write(padded.frame);
        EXPECT_EQ(marq::test::stopCountingAllocations(), 0) << "Y4mWriter::write allocated";
    }

    Y4mSource source(file, Pacing::AsFastAsPossible, /*loop=*/true);
    FrameRef frame;
    int delivered = 0;
    marq::test::startCountingAllocations();
    for (int i = 0; i < 100; ++i) delivered += nextFrame(source, frame) ? 1 : 0;
    EXPECT_EQ(marq::test::stopCountingAllocations(), 0) << "Y4mSource::next allocated";
    EXPECT_EQ(delivered, 100);

    // The counter does count: a control allocation is seen.
    marq::test::startCountingAllocations();
    auto* probe = new std::vector<int>(4);
    const long controlAllocations = marq::test::stopCountingAllocations();
    delete probe;
    EXPECT_GE(controlAllocations, 1);
}

// --------------------------------------------------------------- bad input

TEST(Y4mErrors, MissingFile) {
    ScratchDir dir;
    expectError([&] { Y4mSource source(dir / "nope.y4m"); },
                {"nope.y4m", "cannot open", "No such file or directory"});
}

TEST(Y4mErrors, Directory) {
    ScratchDir dir;
    expectError([&] { Y4mSource source(dir.path()); }, {"is a directory"});
}

TEST(Y4mErrors, EmptyFile) {
    ScratchDir dir;
    const auto file = writeFile(dir / "empty.y4m", "");
    expectError([&] { Y4mSource source(file); }, {"empty.y4m: byte 0: empty file"});
}

TEST(Y4mErrors, WrongMagic) {
    ScratchDir dir;
    const auto file = writeFile(dir / "magic.y4m", "YUV4MPEG W2 H2\n");
    expectError([&] { Y4mSource source(file); },
                {"byte 0: not a YUV4MPEG2 file (expected 'YUV4MPEG2 '"});
    const auto png = writeFile(dir / "x.png", "\x89PNG\r\n\x1a\n");
    expectError([&] { Y4mSource source(png); }, {"byte 0: not a YUV4MPEG2 file", "\\x89PNG"});
}

TEST(Y4mErrors, HeaderWithoutNewline) {
    ScratchDir dir;
    const auto file = writeFile(dir / "nl.y4m", "YUV4MPEG2 W2 H2");
    expectError([&] { Y4mSource source(file); }, {"byte 15: stream header is not terminated"});
}

TEST(Y4mErrors, MissingOrBadDimensions) {
    ScratchDir dir;
    expectError([&] { Y4mSource source(writeFile(dir / "a.y4m", "YUV4MPEG2 H2 F25:1\n")); },
                {"byte 0: stream header has no width tag (W)"});
    expectError([&] { Y4mSource source(writeFile(dir / "b.y4m", "YUV4MPEG2 W2\n")); },
                {"no height tag (H)"});
    expectError([&] { Y4mSource source(writeFile(dir / "c.y4m", "YUV4MPEG2 W0 H2\n")); },
                {"byte 10: invalid width 'W0'"});
    expectError([&] { Y4mSource source(writeFile(dir / "d.y4m", "YUV4MPEG2 W2 H-4\n")); },
                {"byte 13: invalid height 'H-4'"});
    expectError([&] { Y4mSource source(writeFile(dir / "e.y4m", "YUV4MPEG2 W99999 H2\n")); },
                {"width 'W99999' exceeds the limit of 16384"});
    expectError([&] { Y4mSource source(writeFile(dir / "f.y4m", "YUV4MPEG2 W2x H2\n")); },
                {"invalid width 'W2x'"});
}

TEST(Y4mErrors, BadFrameRate) {
    ScratchDir dir;
    for (const char* rate : {"F0:1", "F25:0", "F25", "Fabc:1", "F25:1:"}) {
        const auto file = writeFile(dir / "f.y4m", std::string("YUV4MPEG2 W2 H2 ") + rate + "\n");
        expectError([&] { Y4mSource source(file); },
                    {"byte 16: invalid frame rate '" + std::string(rate) + "'"});
    }
}

TEST(Y4mErrors, UnsupportedColourSpace) {
    ScratchDir dir;
    const auto file = writeFile(dir / "c.y4m", "YUV4MPEG2 W2 H2 F25:1 C422\n" + frameBlock(8));
    expectError([&] { Y4mSource source(file); }, {"byte 22: unsupported colour space 'C422'",
                                                  "Cmono, C420, C420jpeg, C420paldv, C420mpeg2"});
    const auto file444 = writeFile(dir / "c444.y4m", "YUV4MPEG2 W2 H2 C444\n");
    expectError([&] { Y4mSource source(file444); }, {"'C444'"});
}

TEST(Y4mErrors, Interlaced) {
    ScratchDir dir;
    for (const char* tag : {"It", "Ib", "Im"}) {
        const auto file = writeFile(dir / "i.y4m", std::string("YUV4MPEG2 W2 H2 ") + tag + "\n");
        expectError([&] { Y4mSource source(file); },
                    {"byte 16: interlaced video '" + std::string(tag) + "' is not supported"});
    }
    const auto file = writeFile(dir / "iq.y4m", "YUV4MPEG2 W2 H2 Ix\n");
    expectError([&] { Y4mSource source(file); }, {"unknown interlacing 'Ix'"});
}

TEST(Y4mErrors, TruncatedLastFrameIsReportedAtOpen) {
    ScratchDir dir;
    const std::string header = "YUV4MPEG2 W4 H2 F25:1 Cmono\n";
    const auto file =
        writeFile(dir / "t.y4m", header + frameBlock(8) + frameBlock(8) + "FRAME\nabc");
    const std::size_t pictureAt = header.size() + 2 * 14 + 6;
    expectError([&] { Y4mSource source(file); },
                {"t.y4m: byte " + std::to_string(pictureAt) +
                 ": frame 2: truncated: expected 8 bytes of picture data, 3 remain"});

    const auto cut = writeFile(dir / "cut.y4m", header + frameBlock(8) + "FRA");
    expectError([&] { Y4mSource source(cut); },
                {"byte " + std::to_string(header.size() + 14) + ": frame 1: truncated"});
}

TEST(Y4mErrors, GarbageInsteadOfFrameMarker) {
    ScratchDir dir;
    const std::string header = "YUV4MPEG2 W4 H2 Cmono\n";
    const auto file =
        writeFile(dir / "g.y4m", header + frameBlock(8) + "GARBAGE\n" + std::string(8, 'x'));
    expectError([&] { Y4mSource source(file); }, {"byte " + std::to_string(header.size() + 14) +
                                                      ": frame 1: expected 'FRAME' marker",
                                                  "found 'GARBAGE\\x0axxxx'..."});
    // One byte too many in a frame shifts the next marker.
    const auto shifted = writeFile(dir / "s.y4m", header + frameBlock(9) + frameBlock(8));
    expectError([&] { Y4mSource source(shifted); }, {"frame 1: expected 'FRAME' marker"});
    const auto framex = writeFile(dir / "x.y4m", header + "FRAMEX\n" + std::string(8, 'x'));
    expectError([&] { Y4mSource source(framex); }, {"byte 22: frame 0: expected 'FRAME' marker"});
}

TEST(Y4mErrors, FrameHeaderWithoutNewline) {
    ScratchDir dir;
    const auto file = writeFile(dir / "fh.y4m", "YUV4MPEG2 W4 H2 Cmono\nFRAME Ixx");
    expectError([&] { Y4mSource source(file); }, {"frame 0: truncated: frame header"});
}

}  // namespace
}  // namespace marq::capture
