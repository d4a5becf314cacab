// Capture from real drivers: V4L2 frames reach the tracker's luminance view
// without a copy and without an allocation, libcamera frames flow without an
// allocation. They need cameras, so they run on the emulated board (hil
// scenarios capture-zero-copy: vivid; capture-libcamera: vimc) and are skipped
// elsewhere: MARQ_TEST_V4L2_DEVICE names the device node,
// MARQ_TEST_LIBCAMERA_CAMERA the libcamera camera.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/base/error.h"
#include "marq/capture/libcamera_source.h"
#include "marq/capture/source_factory.h"
#include "marq/capture/v4l2_source.h"
#include "support/alloc_counter.h"

namespace marq::capture {
namespace {

struct Mapping {
    std::uintptr_t begin = 0, end = 0;
    std::string path;
};

// What the kernel says this process has mapped: a driver buffer mapped with
// mmap() shows up with the device node's path.
std::vector<Mapping> processMappings() {
    std::vector<Mapping> mappings;
    std::ifstream maps("/proc/self/maps");
    std::string line;
    while (std::getline(maps, line)) {
        std::istringstream fields(line);
        std::string range, perms, offset, device, inode, path;
        fields >> range >> perms >> offset >> device >> inode >> path;
        const auto dash = range.find('-');
        Mapping m;
        m.begin = std::stoull(range.substr(0, dash), nullptr, 16);
        m.end = std::stoull(range.substr(dash + 1), nullptr, 16);
        m.path = path;
        mappings.push_back(m);
    }
    return mappings;
}

std::string mappingOf(const std::vector<Mapping>& mappings, const void* address) {
    const auto a = reinterpret_cast<std::uintptr_t>(address);
    for (const auto& m : mappings)
        if (a >= m.begin && a < m.end) return m.path.empty() ? "[anonymous]" : m.path;
    return "[unmapped]";
}

// One format on one device; false when the device does not offer it.
bool checkZeroCopy(const char* device, PixelFormat format) {
    V4l2Config config;
    config.device = device;
    config.formats = {format};
    config.buffers = 4;
    config.exportDmabuf = true;
    std::unique_ptr<V4l2Source> opened;
    try {
        opened = std::make_unique<V4l2Source>(config);
    } catch (const Error& e) {
        std::printf("%s: %s not offered (%s)\n", device,
                    std::string(pixelFormatName(format)).c_str(), e.what());
        return false;
    }
    V4l2Source& source = *opened;
    FrameRef frame;
    // The first frames may take the slow paths (first poll, first queue).
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(nextFrame(source, frame));
    const std::vector<Mapping> mappings = processMappings();

    constexpr int kFrames = 60;
    std::array<const std::uint8_t*, kFrames> viewPixels{};
    std::array<int, kFrames> dmabufFds{};
    int delivered = 0;
    marq::test::startCountingAllocations();
    for (int i = 0; i < kFrames; ++i) {
        if (!nextFrame(source, frame)) break;
        const track::LumaView view = app::lumaViewOf(*frame);
        viewPixels[i] = view.pixels;
        dmabufFds[i] = frame->luma().dmabufFd;
        ++delivered;
    }
    const long allocations = marq::test::stopCountingAllocations();

    EXPECT_EQ(delivered, kFrames);
    EXPECT_EQ(allocations, 0) << "capture -> luminance view allocated over " << kFrames
                              << " frames";
    const std::string node = std::filesystem::canonical(device).string();
    std::set<const std::uint8_t*> buffers;
    int copies = 0;
    for (int i = 0; i < kFrames; ++i) {
        // A pixel pointer outside the driver's mapping would be a copy.
        const std::string where = mappingOf(mappings, viewPixels[i]);
        if (where != node) {
            ++copies;
            ADD_FAILURE() << "frame " << i << ": luminance at "
                          << static_cast<const void*>(viewPixels[i]) << " lies in " << where
                          << ", not in " << node << "'s buffers";
        }
        EXPECT_GE(dmabufFds[i], 0) << "frame " << i << " has no exported dma-buf";
        buffers.insert(viewPixels[i]);
    }
    EXPECT_EQ(copies, 0);
    // The driver's buffers come round again: at most `buffers` distinct ones.
    EXPECT_LE(buffers.size(), static_cast<std::size_t>(config.buffers));
    std::printf("%s: %s, %d frames, %ld allocations, %d copies, %zu distinct buffers\n", device,
                std::string(pixelFormatName(source.info().format)).c_str(), kFrames, allocations,
                copies, buffers.size());
    return true;
}

TEST(V4l2Device, FramesReachTheTrackerViewWithoutCopyOrAllocation) {
    const char* device = std::getenv("MARQ_TEST_V4L2_DEVICE");
    if (device == nullptr) GTEST_SKIP() << "MARQ_TEST_V4L2_DEVICE names no camera (hil runs this)";
    int formatsTested = 0;
    for (PixelFormat format :
         {PixelFormat::Grey, PixelFormat::Nv12, PixelFormat::Yuv420, PixelFormat::Yuyv}) {
        SCOPED_TRACE(std::string(pixelFormatName(format)));
        formatsTested += checkZeroCopy(device, format) ? 1 : 0;
    }
    EXPECT_GE(formatsTested, 1) << device << " offered none of grey, nv12, yuv420, yuyv";
}

// A camera that offers only RGB: the driver's packed pixels are used in
// place, and app::FrameLuma's one table pass gives the tracker a luminance
// plane (one, reused) that shows the test pattern; nothing is allocated per
// frame after the first.
TEST(V4l2Device, PackedRgbReachesTheTrackerThroughOneTablePass) {
    const char* device = std::getenv("MARQ_TEST_V4L2_DEVICE");
    if (device == nullptr) GTEST_SKIP() << "MARQ_TEST_V4L2_DEVICE names no camera (hil runs this)";
    int formatsTested = 0;
    for (PixelFormat format : {PixelFormat::Rgb24, PixelFormat::Bgr24, PixelFormat::Rgb565}) {
        SCOPED_TRACE(std::string(pixelFormatName(format)));
        V4l2Config config;
        config.device = device;
        config.formats = {format};
        std::unique_ptr<V4l2Source> source;
        try {
            source = std::make_unique<V4l2Source>(config);
        } catch (const Error& e) {
            std::printf("%s: %s not offered (%s)\n", device,
                        std::string(pixelFormatName(format)).c_str(), e.what());
            continue;
        }
        ++formatsTested;
        ASSERT_EQ(source->info().format, format);
        app::FrameLuma luma;
        FrameRef frame;
        for (int i = 0; i < 3; ++i) {
            ASSERT_TRUE(nextFrame(*source, frame));
            luma.view(*frame);
        }
        const std::vector<Mapping> mappings = processMappings();
        constexpr int kFrames = 30;
        std::array<const std::uint8_t*, kFrames> packed{}, converted{};
        std::array<int, kFrames> spread{};
        marq::test::startCountingAllocations();
        for (int i = 0; i < kFrames; ++i) {
            if (!nextFrame(*source, frame)) break;
            const track::LumaView view = luma.view(*frame);
            packed[i] = frame->planes[0].data;
            converted[i] = view.pixels;
            int lo = 255, hi = 0;
            for (int y = view.height / 4; y < view.height * 3 / 4; y += 8) {
                for (int x = 0; x < view.width; x += 4) {
                    lo = std::min<int>(lo, view.at(x, y));
                    hi = std::max<int>(hi, view.at(x, y));
                }
            }
            spread[i] = hi - lo;
        }
        const long allocations = marq::test::stopCountingAllocations();
        EXPECT_EQ(allocations, 0) << "capture -> RGB conversion -> view allocated";
        const std::string node = std::filesystem::canonical(device).string();
        for (int i = 0; i < kFrames; ++i) {
            EXPECT_EQ(mappingOf(mappings, packed[i]), node) << "frame " << i << " was copied";
            EXPECT_EQ(converted[i], converted[0]) << "frame " << i << ": a new luminance plane";
            // vivid's colour bars: a flat plane means a broken conversion.
            EXPECT_GT(spread[i], 64) << "frame " << i;
        }
        std::printf("%s: %s %dx%d, %d frames, %ld allocations, %llu converted\n", device,
                    std::string(pixelFormatName(format)).c_str(), source->info().width,
                    source->info().height, kFrames, allocations,
                    static_cast<unsigned long long>(luma.converted()));
    }
    if (formatsTested == 0) GTEST_SKIP() << device << " offers none of rgb24, bgr24, rgb565";
}

// Mean luminance of each column over the middle quarter of a frame's rows:
// vivid's test pattern there is vertical colour bars, and the band maps onto
// itself under a vertical flip (its text overlay is at the top).
std::vector<double> middleColumnMeans(const V4l2Config& config) {
    V4l2Source source(config);
    FrameRef frame;
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(nextFrame(source, frame));
    app::FrameLuma luma;
    const track::LumaView view = luma.view(*frame);
    std::vector<double> means(static_cast<std::size_t>(view.width), 0.0);
    const int top = view.height * 3 / 8, bottom = view.height * 5 / 8;
    for (int y = top; y < bottom; ++y)
        for (int x = 0; x < view.width; ++x) means[x] += view.at(x, y);
    for (double& m : means) m /= bottom - top;
    return means;
}

// The same for a picture turned sideways: the mean of each row over the
// middle quarter of the columns.
std::vector<double> middleRowMeans(FrameSource& source) {
    FrameRef frame;
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(nextFrame(source, frame));
    app::FrameLuma luma;
    const track::LumaView view = luma.view(*frame);
    std::vector<double> means(static_cast<std::size_t>(view.height), 0.0);
    const int left = view.width * 3 / 8, right = view.width * 5 / 8;
    for (int y = 0; y < view.height; ++y)
        for (int x = left; x < right; ++x) means[y] += view.at(x, y);
    for (double& m : means) m /= right - left;
    return means;
}

double meanAbsDifference(const std::vector<double>& a, const std::vector<double>& b,
                         bool mirrored) {
    double sum = 0;
    for (std::size_t x = 0; x < a.size(); ++x)
        sum += std::abs(a[x] - b[mirrored ? a.size() - 1 - x : x]);
    return sum / static_cast<double>(a.size());
}

TEST(V4l2Device, OrientationOverridesAreApplied) {
    const char* device = std::getenv("MARQ_TEST_V4L2_DEVICE");
    if (device == nullptr) GTEST_SKIP() << "MARQ_TEST_V4L2_DEVICE names no camera (hil runs this)";
    V4l2Config config;
    config.device = device;
    const std::vector<double> upright = middleColumnMeans(config);
    // The pattern must not be symmetric, or the test could not see a flip.
    ASSERT_GT(meanAbsDifference(upright, upright, true), 20.0);

    V4l2Config mirrored = config;
    mirrored.horizontalFlip = true;
    const std::vector<double> flipped = middleColumnMeans(mirrored);
    EXPECT_LT(meanAbsDifference(upright, flipped, true), 6.0) << "hflip did not mirror the columns";

    V4l2Config turned = config;
    turned.rotationDegrees = 180;
    const std::vector<double> rotated = middleColumnMeans(turned);
    EXPECT_LT(meanAbsDifference(upright, rotated, true), 6.0) << "rotation 180 did not mirror";

    V4l2Config upsideDown = config;
    upsideDown.verticalFlip = true;
    const std::vector<double> vflipped = middleColumnMeans(upsideDown);
    EXPECT_LT(meanAbsDifference(upright, vflipped, false), 6.0) << "vflip changed the columns";

    V4l2Config sideways = config;
    sideways.rotationDegrees = 90;
    EXPECT_THROW(V4l2Source{sideways}, Error);  // no driver turns by 90

    // Quarter turns are the pipeline's pass (source.rotation 90/270): the
    // vertical bars become horizontal, in order for 90, reversed for 270.
    SourceConfig quarter;
    quarter.kind = SourceKind::V4l2;
    quarter.camera = config;
    quarter.turnDegrees = 90;
    std::vector<double> rows90, rows270;
    {
        const auto source = openSource(quarter);
        ASSERT_EQ(source->info().height, static_cast<int>(upright.size()));
        rows90 = middleRowMeans(*source);
    }  // closed: the node allows one streaming user
    EXPECT_LT(meanAbsDifference(upright, rows90, false), 6.0) << "rotation 90";
    quarter.turnDegrees = 270;
    {
        const auto source = openSource(quarter);
        rows270 = middleRowMeans(*source);
    }
    EXPECT_LT(meanAbsDifference(upright, rows270, true), 6.0) << "rotation 270";
    std::printf(
        "%s: quarter turns: 90 %.1f, 270 %.1f (mean |diff| of row means against the "
        "upright column means)\n",
        device, meanAbsDifference(upright, rows90, false),
        meanAbsDifference(upright, rows270, true));
    std::printf(
        "%s: orientation: hflip %.1f, rotate-180 %.1f, vflip %.1f (mean |diff| of "
        "mirrored/straight column means; upright vs mirrored %.1f)\n",
        device, meanAbsDifference(upright, flipped, true),
        meanAbsDifference(upright, rotated, true), meanAbsDifference(upright, vflipped, false),
        meanAbsDifference(upright, upright, true));
}

}  // namespace
}  // namespace marq::capture

#ifdef MARQ_WITH_LIBCAMERA
namespace marq::capture {
namespace {

// libcamera on a real camera (vimc on the emulated board): frames flow in
// order, the luminance plane carries the picture, and next() allocates nothing.
TEST(LibcameraDevice, FramesFlowWithoutAllocation) {
    const char* camera = std::getenv("MARQ_TEST_LIBCAMERA_CAMERA");
    if (camera == nullptr)
        GTEST_SKIP() << "MARQ_TEST_LIBCAMERA_CAMERA names no camera (hil runs this)";
    LibcameraConfig config;
    config.camera = camera;
    config.width = 640;
    config.height = 480;
    LibcameraSource source(config);
    const StreamInfo info = source.info();
    FrameRef frame;
    app::FrameLuma luma;  // vimc offers only RGB: one table pass per frame
    for (int i = 0; i < 3; ++i) {
        ASSERT_TRUE(nextFrame(source, frame));
        luma.view(*frame);
    }

    constexpr int kFrames = 30;
    std::array<std::uint64_t, kFrames> sequences{};
    std::array<int, kFrames> lumaSpread{};
    marq::test::startCountingAllocations();
    for (int i = 0; i < kFrames; ++i) {
        if (!nextFrame(source, frame)) break;
        sequences[i] = frame->sequence;
        const track::LumaView view = luma.view(*frame);
        int lo = 255, hi = 0;
        for (int y = 0; y < view.height; y += 8) {
            for (int x = 0; x < view.width; x += 8) {
                lo = std::min<int>(lo, view.at(x, y));
                hi = std::max<int>(hi, view.at(x, y));
            }
        }
        lumaSpread[i] = hi - lo;
    }
    const long allocations = marq::test::stopCountingAllocations();
    EXPECT_EQ(allocations, 0) << "LibcameraSource::next allocated";
    for (int i = 1; i < kFrames; ++i) EXPECT_GT(sequences[i], sequences[i - 1]) << "frame " << i;
    // vimc's test pattern is colour bars: a flat luminance plane means the
    // buffer was not filled or the conversion is broken.
    for (int i = 0; i < kFrames; ++i) EXPECT_GT(lumaSpread[i], 64) << "frame " << i;
    std::printf(
        "libcamera %s: %s %dx%d as %s, %d frames, %ld allocations, %llu dropped, "
        "%llu converted\n",
        source.describe().c_str(), source.nativeFormat().c_str(), info.width, info.height,
        std::string(pixelFormatName(info.format)).c_str(), kFrames, allocations,
        static_cast<unsigned long long>(source.counters().dropped),
        static_cast<unsigned long long>(luma.converted()));
}

}  // namespace
}  // namespace marq::capture
#endif
