#pragma once
/// \file
/// What a Screen (marq/gfx/ui.h) is made of. Its parts, each in its own
/// file:
///   - the UI file reader, which builds the widgets (widgets/ui_file.h);
///   - focus navigation (widgets/focus.h);
///   - dialogs, opened from the reader's templates (widgets/dialogs.cpp);
///   - drawing with damage rectangles, and input (widgets/screen.cpp).
/// One thread, as Screen. Drawing and input allocate nothing; loading and
/// opening a dialog do.

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string_view>
#include <vector>

#include "marq/gfx/ui.h"
#include "widgets/focus.h"
#include "widgets/ui_file.h"
#include "widgets/widgets.h"

namespace marq::gfx::ui {

struct Screen::Impl {
    /// Damage rectangles per frame; more are merged into one.
    static constexpr std::size_t kMaxDamage = 32;

    explicit Impl(const ScreenOptions& o);

    // ---- loading (screen.cpp) ----
    void load(const std::filesystem::path& path);
    /// Fonts (unless a file gave them), scene texts, profiler, focus.
    void finishSetup();

    // ---- drawing (screen.cpp) ----
    void rebuildOrder();
    void addDamage(const Rect& rect);
    LayerView draw();

    // ---- input (screen.cpp) ----
    /// The widgets keys reach: an open dialog's (it is modal), else the layout's.
    const std::vector<std::unique_ptr<Widget>>& scope() const;
    /// Left and right turn the focused ring, else the first one in scope.
    Ring* ringForTurns() const;
    void handle(const UiInput& in);
    bool tap(int x, int y);
    void activate(Widget* w);
    void emit(const UiEvent& event);
    void setVisible(Widget& w, bool visible);

    // ---- dialogs (dialogs.cpp) ----
    void openDialog(std::string_view name, Values values);
    void closeDialog();
    /// Cancel or a `close` action: closes and reports it (UiEvent::Closed).
    void closeDialogByUser();

    /// The widget with `id`, checked to be a `wanted` kind (empty: any).
    Widget& find(std::string_view id, std::string_view wanted) const;

    ScreenOptions options;
    std::unique_ptr<UiFile> file;  ///< null: no UI file
    std::unique_ptr<Fonts> fonts;
    Layer layer;
    UiLayout layout;                              ///< area: the whole output without a file
    std::vector<std::unique_ptr<Widget>> dialog;  ///< the open one's; empty: none
    std::string_view openDialogName;              ///< a key of layout.templates
    std::unique_ptr<Profiler> profiler;
    std::unique_ptr<SceneTexts> sceneTexts;
    std::vector<Widget*> order;  ///< drawing order: scene texts, layout, dialog, profiler
    std::array<Rect, kMaxDamage> damage{};
    std::size_t damageCount = 0;
    FocusNavigator focus;
    std::array<UiEvent, Screen::kMaxEvents> events{};
    std::size_t eventCount = 0;
    std::size_t droppedEvents = 0;
};

}  // namespace marq::gfx::ui
