// Focus navigation as a state machine (firmware/gfx/widgets/focus.h), over
// plain widgets that need no font: stepping in file order with wrap-around,
// skipping widgets that are hidden or take no focus, the marks following the
// focus, and a dialog's focus over the layout's, which waits unmarked and
// comes back at close.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "widgets/focus.h"

namespace marq::gfx::ui {
namespace {

/// A widget that draws nothing; `takes` says whether it takes the focus
/// (as a Button or Ring does) and setFocused counts the mark's changes.
class Plain final : public Widget {
public:
    explicit Plain(bool takes) : takes_(takes) {}
    Rect bounds() override { return {}; }
    void draw(Layer& /*layer*/) override {}
    std::string_view kind() const override { return "Plain"; }
    bool focusable() const override { return takes_; }
    void setFocused(bool focused) override {
        if (focused != focused_) ++changes;
        focused_ = focused;
    }
    bool focused() const override { return focused_; }

    int changes = 0;

private:
    bool takes_;
    bool focused_ = false;
};

using List = std::vector<std::unique_ptr<Widget>>;

/// takes: one flag per widget, in file order.
List widgets(std::initializer_list<bool> takes) {
    List list;
    for (const bool t : takes) list.push_back(std::make_unique<Plain>(t));
    return list;
}

Plain& at(const List& list, std::size_t i) { return static_cast<Plain&>(*list[i]); }

/// Which widgets show the focus mark, as flags.
std::vector<bool> marks(const List& list) {
    std::vector<bool> out;
    for (const auto& w : list) out.push_back(w->focused());
    return out;
}

TEST(UiFocus, StepsInFileOrderWrappingAndSkippingWhatTakesNoFocus) {
    const List list = widgets({false, true, false, true, true});
    at(list, 3).visible = false;  // hidden: skipped like a label
    FocusNavigator focus;
    focus.start(nullptr);
    EXPECT_EQ(focus.state(), FocusNavigator::State::Layout);
    EXPECT_EQ(focus.current(), nullptr);

    // Forwards from none: the first that takes it.
    focus.step(list, 1);
    EXPECT_EQ(focus.current(), list[1].get());
    focus.step(list, 1);
    EXPECT_EQ(focus.current(), list[4].get());
    // Past the last: round to the first.
    focus.step(list, 1);
    EXPECT_EQ(focus.current(), list[1].get());
    // Back past the first: round to the last.
    focus.step(list, -1);
    EXPECT_EQ(focus.current(), list[4].get());
    EXPECT_EQ(marks(list), (std::vector<bool>{false, false, false, false, true}));

    // Back from none: the last that takes it.
    FocusNavigator fresh;
    fresh.step(list, -1);
    EXPECT_EQ(fresh.current(), list[4].get());
    // Forwards from none when the first takes it: the first, not the second.
    const List all = widgets({true, true});
    FocusNavigator first;
    first.step(all, 1);
    EXPECT_EQ(first.current(), all[0].get());
}

TEST(UiFocus, NothingChangesWhenNothingTakesTheFocus) {
    const List none = widgets({false, false});
    const List empty;
    FocusNavigator focus;
    focus.step(none, 1);
    focus.step(empty, -1);
    EXPECT_EQ(focus.current(), nullptr);

    // A focus outside the scope stays where it is when the scope has none.
    const List layout = widgets({true});
    focus.moveTo(layout[0].get());
    focus.step(none, 1);
    EXPECT_EQ(focus.current(), layout[0].get());
}

TEST(UiFocus, TheMarkFollowsTheFocus) {
    const List list = widgets({true, true, true});
    FocusNavigator focus;
    focus.moveTo(list[2].get());
    EXPECT_EQ(marks(list), (std::vector<bool>{false, false, true}));
    focus.moveTo(list[0].get());
    EXPECT_EQ(marks(list), (std::vector<bool>{true, false, false}));
    // Moving to the focused one again touches nothing.
    const int before = at(list, 0).changes;
    focus.moveTo(list[0].get());
    EXPECT_EQ(at(list, 0).changes, before);
    focus.moveTo(nullptr);
    EXPECT_EQ(marks(list), (std::vector<bool>{false, false, false}));
    EXPECT_EQ(focus.current(), nullptr);
}

TEST(UiFocus, TheFirstMarkedWidgetHasTheFocusAndTheOthersLoseTheirMark) {
    const List list = widgets({false, true, true, true});
    list[2]->setFocused(true);
    list[3]->setFocused(true);
    EXPECT_EQ(markedFocus(list), list[2].get());
    EXPECT_EQ(marks(list), (std::vector<bool>{false, false, true, false}));
    const List unmarked = widgets({true, true});
    EXPECT_EQ(markedFocus(unmarked), nullptr);
}

TEST(UiFocus, ADialogsFocusIsOverTheLayoutsWhichComesBackAtClose) {
    const List layout = widgets({true, true});
    FocusNavigator focus;
    layout[1]->setFocused(true);
    focus.start(markedFocus(layout));
    ASSERT_EQ(focus.current(), layout[1].get());

    auto dialog = widgets({false, true});
    dialog[1]->setFocused(true);  // focused="true" in the template
    focus.openDialog(markedFocus(dialog));
    EXPECT_EQ(focus.state(), FocusNavigator::State::Dialog);
    EXPECT_EQ(focus.current(), dialog[1].get());
    EXPECT_EQ(focus.waiting(), layout[1].get());
    EXPECT_EQ(marks(layout), (std::vector<bool>{false, false}));  // waits unmarked

    // Steps stay in the dialog's scope.
    focus.step(dialog, 1);
    EXPECT_EQ(focus.current(), dialog[1].get());

    // Closing touches none of the dialog's widgets: they are gone first.
    dialog.clear();
    focus.closeDialog();
    EXPECT_EQ(focus.state(), FocusNavigator::State::Layout);
    EXPECT_EQ(focus.current(), layout[1].get());
    EXPECT_EQ(focus.waiting(), nullptr);
    EXPECT_EQ(marks(layout), (std::vector<bool>{false, true}));

    // Closing without a dialog changes nothing.
    focus.closeDialog();
    EXPECT_EQ(focus.current(), layout[1].get());
}

TEST(UiFocus, ADialogOverAnOpenOneClosesItFirst) {
    const List layout = widgets({true});
    FocusNavigator focus;
    focus.moveTo(layout[0].get());
    const List first = widgets({true});
    focus.openDialog(nullptr);  // a dialog with nothing marked
    EXPECT_EQ(focus.current(), nullptr);
    focus.step(first, 1);
    EXPECT_EQ(focus.current(), first[0].get());

    const List second = widgets({true});
    focus.openDialog(second[0].get());
    EXPECT_EQ(focus.current(), second[0].get());
    // The layout's focus waits, not the first dialog's.
    EXPECT_EQ(focus.waiting(), layout[0].get());
    focus.closeDialog();
    EXPECT_EQ(focus.current(), layout[0].get());
    EXPECT_TRUE(layout[0]->focused());
}

TEST(UiFocus, ALayoutWithoutFocusGetsNoneBackFromADialog) {
    const List layout = widgets({true});
    FocusNavigator focus;
    focus.start(nullptr);
    const List dialog = widgets({true});
    focus.openDialog(dialog[0].get());
    focus.closeDialog();
    EXPECT_EQ(focus.current(), nullptr);
    EXPECT_FALSE(layout[0]->focused());
}

}  // namespace
}  // namespace marq::gfx::ui
