// Frames as reference-counted handles: buffers go back exactly once, when
// the last holder lets go, from any thread.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "marq/base/error.h"
#include "marq/capture/frame_pool.h"

namespace {

using marq::capture::FramePool;
using marq::capture::FrameRef;

TEST(FramePool, RecyclesWhenTheLastReferenceGoes) {
    std::vector<std::size_t> recycled;
    FramePool pool(3, [&](std::size_t slot) { recycled.push_back(slot); });
    pool.frameOf(1).sequence = 42;
    FrameRef a = pool.publish(1);
    EXPECT_EQ(a->sequence, 42u);
    EXPECT_EQ(a.useCount(), 1);
    {
        FrameRef b = a;  // NOLINT(performance-unnecessary-copy-initialization)
        FrameRef c;
        c = b;
        EXPECT_EQ(a.useCount(), 3);
        EXPECT_TRUE(pool.inUse(1));
    }
    EXPECT_TRUE(recycled.empty());
    FrameRef moved = std::move(a);
    EXPECT_FALSE(a);  // NOLINT(bugprone-use-after-move): moved-from is empty by contract
    EXPECT_EQ(moved.useCount(), 1);
    moved.reset();
    EXPECT_EQ(recycled, std::vector<std::size_t>{1});
    EXPECT_FALSE(pool.inUse(1));
    moved.reset();  // a second reset of an empty reference is harmless
    EXPECT_EQ(recycled.size(), 1u);
}

TEST(FramePool, AssigningOverAReferenceReleasesTheOldFrame) {
    std::vector<std::size_t> recycled;
    FramePool pool(2, [&](std::size_t slot) { recycled.push_back(slot); });
    FrameRef current = pool.publish(0);
    current = pool.publish(1);
    EXPECT_EQ(recycled, std::vector<std::size_t>{0});
    EXPECT_EQ(current.slotIndex(), 1u);
    FrameRef& alias = current;
    current = alias;  // self-assignment keeps the frame
    EXPECT_EQ(current.useCount(), 1);
    EXPECT_EQ(pool.findFree(), 0u);
}

TEST(FramePool, PublishingASlotInUseIsRefused) {
    FramePool pool(2, {});
    FrameRef held = pool.publish(0);
    EXPECT_THAT([&] { (void)pool.publish(0); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("slot 0")));
    EXPECT_THROW((void)pool.publish(7), marq::Error);
    FrameRef other = pool.publish(1);
    EXPECT_EQ(pool.findFree(), pool.size());
    EXPECT_EQ(pool.inUseCount(), 2u);
    EXPECT_THROW(FramePool(0, {}), marq::Error);
}

TEST(FramePool, ReleasesFromManyThreadsRecycleExactlyOnce) {
    std::atomic<int> recycles{0};
    FramePool pool(1, [&](std::size_t) { recycles.fetch_add(1); });
    for (int round = 0; round < 200; ++round) {
        FrameRef frame = pool.publish(0);
        std::vector<std::thread> holders;
        for (int t = 0; t < 4; ++t) {
            holders.emplace_back([copy = frame]() mutable {
                for (int i = 0; i < 50; ++i) {
                    FrameRef more = copy;  // NOLINT(performance-unnecessary-copy-initialization)
                }
                copy.reset();
            });
        }
        frame.reset();
        for (auto& t : holders) t.join();
        ASSERT_EQ(recycles.load(), round + 1);
        ASSERT_FALSE(pool.inUse(0));
    }
}

}  // namespace

#include <filesystem>

#include "marq/capture/y4m_source.h"
#include "marq/capture/y4m_writer.h"

namespace {

std::filesystem::path writeGreyVideo(const std::string& name, int frames) {
    const auto path = std::filesystem::path(::testing::TempDir()) / name;
    std::vector<std::uint8_t> pixels(16 * 8);
    marq::capture::Y4mWriter writer(path, 16, 8, marq::capture::PixelFormat::Grey, 30, 1);
    for (int i = 0; i < frames; ++i) {
        std::fill(pixels.begin(), pixels.end(), static_cast<std::uint8_t>(i));
        marq::capture::Frame frame;
        frame.width = 16;
        frame.height = 8;
        frame.planeCount = 1;
        frame.planes[0] = {pixels.data(), 16};
        writer.write(frame);
    }
    writer.close();
    return path;
}

TEST(Y4mSourcePool, HeldFramesStayValidWhileTheStreamMovesOn) {
    marq::capture::Y4mSource source(writeGreyVideo("held.y4m", 6));
    std::vector<FrameRef> held;
    FrameRef frame;
    for (int i = 0; i < 5; ++i) {
        ASSERT_TRUE(nextFrame(source, frame));
        held.push_back(frame);
    }
    for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(held[i]->sequence, static_cast<std::uint64_t>(i));
        EXPECT_EQ(held[i]->luma().data[0], i) << "frame " << i << " kept its own pixels";
    }
    EXPECT_EQ(held[4].useCount(), 2);
}

TEST(Y4mSourcePool, AConsumerHoldingEveryFrameIsAClearError) {
    const auto path = writeGreyVideo("hoard.y4m", 12);
    marq::capture::Y4mSource source(path);
    std::vector<FrameRef> hoard;
    FrameRef frame;
    for (int i = 0; i < 8; ++i) {
        ASSERT_TRUE(nextFrame(source, frame));
        hoard.push_back(frame);
    }
    EXPECT_THAT([&] { nextFrame(source, frame); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("still held")));
    hoard.erase(hoard.begin());
    frame.reset();
    ASSERT_TRUE(nextFrame(source, frame));
    EXPECT_EQ(frame->sequence, 8u);
}

}  // namespace
