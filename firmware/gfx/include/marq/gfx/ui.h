#pragma once
/// \file
/// The 2D widget layer for handheld UIs (docs/widgets.md): FreeType text,
/// PNG images, buttons, progress bars, the red "marker seen" frame and the
/// ring inventory of the thesis' museum client (chapter 7.4), dialogs filled
/// from templates, one layout per screen size chosen at start-up, and the
/// profiling overlay. Widgets draw on the CPU into a premultiplied ARGB
/// Layer; Compositor::drawLayer blends it over video and 3D in every
/// backend. Only what changed is redrawn; drawing a frame allocates nothing
/// once the UI is loaded (glyphs are cached at load).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <utility>

#include "marq/base/detection.h"
#include "marq/base/ui_key.h"
#include "marq/gfx/canvas.h"
#include "marq/gfx/scene_graph.h"

namespace marq::gfx::ui {

/// Debian's fonts-dejavu-core; a UI file's `font` or the configuration's
/// display.font names another.
inline constexpr std::string_view kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct LayoutSize {
    int width = 0;
    int height = 0;
};

/// The layout for a width x height output: one of exactly that size; else
/// the largest (by area) that fits inside the output, centred on it; ties go
/// to the first in the file. None when every layout is larger than the output.
std::optional<std::size_t> chooseLayout(std::span<const LayoutSize> layouts, int width, int height);

/// One stage's duration in a frame, for the profiling overlay.
struct StageTime {
    std::string_view name;  ///< must outlive the Screen (a literal)
    std::int64_t ns = 0;
};

/// What a key or a touch asks of the UI (marq/base/ui_key.h). firmware/app
/// maps the board's keys (hal's key map) onto these; the UI never sees evdev codes.
using UiKey = ::marq::UiKey;
/// "up", "digit7", ... (the names UI files bind buttons with).
using ::marq::uiKeyName;

struct UiInput {
    UiKey key = UiKey::Select;
    /// An autorepeat of a held key: moves and turns repeat, activations do not.
    bool repeat = false;
    /// Tap: output pixels.
    int x = 0;
    int y = 0;
};

/// What the player did that the application acts on (thesis 6.1: the
/// client tells the game "the user pressed a button in a dialog").
struct UiEvent {
    enum class Kind : std::uint8_t {
        Action,  ///< a button's application action (`action="name"`)
        Picked,  ///< a ring's item was picked
        Closed,  ///< a dialog was closed by the Cancel key or a `close` action
    };
    Kind kind = Kind::Action;
    /// Action: the button's id; Picked: the ring's id; Closed: the dialog's name.
    std::string_view widget;
    /// Action: the action's name; Picked: the item's text (or image file).
    std::string_view name;
    int item = -1;  ///< Picked: the item's index
};

struct ScreenOptions {
    int width = 0;  ///< the output (picture) size
    int height = 0;
    /// Overrides the UI file's font; empty: the file's, else kDefaultFont.
    std::filesystem::path font;
    /// Draw the profiling overlay (fps, per-stage milliseconds).
    bool profiling = false;
    /// How often the overlay's numbers change (means over that window).
    double profilingRefreshS = 0.5;
};

class Screen {
public:
    /// No UI file: the profiling overlay and scene texts only.
    explicit Screen(const ScreenOptions& options);
    /// Loads a UI file and picks its layout for the output size. Throws
    /// marq::Error "FILE:LINE: reason" for a bad file, naming the font path
    /// when the font is missing.
    static std::unique_ptr<Screen> load(const std::filesystem::path& file,
                                        const ScreenOptions& options);
    ~Screen();
    Screen(const Screen&) = delete;
    Screen& operator=(const Screen&) = delete;

    /// The chosen layout's size and where it lies on the output.
    Rect layoutArea() const;

    // Content, by widget id. Unknown ids and wrong widget types throw
    // marq::Error. Texts up to 255 bytes are set without allocating.
    void setText(std::string_view id, std::string_view text);
    void setProgress(std::string_view id, double fraction);  ///< clamped to [0, 1]
    void setVisible(std::string_view id, bool visible);
    /// Moves the one focus to a Button or Ring (false: clears it if there).
    void setFocused(std::string_view id, bool focused);
    /// The focused widget's id; empty when nothing (or an unnamed one) has it.
    std::string_view focusedId() const;
    /// Turns a ring by whole slots (positive: the next item comes to the front).
    void rotateRing(std::string_view id, int steps);
    int ringSelection(std::string_view id) const;
    std::string_view ringSelectedItem(std::string_view id) const;

    /// Opens a dialog from its template, replacing each {placeholder} with
    /// its value; every placeholder needs a value and every value a
    /// placeholder (marq::Error naming the template's line otherwise). The
    /// dialog's widgets take part in the id lookups until closeDialog().
    void showDialog(std::string_view name,
                    std::span<const std::pair<std::string_view, std::string_view>> values);
    void closeDialog();
    bool dialogOpen() const;

    /// Per frame: this frame's keys and taps, in order (docs/widgets.md,
    /// "Input"). Moves the focus, turns rings, activates buttons (their
    /// built-in actions run here). Returns what the application should act
    /// on, valid until the next call (views into the UI file; at most
    /// kMaxEvents, later ones are counted in droppedEvents()). Allocates
    /// nothing unless an action opens a dialog.
    std::span<const UiEvent> handleInput(std::span<const UiInput> inputs);
    static constexpr std::size_t kMaxEvents = 16;
    std::size_t droppedEvents() const;

    /// Per frame: the marker frames follow the detections.
    void update(std::span<const Detection> detections);
    /// Per frame: one frame's stage durations at time nowNs (monotonic);
    /// the overlay shows the means over the refresh window.
    void addProfile(std::int64_t nowNs, std::span<const StageTime> stages);
    /// Per frame: the scene graph's Text nodes (at most 32 are drawn).
    void setSceneTexts(std::span<const scene::SceneText> texts);

    /// Redraws what changed and hands the layer to the compositor.
    LayerView draw();
    const Layer& layer() const;
    /// Glyphs rendered after load (text with characters the UI file never
    /// showed); each one allocated.
    std::size_t lateGlyphs() const;

    struct Impl;

private:
    explicit Screen(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace marq::gfx::ui
