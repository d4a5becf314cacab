// Golden images for the widget layer: one handheld screen (red frame, text,
// image, progress bar, ring inventory, an open dialog) blended over video by
// the software backend and by GLES2 on headless EGL must give the same
// pixels within rounding.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "golden_support.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/ui.h"

namespace marq::gfx::ui {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;

std::unique_ptr<Compositor> make(const std::string& backend) {
    CompositorConfig config;
    config.backend = backend;
    config.width = kWidth;
    config.height = kHeight;
    return createCompositor(config);
}

TEST(UiGolden, SoftwareAndGlesBlendTheSameWidgetScreen) {
    std::string reason;
    auto gl = gfx::test::makeEglOrSayWhy(make, reason);
    if (!gl) GTEST_SKIP() << reason;
    auto software = make("software");
    ScreenOptions options;
    options.width = kWidth;
    options.height = kHeight;
    auto screen =
        Screen::load(std::filesystem::path(MARQ_TEST_DATA_DIR) / "ui" / "handheld.xml", options);
    std::vector<std::uint8_t> luma(static_cast<std::size_t>(kWidth) * kHeight);
    for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
            luma[static_cast<std::size_t>(y) * kWidth + x] =
                static_cast<std::uint8_t>(30 + (x * 2 + y * 3) % 200);
        }
    }
    capture::Frame frame;
    frame.width = kWidth;
    frame.height = kHeight;
    frame.planes[0] = {luma.data(), kWidth};
    frame.planeCount = 1;
    Detection seen;
    seen.id = 1;
    seen.corners = {Vec2(60, 60), Vec2(80, 60), Vec2(80, 40), Vec2(60, 40)};
    const std::vector<Detection> markers{seen};
    using V = std::pair<std::string_view, std::string_view>;
    const std::vector<V> values{{"title", "Hotspot 4"},
                                {"body", "Which initials are on the belt? \xC3\x84 \xE2\x82\xAC"},
                                {"ok", "OK"}};
    // Three states: plain, marker seen + dialog, ring turned + progress.
    for (int step = 0; step < 3; ++step) {
        if (step == 1) {
            screen->update(markers);
            screen->showDialog("question", values);
        }
        if (step == 2) {
            screen->rotateRing("inventory", 1);
            screen->setProgress("progress", 0.8);
            screen->closeDialog();
        }
        const LayerView layer = screen->draw();
        software->drawVideo(frame);
        software->drawLayer(layer);
        gl->drawVideo(frame);
        gl->drawLayer(layer);
        const FramebufferView a = software->finish();
        const FramebufferView b = gl->finish();
        long exact = 0, beyondOne = 0, widget = 0;
        int worst = 0;
        for (int y = 0; y < kHeight; ++y) {
            for (int x = 0; x < kWidth; ++x) {
                const int d = gfx::test::channelDiff(a.at(x, y), b.at(x, y));
                worst = std::max(worst, d);
                exact += d == 0;
                beyondOne += d > 1;
                widget +=
                    a.at(x, y) != Xrgb{luma[static_cast<std::size_t>(y) * kWidth + x]} * 0x010101U;
            }
        }
        const long total = static_cast<long>(kWidth) * kHeight;
        EXPECT_GT(widget, 1000) << "step " << step << ": the widgets must be on screen";
        EXPECT_EQ(beyondOne, 0) << "step " << step << ", worst " << worst;
        EXPECT_GE(exact, total * 99 / 100) << "step " << step;
        std::cout << "ui golden: step " << step << ": " << widget << " widget pixels, " << exact
                  << " of " << total << " identical, worst " << worst << "\n";
    }
}

}  // namespace
}  // namespace marq::gfx::ui
