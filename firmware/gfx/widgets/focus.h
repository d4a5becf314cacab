#pragma once
/// \file
/// Focus navigation of the widget layer (docs/widgets.md, "Input"): one
/// focus, on a widget that takes it (Widget::focusable: a Button or a
/// Ring), as a state machine of two states:
///
///     Layout   no dialog is open; current() is the layout's focus or none
///     Dialog   a dialog is open (it is modal); current() is the dialog's
///              focus or none, and the layout's focus waits, unmarked, to
///              come back when the dialog closes
///
///     Layout --openDialog(marked)--> Dialog --closeDialog()--> Layout
///     Dialog --openDialog(marked)--> Dialog   (the open one closes first)
///
/// step() and moveTo() move the focus within a state. The widget on which
/// the focus is shows it (Widget::setFocused), except the waiting one.
/// Borrows the widgets: the caller keeps them alive while they have or wait
/// for the focus, and calls closeDialog() as soon as a dialog's widgets are
/// gone (it touches none of them). One thread; allocates nothing.

#include <cstdint>
#include <memory>
#include <span>

#include "widgets/widgets.h"

namespace marq::gfx::ui {

/// Whether the focus can go to `w` now: a visible widget that takes it.
bool takesFocus(const Widget& w);

/// The first widget of `list` marked focused (focused="true" in the file),
/// none if no one is; the others lose their mark (there is one focus).
Widget* markedFocus(std::span<const std::unique_ptr<Widget>> list);

class FocusNavigator {
public:
    enum class State : std::uint8_t { Layout, Dialog };

    State state() const { return state_; }
    Widget* current() const { return current_; }
    /// Dialog: the layout's focus, back at closeDialog(); Layout: none.
    Widget* waiting() const { return waiting_; }

    /// The layout is built: `marked` (already showing its mark) has the focus.
    void start(Widget* marked);
    /// The focus goes to `w` (none: nobody has it); the old one's mark goes.
    void moveTo(Widget* w);
    /// Up/Down (and Left/Right without a ring): the next widget of `scope`
    /// that takes the focus, wrapping around; direction +1 forwards, -1
    /// back. From none (or a widget outside `scope`) it starts at the first
    /// (+1) or the last (-1). Nothing changes when none takes it.
    void step(std::span<const std::unique_ptr<Widget>> scope, int direction);
    /// A dialog opens: the layout's focus waits unmarked and `marked` (the
    /// dialog's, already showing its mark, or none) has the focus. Over an
    /// open dialog, that one closes first (closeDialog()).
    void openDialog(Widget* marked);
    /// The dialog closed: its focus is gone with its widgets, and the
    /// layout's comes back with its mark. Nothing happens in Layout.
    void closeDialog();

private:
    State state_ = State::Layout;
    Widget* current_ = nullptr;
    Widget* waiting_ = nullptr;
};

}  // namespace marq::gfx::ui
