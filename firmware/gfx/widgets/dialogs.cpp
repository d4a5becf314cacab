// Dialogs: a layout's <Dialog> templates, built with the application's
// values when one opens and destroyed when it closes. One is open at a time
// and it is modal: keys reach its widgets only (Screen::Impl::scope), and
// the layout's focus waits under it (FocusNavigator).
#include <algorithm>
#include <string>

#include "marq/base/error.h"
#include "widgets/screen_impl.h"

namespace marq::gfx::ui {
namespace {

/// Every placeholder of `t` has a value and every value a placeholder;
/// errors name the template's line.
void checkValues(const Template& t, std::string_view name, Values values,
                 const std::filesystem::path& file) {
    const std::string where = file.string() + ":" + std::to_string(t.line);
    for (const std::string& p : t.placeholders) {
        const bool given =
            std::any_of(values.begin(), values.end(), [&](const auto& v) { return v.first == p; });
        if (!given) {
            throw Error(where + ": dialog \"" + std::string(name) + "\" needs a value for {" + p +
                        "}");
        }
    }
    for (const auto& [key, value] : values) {
        if (std::find(t.placeholders.begin(), t.placeholders.end(), key) == t.placeholders.end()) {
            throw Error(where + ": dialog \"" + std::string(name) + "\" has no placeholder {" +
                        std::string(key) + "}");
        }
    }
}

}  // namespace

void Screen::Impl::openDialog(std::string_view name, Values values) {
    const auto found = layout.templates.find(name);
    if (found == layout.templates.end()) {
        std::string known;
        for (const auto& [n, t] : layout.templates) known += (known.empty() ? "" : ", ") + n;
        throw Error("ui: no dialog template \"" + std::string(name) + "\" in the chosen layout" +
                    (known.empty() ? std::string(" (it has none)") : " (it has " + known + ")"));
    }
    // A template exists only in a loaded file.
    const Template& t = found->second;
    checkValues(t, name, values, file->path());
    closeDialog();
    dialog = file->instantiate(t, values, *fonts, layout.area, &layout.ids);
    openDialogName = found->first;
    rebuildOrder();
    focus.openDialog(markedFocus(dialog));
}

void Screen::Impl::closeDialog() {
    if (dialog.empty()) return;
    for (auto& w : dialog) {
        addDamage(w->drawn);
        if (!w->id.empty()) layout.ids.erase(w->id);
    }
    dialog.clear();
    openDialogName = {};
    rebuildOrder();
    focus.closeDialog();
}

void Screen::Impl::closeDialogByUser() {
    if (dialog.empty()) return;
    const std::string_view name = openDialogName;
    closeDialog();
    emit({UiEvent::Kind::Closed, name, {}, -1});
}

}  // namespace marq::gfx::ui
