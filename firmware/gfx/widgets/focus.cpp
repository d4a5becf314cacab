#include "widgets/focus.h"

namespace marq::gfx::ui {
namespace {

void showFocus(Widget* w, bool on) {
    if (w != nullptr) w->setFocused(on);
}

}  // namespace

bool takesFocus(const Widget& w) { return w.visible && w.focusable(); }

Widget* markedFocus(std::span<const std::unique_ptr<Widget>> list) {
    Widget* marked = nullptr;
    for (const auto& w : list) {
        if (!w->focusable() || !w->focused()) continue;
        if (marked == nullptr) {
            marked = w.get();
        } else {
            w->setFocused(false);
        }
    }
    return marked;
}

void FocusNavigator::start(Widget* marked) {
    state_ = State::Layout;
    current_ = marked;
    waiting_ = nullptr;
}

void FocusNavigator::moveTo(Widget* w) {
    if (w == current_) return;
    showFocus(current_, false);
    current_ = w;
    showFocus(current_, true);
}

void FocusNavigator::step(std::span<const std::unique_ptr<Widget>> scope, int direction) {
    const int n = static_cast<int>(scope.size());
    // One before the first (forwards) or one after the last (back) when the
    // focus is not in the scope.
    int at = direction > 0 ? -1 : n;
    for (int i = 0; i < n; ++i) {
        if (scope[static_cast<std::size_t>(i)].get() == current_) at = i;
    }
    for (int k = 1; k <= n; ++k) {
        const int i = (((at + direction * k) % n) + n) % n;
        Widget* w = scope[static_cast<std::size_t>(i)].get();
        if (takesFocus(*w)) {
            moveTo(w);
            return;
        }
    }
}

void FocusNavigator::openDialog(Widget* marked) {
    if (state_ == State::Dialog) closeDialog();
    waiting_ = current_;
    showFocus(waiting_, false);
    current_ = marked;
    state_ = State::Dialog;
}

void FocusNavigator::closeDialog() {
    if (state_ != State::Dialog) return;
    current_ = waiting_;
    waiting_ = nullptr;
    showFocus(current_, true);
    state_ = State::Layout;
}

}  // namespace marq::gfx::ui
