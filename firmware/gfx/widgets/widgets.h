#pragma once
/// \file
/// The widgets of a UI file (docs/widgets.md). Each one knows the rectangle
/// it may ink (bounds) and draws itself into the layer; the Screen redraws
/// a widget's old and new rectangles when it changed.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "marq/base/detection.h"
#include "marq/gfx/canvas.h"
#include "marq/gfx/scene_graph.h"
#include "marq/gfx/ui.h"
#include "widgets/image.h"
#include "widgets/text.h"

namespace marq::gfx::ui {

/// Room reserved for a text so that setting it does not allocate.
constexpr std::size_t kTextCapacity = 255;

class Widget {
public:
    virtual ~Widget() = default;
    /// Everything draw() may touch, in layer pixels.
    virtual Rect bounds() = 0;
    virtual void draw(Layer& layer) = 0;
    virtual std::string_view kind() const = 0;
    /// Buttons and rings take the focus (widgets/focus.h) and show it; the
    /// other widgets ignore the focus.
    virtual bool focusable() const { return false; }
    virtual void setFocused(bool /*focused*/) {}
    virtual bool focused() const { return false; }

    std::string id;
    /// The id as the UI file spells it: outlives the widget (dialog widgets
    /// die at close), so events can name it.
    std::string_view fileId;
    int sourceLine = 0;  ///< in the UI file, for errors
    bool visible = true;
    bool dirty = true;
    Rect drawn;  ///< bounds when last drawn; empty if not on the layer
};

enum class Align { Left, Center, Right };

class Panel final : public Widget {
public:
    Rect rect;
    Argb32 color = argb(0xD0, 0x20, 0x20, 0x30);
    Argb32 border = 0;
    int borderWidth = 0;

    Rect bounds() override { return rect; }
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "Panel"; }
};

class Label final : public Widget {
public:
    Label(FontFace& face, int x, int y, int width, Align align, Argb32 color);
    /// Lines are broken at spaces to fit `width` (when > 0).
    void setText(std::string_view text);
    const std::string& text() const { return text_; }
    std::size_t lineCount() const { return lines_.size(); }

    Rect bounds() override;
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "Label"; }

private:
    int lineX(std::string_view line);

    FontFace& face_;
    int x_, y_, width_;
    Align align_;
    Argb32 color_;
    std::string text_;
    std::vector<std::pair<std::size_t, std::size_t>> lines_;  ///< offset, length
};

/// What activating a button does (docs/widgets.md, "Input"). Targets are
/// views into the UI file.
struct ButtonAction {
    enum class Op : std::uint8_t {
        App,         ///< reported to the application as a UiEvent
        OpenDialog,  ///< `dialog:NAME`: a template without placeholders
        Close,       ///< `close`: the open dialog
        Show,        ///< `show:ID`
        Hide,        ///< `hide:ID`
        Toggle,      ///< `toggle:ID`
    };
    Op op = Op::App;
    std::string_view target;
};

class Button final : public Widget {
public:
    static constexpr std::size_t kMaxActions = 8;

    Button(FontFace& face, Rect rect);
    void setText(std::string_view text);
    bool focusable() const override { return true; }
    void setFocused(bool focused) override;
    bool focused() const override { return focused_; }
    std::span<const ButtonAction> actions() const { return {actions_.data(), actionCount_}; }
    /// False when all kMaxActions are taken.
    bool addAction(ButtonAction action);

    /// The key that activates the button wherever the focus is (`key="home"`).
    std::optional<UiKey> key;

    Argb32 color = argb(0xFF, 0xFF, 0xFF, 0xFF);
    Argb32 background = argb(0xC0, 0x30, 0x30, 0x40);
    Argb32 border = argb(0xFF, 0xA0, 0xA0, 0xB0);
    Argb32 focusColor = argb(0xFF, 0xFF, 0xC0, 0x00);

    Rect bounds() override { return rect_; }
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "Button"; }

private:
    FontFace& face_;
    Rect rect_;
    std::string text_;
    bool focused_ = false;
    std::array<ButtonAction, kMaxActions> actions_{};
    std::size_t actionCount_ = 0;
};

class ProgressBar final : public Widget {
public:
    explicit ProgressBar(Rect rect) : rect_(rect) {}
    void setValue(double fraction);
    double value() const { return value_; }
    /// Pixels of the fill: round(value * inner width).
    int fillWidth() const;

    Argb32 fill = argb(0xFF, 0x30, 0xC0, 0x50);
    Argb32 background = argb(0x80, 0x00, 0x00, 0x00);
    Argb32 border = argb(0xFF, 0xFF, 0xFF, 0xFF);
    static constexpr int kBorder = 1;

    Rect bounds() override { return rect_; }
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "Progress"; }

private:
    Rect rect_;
    double value_ = 0;
};

class ImageWidget final : public Widget {
public:
    ImageWidget(std::shared_ptr<const Image> image, int x, int y)
        : image_(std::move(image)), x_(x), y_(y) {}
    Rect bounds() override { return {x_, y_, image_->width, image_->height}; }
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "Image"; }

private:
    std::shared_ptr<const Image> image_;
    int x_, y_;
};

/// The thesis' feedback that a marker is seen: a frame around the screen
/// (chapter 7.4.1), shown while a detection (of one of `markers`, or any
/// when empty) is in the frame.
class MarkerFrame final : public Widget {
public:
    explicit MarkerFrame(Rect area) : area_(area) {}
    void update(std::span<const Detection> detections);
    bool seen() const { return seen_; }

    int thickness = 4;
    Argb32 color = argb(0xFF, 0xFF, 0x00, 0x00);
    std::vector<int> markers;

    Rect bounds() override { return area_; }
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "MarkerFrame"; }

private:
    Rect area_;
    bool seen_ = false;
};

/// The museum client's ring menu (thesis 7.4.1): items on white bubbles
/// around an ellipse; the selected one is at the front (bottom centre),
/// largest and outlined.
class Ring final : public Widget {
public:
    struct Item {
        std::string text;
        std::shared_ptr<const Image> image;
        /// The text, else the image's file name, as the UI file spells it.
        std::string_view fileName;
    };
    static constexpr std::size_t kMaxSlots = 32;

    Ring(FontFace& face, float cx, float cy, float rx, float ry, float radius,
         std::vector<Item> items, int slots);
    void rotate(int steps);
    int selection() const { return selection_; }
    std::string_view selectedText() const;
    /// The item in slot `index` (none for the empty slots past the items).
    const Item* item(int index) const;
    /// The slot whose bubble is drawn at (x, y), front-most first; -1: none.
    int slotAt(float x, float y) const;
    bool focusable() const override { return true; }
    /// Focused: the front bubble's outline is the focus colour, 3 px.
    void setFocused(bool focused) override;
    bool focused() const override { return focused_; }
    int slotCount() const { return slots_; }
    /// Where slot k's bubble is drawn now, and its radius.
    struct Placement {
        float x, y, radius;
        bool front;
    };
    Placement placement(int slot) const;

    Argb32 bubble = argb(0xE0, 0xFF, 0xFF, 0xFF);
    Argb32 highlight = argb(0xFF, 0xFF, 0xC0, 0x00);
    Argb32 textColor = argb(0xFF, 0x10, 0x10, 0x10);
    Argb32 focusColor = argb(0xFF, 0xFF, 0xC0, 0x00);

    Rect bounds() override;
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "Ring"; }

private:
    FontFace& face_;
    float cx_, cy_, rx_, ry_, radius_;
    std::vector<Item> items_;
    int slots_;
    int selection_ = 0;
    int textHalfWidth_ = 0;
    bool focused_ = false;
};

/// The profiling overlay: fps and each stage's mean milliseconds over the
/// refresh window, formatted into fixed buffers (no allocation).
class Profiler final : public Widget {
public:
    static constexpr std::size_t kMaxStages = 12;
    static constexpr std::size_t kLineBytes = 40;

    Profiler(FontFace& face, int x, int y, double refreshS);
    void add(std::int64_t nowNs, std::span<const StageTime> stages);
    std::span<const std::array<char, kLineBytes>> lines() const {
        return {lines_.data(), lineCount_};
    }

    Argb32 color = argb(0xFF, 0xFF, 0xFF, 0x60);
    Argb32 background = argb(0xA0, 0x00, 0x00, 0x00);

    Rect bounds() override;
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "Profiler"; }

private:
    void refresh(std::int64_t nowNs);

    FontFace& face_;
    int x_, y_, width_;
    std::int64_t refreshNs_;
    std::int64_t windowStartNs_ = -1;
    long frames_ = 0;
    std::array<std::string_view, kMaxStages> names_{};
    std::array<std::int64_t, kMaxStages> sumNs_{};
    std::array<long, kMaxStages> counts_{};
    std::size_t stageCount_ = 0;
    std::array<std::array<char, kLineBytes>, kMaxStages + 1> lines_{};
    std::size_t lineCount_ = 0;
};

/// The scene graph's Text nodes: centred on their anchor, baseline on it.
class SceneTexts final : public Widget {
public:
    static constexpr std::size_t kMaxTexts = 32;
    static constexpr std::size_t kTextBytes = 64;

    explicit SceneTexts(Fonts& fonts) : fonts_(fonts) {}
    void set(std::span<const scene::SceneText> texts);

    Rect bounds() override;
    void draw(Layer& layer) override;
    std::string_view kind() const override { return "Text"; }

private:
    struct Entry {
        int x = 0, baseline = 0;
        FontFace* face = nullptr;
        Argb32 color = 0;
        std::array<char, kTextBytes> text{};
        std::size_t length = 0;
        std::string_view view() const { return {text.data(), length}; }
    };
    Fonts& fonts_;
    std::array<Entry, kMaxTexts> entries_{};
    std::size_t count_ = 0;
};

}  // namespace marq::gfx::ui
