// Capture from a real V4L2 driver: frames reach the tracker's luminance view
// without a copy and without an allocation. Needs a camera, so it runs on the
// emulated board against vivid (hil scenario capture-zero-copy) and is skipped
// elsewhere: MARQ_TEST_V4L2_DEVICE names the device node.

#include <gtest/gtest.h>

#include <array>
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
#include "marq/base/error.h"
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
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(source.next(frame));
    const std::vector<Mapping> mappings = processMappings();

    constexpr int kFrames = 60;
    std::array<const std::uint8_t*, kFrames> viewPixels{};
    std::array<int, kFrames> dmabufFds{};
    int delivered = 0;
    marq::test::startCountingAllocations();
    for (int i = 0; i < kFrames; ++i) {
        if (!source.next(frame)) break;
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

}  // namespace
}  // namespace marq::capture
