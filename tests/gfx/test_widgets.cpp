// The widget layer (docs/widgets.md): UI files, layouts per screen size,
// the red marker frame, the ring inventory, progress bars, dialog
// templates, the profiling overlay, bad files, and frames without
// allocation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "marq/base/error.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/ui.h"
#include "paint/pixel_math.h"
#include "support/alloc_counter.h"
#include "support/scratch_dir.h"

namespace marq::gfx::ui {
namespace {

const std::filesystem::path kUi = std::filesystem::path(MARQ_TEST_DATA_DIR) / "ui" / "handheld.xml";
constexpr std::uint32_t kOpaqueRed = 0xFFFF0000U;

std::unique_ptr<Screen> load(int width, int height, bool profiling = false) {
    ScreenOptions options;
    options.width = width;
    options.height = height;
    options.profiling = profiling;
    options.profilingRefreshS = 0;
    return Screen::load(kUi, options);
}

Detection marker(int id) {
    Detection d;
    d.id = id;
    d.corners = {Vec2(100, 100), Vec2(140, 100), Vec2(140, 60), Vec2(100, 60)};
    return d;
}

TEST(UiLayout, ExactSizeElseLargestThatFitsElseNone) {
    const std::vector<LayoutSize> sizes{{320, 240}, {640, 480}, {1280, 720}, {240, 320}};
    EXPECT_EQ(chooseLayout(sizes, 640, 480), 1U);
    EXPECT_EQ(chooseLayout(sizes, 1280, 720), 2U);
    EXPECT_EQ(chooseLayout(sizes, 800, 600), 1U);    // 1280x720 does not fit
    EXPECT_EQ(chooseLayout(sizes, 1920, 1080), 2U);  // largest area
    EXPECT_EQ(chooseLayout(sizes, 240, 400), 3U);    // only the portrait one fits
    EXPECT_EQ(chooseLayout(sizes, 320, 320), 0U);    // ties go to the first: same area
    EXPECT_FALSE(chooseLayout(sizes, 200, 200).has_value());
}

TEST(UiLayout, TheFilesLayoutIsPickedForTheOutput) {
    EXPECT_EQ(load(320, 240)->layoutArea(), (Rect{0, 0, 320, 240}));
    EXPECT_EQ(load(640, 480)->layoutArea(), (Rect{0, 0, 640, 480}));
    EXPECT_EQ(load(1280, 720)->layoutArea(), (Rect{0, 0, 1280, 720}));
    // 800x600: the 640x480 layout, centred.
    EXPECT_EQ(load(800, 600)->layoutArea(), (Rect{80, 60, 640, 480}));
    try {
        load(100, 100);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("no layout fits the 100x100 output"), std::string::npos) << what;
        EXPECT_NE(what.find("160x120 (line 6)"), std::string::npos) << what;
    }
}

TEST(UiWidgets, TheRedFrameIsShownExactlyWhileAMarkerIsSeen) {
    auto screen = load(320, 240);
    const std::vector<Detection> none;
    const std::vector<Detection> one{marker(3)};
    for (int frame = 0; frame < 6; ++frame) {
        const bool seen = frame % 3 == 1;
        screen->update(seen ? std::span<const Detection>(one) : none);
        screen->draw();
        const Layer& layer = screen->layer();
        // 4 px thick on every side, and not further in.
        for (const auto& [x, y] : std::vector<std::pair<int, int>>{
                 {0, 0}, {3, 120}, {319, 239}, {160, 236}, {316, 100}}) {
            EXPECT_EQ(layer.pixel(x, y) == kOpaqueRed, seen) << frame << " " << x << "," << y;
        }
        EXPECT_EQ(layer.pixel(4, 120), 0U);
        EXPECT_EQ(layer.pixel(160, 120), 0U);
    }
}

TEST(UiWidgets, AMarkerFrameCanWaitForGivenMarkers) {
    const auto dir = marq::testing::scratchDirectory() / "marq_ui_frame";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "ui.xml") << "<Ui><Layout width=\"64\" height=\"48\">"
                                     "<MarkerFrame markers=\"7 9\" thickness=\"2\"/>"
                                     "</Layout></Ui>";
    ScreenOptions options;
    options.width = 64;
    options.height = 48;
    auto screen = Screen::load(dir / "ui.xml", options);
    const std::vector<Detection> other{marker(3)};
    const std::vector<Detection> wanted{marker(3), marker(9)};
    screen->update(other);
    screen->draw();
    EXPECT_EQ(screen->layer().pixel(0, 0), 0U);
    screen->update(wanted);
    screen->draw();
    EXPECT_EQ(screen->layer().pixel(0, 0), kOpaqueRed);
    EXPECT_EQ(screen->layer().pixel(1, 1), kOpaqueRed);
    EXPECT_EQ(screen->layer().pixel(2, 2), 0U);
}

TEST(UiWidgets, TheProgressFillIsProportional) {
    auto screen = load(320, 240);
    // Progress at x 8..128, y 30..38: border 1, inner 118 px wide.
    const std::uint32_t fill = pixel::premultiply(argb(0xFF, 0x30, 0xC0, 0x50));
    for (const double value : {0.0, 0.1, 0.25, 0.5, 0.77, 1.0}) {
        screen->setProgress("progress", value);
        screen->draw();
        int filled = 0;
        for (int x = 0; x < 320; ++x) filled += screen->layer().pixel(x, 34) == fill;
        EXPECT_EQ(filled, static_cast<int>(std::lround(value * 118))) << value;
    }
    screen->setProgress("progress", 7.0);  // clamped
    screen->draw();
    EXPECT_EQ(screen->layer().pixel(126, 34), fill);
    EXPECT_THROW(screen->setProgress("hotspot", 0.5), Error);  // a Label
    EXPECT_THROW(screen->setProgress("nothing", 0.5), Error);
}

TEST(UiWidgets, TheRingTurnsAndTheSelectionIsAtTheFront) {
    auto screen = load(320, 240);
    EXPECT_EQ(screen->ringSelection("inventory"), 0);
    EXPECT_EQ(screen->ringSelectedItem("inventory"), "Lens");
    screen->draw();
    // The front bubble (bottom centre, 160, 214; radius 13, outline to 15) is outlined in the
    // highlight.
    // The highlight (0xFFFFC000) at the outline's centre, within the ramp's rounding.
    const auto frontOutline = [&] {
        const std::uint32_t p = screen->layer().pixel(160, 200 + 14 + 14);
        return (p >> 24) >= 0xF0 && ((p >> 16) & 0xFF) >= 0xF0 && (p & 0xFF) == 0;
    };
    EXPECT_TRUE(frontOutline());
    std::vector<std::uint32_t> before(320 * 50);
    for (int y = 0; y < 50; ++y) {
        for (int x = 0; x < 320; ++x) before[y * 320 + x] = screen->layer().pixel(x, 180 + y);
    }
    screen->rotateRing("inventory", 1);
    EXPECT_EQ(screen->ringSelectedItem("inventory"), "Cam");
    screen->draw();
    EXPECT_TRUE(frontOutline());
    long changed = 0;
    for (int y = 0; y < 50; ++y) {
        for (int x = 0; x < 320; ++x)
            changed += before[y * 320 + x] != screen->layer().pixel(x, 180 + y);
    }
    EXPECT_GT(changed, 100);
    screen->rotateRing("inventory", -2);  // wraps around
    EXPECT_EQ(screen->ringSelection("inventory"), 4);
    EXPECT_EQ(screen->ringSelectedItem("inventory"), "Note");
    screen->rotateRing("inventory", 6);
    EXPECT_EQ(screen->ringSelection("inventory"), 0);
    // Turning a whole circle draws the same picture again.
    screen->draw();
    long same = 0;
    for (int y = 0; y < 50; ++y) {
        for (int x = 0; x < 320; ++x)
            same += before[y * 320 + x] == screen->layer().pixel(x, 180 + y);
    }
    EXPECT_EQ(same, 320 * 50);
}

TEST(UiWidgets, DialogsAreFilledFromTheirTemplates) {
    auto screen = load(320, 240);
    screen->draw();
    const Rect dialog{40, 50, 240, 120};
    EXPECT_EQ(screen->layer().pixel(45, 100), 0U);
    using V = std::pair<std::string_view, std::string_view>;
    const std::vector<V> values{{"title", "Which initials?"},
                                {"body",
                                 "Look at the belt in the show case. Which initials are "
                                 "embroidered on it?"},
                                {"ok", "Answer"}};
    screen->showDialog("question", values);
    EXPECT_TRUE(screen->dialogOpen());
    const LayerView view = screen->draw();
    EXPECT_TRUE(view.changed.united(dialog) == view.changed);
    // The panel is there, with text on it.
    EXPECT_EQ(screen->layer().pixel(45, 160), pixel::premultiply(0xE0202040U));
    long ink = 0;
    for (int y = dialog.y; y < dialog.bottom(); ++y) {
        for (int x = dialog.x; x < dialog.right(); ++x) {
            ink += screen->layer().pixel(x, y) != pixel::premultiply(0xE0202040U);
        }
    }
    EXPECT_GT(ink, 800);
    // The dialog's ids work while it is open.
    screen->setText("title", "Which letters?");
    screen->closeDialog();
    EXPECT_FALSE(screen->dialogOpen());
    EXPECT_THROW(screen->setText("title", "x"), Error);
    screen->draw();
    EXPECT_EQ(screen->layer().pixel(45, 160), 0U);

    const std::vector<V> missing{{"title", "t"}, {"ok", "OK"}};
    try {
        screen->showDialog("question", missing);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(
                      "handheld.xml:37: dialog \"question\" needs a value for {body}"),
                  std::string::npos)
            << e.what();
    }
    const std::vector<V> extra{{"title", "t"}, {"body", "b"}, {"ok", "OK"}, {"cancel", "No"}};
    EXPECT_THROW(screen->showDialog("question", extra), Error);
    EXPECT_THROW(screen->showDialog("nothing", values), Error);
}

TEST(UiWidgets, OnlyWhatChangedIsRedrawn) {
    auto screen = load(320, 240);
    screen->draw();
    EXPECT_TRUE(screen->draw().changed.empty());
    screen->setProgress("progress", 0.9);
    EXPECT_EQ(screen->draw().changed, (Rect{8, 30, 120, 8}));
    screen->setText("hotspot", "Mandora");  // the same text: nothing to do
    EXPECT_TRUE(screen->draw().changed.empty());
    screen->setVisible("key", false);
    const LayerView hidden = screen->draw();
    EXPECT_EQ(hidden.changed, (Rect{300, 6, 12, 12}));
    EXPECT_EQ(screen->layer().pixel(305, 12), 0U);
    // The rows' ink spans shrink with what is left.
    EXPECT_LE(hidden.rows[12].end, 300);
}

TEST(UiWidgets, ImagesArePremultipliedPngPixels) {
    auto screen = load(320, 240);
    screen->draw();
    // key.png at (300, 6): opaque blue ring, half-transparent yellow centre.
    EXPECT_EQ(screen->layer().pixel(300 + 5, 6 + 1), 0xFF1E3CC8U);
    EXPECT_EQ(screen->layer().pixel(300 + 5, 6 + 5), pixel::premultiply(0x80FFDC00U));
    EXPECT_EQ(screen->layer().pixel(300, 6), 0U);
}

TEST(UiWidgets, TheProfilingOverlayShowsFpsAndStages) {
    auto screen = load(320, 240, true);
    screen->draw();
    const Rect box{4, 44, 100, 60};
    const auto inkIn = [&] {
        long n = 0;
        for (int y = box.y; y < box.bottom(); ++y) {
            for (int x = box.x; x < box.right(); ++x) n += screen->layer().pixel(x, y) != 0;
        }
        return n;
    };
    EXPECT_EQ(inkIn(), 0);  // nothing measured yet
    const std::vector<StageTime> stages{{"video", 1'000'000}, {"tracking", 4'000'000}};
    for (int i = 0; i < 3; ++i) screen->addProfile(i * 40'000'000LL, stages);
    screen->draw();
    EXPECT_GT(inkIn(), 200);
    // Without profiling the same frames leave nothing there.
    auto quiet = load(320, 240, false);
    for (int i = 0; i < 3; ++i) quiet->addProfile(i * 40'000'000LL, stages);
    quiet->draw();
    long n = 0;
    for (int y = box.y; y < box.bottom(); ++y) {
        for (int x = box.x; x < box.right(); ++x) n += quiet->layer().pixel(x, y) != 0;
    }
    EXPECT_EQ(n, 0);
}

TEST(UiWidgets, SceneTextNodesAreDrawnAtTheirAnchors) {
    ScreenOptions options;
    options.width = 160;
    options.height = 120;
    Screen screen(options);  // no UI file: scene texts and the profiler only
    scene::SceneText text;
    text.text = "Hi";
    text.pixel = Vec2f(50, 30);
    text.heightPx = 16;
    text.color = 0xFFFFFFFFU;
    const std::vector<scene::SceneText> texts{text};
    screen.setSceneTexts(texts);
    screen.draw();
    Rect ink;
    for (int y = 0; y < 120; ++y) {
        for (int x = 0; x < 160; ++x) {
            if (screen.layer().pixel(x, y) != 0) ink = ink.united({x, y, 1, 1});
        }
    }
    // Centred on the anchor; "Hi" has no descender, so its ink ends on the
    // baseline row.
    EXPECT_NEAR(ink.x + ink.w / 2.0, 50, 2.0);
    EXPECT_EQ(ink.bottom(), 30);
    EXPECT_GE(ink.h, 10);
    // Moving the anchor moves the text; an empty list removes it.
    std::vector<scene::SceneText> moved{text};
    moved[0].pixel = Vec2f(100, 90);
    screen.setSceneTexts(moved);
    screen.draw();
    const auto inkIn = [&](const Rect& r) {
        long n = 0;
        for (int y = r.y; y < r.bottom(); ++y) {
            for (int x = r.x; x < r.right(); ++x) n += screen.layer().pixel(x, y) != 0;
        }
        return n;
    };
    EXPECT_EQ(inkIn(ink), 0);
    EXPECT_GT(inkIn({ink.x + 50, ink.y + 60, ink.w, ink.h}), 20);
    screen.setSceneTexts({});
    screen.draw();
    EXPECT_EQ(inkIn({0, 0, 160, 120}), 0);
}

TEST(UiWidgets, TheSoftwareCompositorBlendsTheLayer) {
    CompositorConfig config;
    config.width = 160;
    config.height = 120;
    auto compositor = createCompositor(config);
    std::vector<std::uint8_t> luma(160 * 120, 100);
    capture::Frame frame;
    frame.width = 160;
    frame.height = 120;
    frame.planes[0] = {luma.data(), 160};
    frame.planeCount = 1;
    Layer layer(160, 120);
    layer.fillRect({10, 10, 20, 20}, argb(0x80, 0xFF, 0x00, 0x00));
    layer.fillRect({50, 10, 20, 20}, argb(0xFF, 0x00, 0x00, 0xFF));
    compositor->drawVideo(frame);
    compositor->drawLayer(layer.takeView());
    const FramebufferView out = compositor->finish();
    // 0x80 red over grey 100: 128 + 100 * 127 / 255 = 128 + 50; grey * 127/255 = 50.
    EXPECT_EQ(out.at(15, 15), rgb(178, 50, 50));
    EXPECT_EQ(out.at(55, 15), rgb(0, 0, 255));
    EXPECT_EQ(out.at(5, 5), rgb(100, 100, 100));
}

TEST(UiFileErrors, BadFilesNameTheLineAndTheReason) {
    const auto dir = marq::testing::scratchDirectory() / "marq_ui_errors";
    std::filesystem::create_directories(dir);
    struct Case {
        std::string body;  // inside <Ui>, starting on line 2
        int line;
        std::string reason;
    };
    const std::vector<Case> cases{
        {"<Layout width=\"64\" height=\"48\">\n<Label x=\"1\" y=\"2\" colour=\"#fff\"/>\n</Layout>",
         3, "<Label> has no attribute \"colour\""},
        {"<Layout width=\"64\" height=\"48\">\n\n<Label x=\"1\" y=\"2\" color=\"red\"/>\n</Layout>",
         4, "color=\"red\": expected a colour #rrggbb or #rrggbbaa"},
        {"<Layout width=\"64\" height=\"48\">\n<Progress x=\"1\" y=\"2\" width=\"10\"/>\n</Layout>",
         3, "<Progress> needs height"},
        {"<Layout width=\"64\" height=\"48\">\n<Slider x=\"1\"/>\n</Layout>", 3,
         "unknown widget <Slider>"},
        {"<Layout width=\"64\" height=\"48\">\n<Image x=\"1\" y=\"1\" "
         "src=\"missing.png\"/>\n</Layout>",
         3, "missing.png"},
        {"<Layout width=\"64\" height=\"-4\"/>", 2, "height=\"-4\": expected an integer 1..16384"},
        {"<Layout width=\"64\" height=\"48\"/>\n<Layout width=\"64\" height=\"48\"/>", 3,
         "a second 64x48 layout (the first is at line 2)"},
        {"<Layout width=\"64\" height=\"48\">\n<Progress x=\"1\" y=\"2\" width=\"10\" height=\"4\" "
         "value=\"1.5\"/>\n</Layout>",
         3, "value=\"1.5\": expected a number"},
        {"<Layout width=\"64\" height=\"48\">\n<Dialog name=\"d\" x=\"0\" y=\"0\" width=\"9\" "
         "height=\"9\">\n"
         "<MarkerFrame/>\n</Dialog>\n</Layout>",
         4, "a dialog holds"},
        {"<Layout width=\"64\" height=\"48\">\n<Ring x=\"30\" "
         "y=\"30\">\n<Thing/>\n</Ring>\n</Layout>",
         4, "<Ring> holds <Item"},
        {"<Layout width=\"64\" height=\"48\">\n<Label id=\"a\" x=\"1\" y=\"1\"/>\n<Label id=\"a\" "
         "x=\"1\" "
         "y=\"1\"/>\n</Layout>",
         4, "a second widget with id \"a\""},
        {"<Layout width=\"64\" height=\"48\">\n<Label x=\"1\" y=\"1\" "
         "align=\"middle\"/>\n</Layout>",
         3, "align=\"middle\": expected left, center or right"},
        {"<Layout width=\"64\" height=\"48\">\n<Label x=\"1\" y=\"1\">\n</Layout>", 4,
         "not well-formed XML"},
        {"<Screen/>", 2, "<Ui> holds <Layout"},
    };
    ScreenOptions options;
    options.width = 64;
    options.height = 48;
    for (const Case& c : cases) {
        const auto file = dir / "bad.xml";
        std::ofstream(file) << "<Ui>\n" << c.body << "\n</Ui>\n";
        try {
            Screen::load(file, options);
            ADD_FAILURE() << "no error for: " << c.body;
        } catch (const Error& e) {
            const std::string what = e.what();
            const std::string where = file.string() + ":" + std::to_string(c.line) + ": ";
            EXPECT_EQ(what.rfind(where, 0), 0U) << what << "\nexpected at " << where;
            EXPECT_NE(what.find(c.reason), std::string::npos) << what;
        }
    }
    // A font the file names that is not there: the path is in the message.
    std::ofstream(dir / "font.xml")
        << "<Ui font=\"nope/Missing.ttf\">\n<Layout width=\"64\" height=\"48\"/>\n</Ui>\n";
    try {
        Screen::load(dir / "font.xml", options);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("nope/Missing.ttf: font file not found"),
                  std::string::npos)
            << e.what();
    }
}

TEST(UiWidgets, FramesAllocateNothing) {
    auto screen = load(320, 240, true);
    CompositorConfig config;
    config.width = 320;
    config.height = 240;
    auto compositor = createCompositor(config);
    std::vector<std::uint8_t> luma(320 * 240, 90);
    capture::Frame frame;
    frame.width = 320;
    frame.height = 240;
    frame.planes[0] = {luma.data(), 320};
    frame.planeCount = 1;
    const std::vector<Detection> none;
    const std::vector<Detection> one{marker(3)};
    std::array<StageTime, 3> stages{StageTime{"video", 0}, StageTime{"tracking", 0},
                                    StageTime{"render", 0}};
    const auto runFrame = [&](int i) {
        screen->update(i % 7 < 3 ? std::span<const Detection>(one) : none);
        screen->setProgress("progress", (i % 10) / 10.0);
        if (i % 5 == 0) screen->rotateRing("inventory", 1);
        screen->setText("hotspot", i % 2 == 0 ? "Mandora" : "Hotspot 4");
        for (auto& s : stages) s.ns = 1'000'000 + i * 1'000;
        screen->addProfile(i * 33'000'000LL, stages);
        compositor->drawVideo(frame);
        compositor->drawLayer(screen->draw());
        compositor->finish();
    };
    for (int i = 0; i < 5; ++i) runFrame(i);  // warm-up
    test::startCountingAllocations();
    for (int i = 5; i < 55; ++i) runFrame(i);
    EXPECT_EQ(test::stopCountingAllocations(), 0);
    EXPECT_EQ(screen->lateGlyphs(), 0U);
}

}  // namespace
}  // namespace marq::gfx::ui
