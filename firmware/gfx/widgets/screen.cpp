// The Screen: loading (through the UI file reader), drawing what changed,
// and input. Its parts are listed in widgets/screen_impl.h.
#include <algorithm>
#include <array>
#include <string>

#include "marq/base/error.h"
#include "marq/gfx/ui.h"
#include "widgets/screen_impl.h"

namespace marq::gfx::ui {
namespace {

constexpr int kMaxFontSize = 256;

}  // namespace

Screen::Impl::Impl(const ScreenOptions& o) : options(o), layer(o.width, o.height) {
    layout.area = {0, 0, o.width, o.height};
    order.reserve(256);
}

// ---- loading ---------------------------------------------------------------

void Screen::Impl::load(const std::filesystem::path& path) {
    file = std::make_unique<UiFile>(path);
    fonts = file->openFonts(options.font);
    layout = file->build(*fonts, options.width, options.height);
}

void Screen::Impl::finishSetup() {
    if (!fonts)
        fonts = std::make_unique<Fonts>(
            options.font.empty() ? std::filesystem::path(std::string(kDefaultFont)) : options.font);
    sceneTexts = std::make_unique<SceneTexts>(*fonts);
    if (options.profiling) {
        const int size = layout.profilerSize > 0 ? layout.profilerSize
                                                 : std::clamp(options.height / 30, 9, kMaxFontSize);
        profiler = std::make_unique<Profiler>(fonts->at(size), layout.profilerX, layout.profilerY,
                                              options.profilingRefreshS);
    }
    rebuildOrder();
    focus.start(markedFocus(layout.widgets));
}

// ---- drawing ---------------------------------------------------------------

void Screen::Impl::rebuildOrder() {
    order.clear();
    order.push_back(sceneTexts.get());
    for (auto& w : layout.widgets) order.push_back(w.get());
    for (auto& w : dialog) order.push_back(w.get());
    if (profiler) order.push_back(profiler.get());
}

void Screen::Impl::addDamage(const Rect& rect) {
    const Rect r = rect.intersected({0, 0, options.width, options.height});
    if (r.empty()) return;
    if (damageCount == kMaxDamage) {
        for (std::size_t i = 1; i < damageCount; ++i) damage[0] = damage[0].united(damage[i]);
        damage[0] = damage[0].united(r);
        damageCount = 1;
        return;
    }
    damage[damageCount++] = r;
}

LayerView Screen::Impl::draw() {
    const Rect screen{0, 0, options.width, options.height};
    for (Widget* w : order) {
        if (!w->dirty) continue;
        addDamage(w->drawn);
        w->drawn = w->visible ? w->bounds().intersected(screen) : Rect{};
        addDamage(w->drawn);
        w->dirty = false;
    }
    for (std::size_t i = 0; i < damageCount; ++i) {
        const Rect& d = damage[i];
        layer.setClip(d);
        layer.clear(d);
        for (Widget* w : order) {
            if (w->visible && w->drawn.intersects(d)) w->draw(layer);
        }
    }
    damageCount = 0;
    layer.resetClip();
    return layer.takeView();
}

// ---- input -----------------------------------------------------------------

const std::vector<std::unique_ptr<Widget>>& Screen::Impl::scope() const {
    return dialog.empty() ? layout.widgets : dialog;
}

Ring* Screen::Impl::ringForTurns() const {
    if (auto* ring = dynamic_cast<Ring*>(focus.current()); ring != nullptr && ring->visible) {
        return ring;
    }
    for (const auto& w : scope()) {
        auto* ring = dynamic_cast<Ring*>(w.get());
        if (ring != nullptr && ring->visible) return ring;
    }
    return nullptr;
}

void Screen::Impl::emit(const UiEvent& event) {
    if (eventCount == events.size()) {
        ++droppedEvents;
        return;
    }
    events[eventCount++] = event;
}

void Screen::Impl::activate(Widget* w) {
    if (w == nullptr || !w->visible) return;
    if (auto* ring = dynamic_cast<Ring*>(w)) {
        if (const Ring::Item* item = ring->item(ring->selection())) {
            emit({UiEvent::Kind::Picked, ring->fileId, item->fileName, ring->selection()});
        }
        return;
    }
    auto* button = dynamic_cast<Button*>(w);
    if (button == nullptr) return;
    // Copied: `close` or `dialog:` destroys a dialog's button mid-list.
    std::array<ButtonAction, Button::kMaxActions> actions{};
    const std::span<const ButtonAction> list = button->actions();
    std::copy(list.begin(), list.end(), actions.begin());
    const std::string_view buttonId = button->fileId;
    for (std::size_t i = 0; i < list.size(); ++i) {
        const ButtonAction& a = actions[i];
        switch (a.op) {
            case ButtonAction::Op::App:
                emit({UiEvent::Kind::Action, buttonId, a.target, -1});
                break;
            case ButtonAction::Op::OpenDialog: openDialog(a.target, {}); break;
            case ButtonAction::Op::Close: closeDialogByUser(); break;
            case ButtonAction::Op::Show:
            case ButtonAction::Op::Hide:
            case ButtonAction::Op::Toggle: {
                // Checked at load; a dialog's ids are gone once an earlier
                // action closed it.
                const auto found = layout.ids.find(a.target);
                if (found == layout.ids.end()) break;
                Widget& target = *found->second;
                const bool visible = a.op == ButtonAction::Op::Toggle
                                         ? !target.visible
                                         : a.op == ButtonAction::Op::Show;
                setVisible(target, visible);
                break;
            }
        }
    }
}

void Screen::Impl::setVisible(Widget& w, bool visible) {
    if (w.visible == visible) return;
    w.visible = visible;
    w.dirty = true;
}

bool Screen::Impl::tap(int x, int y) {
    const auto& list = scope();
    for (auto it = list.rbegin(); it != list.rend(); ++it) {
        Widget* w = it->get();
        if (!takesFocus(*w)) continue;
        if (auto* ring = dynamic_cast<Ring*>(w)) {
            const int slot = ring->slotAt(static_cast<float>(x), static_cast<float>(y));
            if (slot < 0) continue;
            ring->rotate(slot - ring->selection());
            focus.moveTo(ring);
            activate(ring);
            return true;
        }
        const Rect r = w->bounds();
        if (x >= r.x && x < r.right() && y >= r.y && y < r.bottom()) {
            focus.moveTo(w);
            activate(w);
            return true;
        }
    }
    return false;
}

void Screen::Impl::handle(const UiInput& in) {
    switch (in.key) {
        case UiKey::Up: focus.step(scope(), -1); return;
        case UiKey::Down: focus.step(scope(), 1); return;
        case UiKey::Left:
        case UiKey::Right: {
            const int step = in.key == UiKey::Right ? 1 : -1;
            if (Ring* ring = ringForTurns()) {
                ring->rotate(step);
            } else {
                focus.step(scope(), step);
            }
            return;
        }
        case UiKey::Tap:
            if (!in.repeat) tap(in.x, in.y);
            return;
        default: break;
    }
    // Activations: a held key fires once.
    if (in.repeat) return;
    for (const auto& w : scope()) {
        auto* button = dynamic_cast<Button*>(w.get());
        if (button != nullptr && button->visible && button->key == in.key) {
            focus.moveTo(button);
            activate(button);
            return;
        }
    }
    if (in.key == UiKey::Select || in.key == UiKey::Confirm) {
        activate(focus.current());
    } else if (in.key == UiKey::Cancel) {
        closeDialogByUser();
    }
}

Widget& Screen::Impl::find(std::string_view id, std::string_view wanted) const {
    const auto found = layout.ids.find(id);
    if (found == layout.ids.end()) {
        throw Error("ui: no widget with id \"" + std::string(id) + "\"" +
                    (file ? " in " + file->path().string() : ""));
    }
    if (!wanted.empty() && found->second->kind() != wanted) {
        throw Error("ui: widget \"" + std::string(id) + "\" is a " +
                    std::string(found->second->kind()) + ", not a " + std::string(wanted));
    }
    return *found->second;
}

// ---- Screen ----------------------------------------------------------------

Screen::Screen(const ScreenOptions& options) : impl_(std::make_unique<Impl>(options)) {
    impl_->finishSetup();
}

Screen::Screen(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::unique_ptr<Screen> Screen::load(const std::filesystem::path& file,
                                     const ScreenOptions& options) {
    auto impl = std::make_unique<Impl>(options);
    impl->load(file);
    impl->finishSetup();
    return std::unique_ptr<Screen>(new Screen(std::move(impl)));
}

Screen::~Screen() = default;

Rect Screen::layoutArea() const { return impl_->layout.area; }

void Screen::setText(std::string_view id, std::string_view text) {
    Widget& w = impl_->find(id, "");
    if (auto* label = dynamic_cast<Label*>(&w)) {
        label->setText(text);
    } else if (auto* button = dynamic_cast<Button*>(&w)) {
        button->setText(text);
    } else {
        throw Error("ui: widget \"" + std::string(id) + "\" is a " + std::string(w.kind()) +
                    ", which has no text");
    }
}

void Screen::setProgress(std::string_view id, double fraction) {
    static_cast<ProgressBar&>(impl_->find(id, "Progress")).setValue(fraction);
}

void Screen::setVisible(std::string_view id, bool visible) {
    impl_->setVisible(impl_->find(id, ""), visible);
}

void Screen::setFocused(std::string_view id, bool focused) {
    Impl& s = *impl_;
    Widget& w = s.find(id, "");
    if (!w.focusable()) {
        throw Error("ui: widget \"" + std::string(id) + "\" is a " + std::string(w.kind()) +
                    ", which cannot take the focus (a Button or Ring can)");
    }
    if (focused) {
        s.focus.moveTo(&w);
    } else if (s.focus.current() == &w) {
        s.focus.moveTo(nullptr);
    }
}

std::string_view Screen::focusedId() const {
    const Widget* focused = impl_->focus.current();
    return focused != nullptr ? focused->fileId : std::string_view();
}

std::span<const UiEvent> Screen::handleInput(std::span<const UiInput> inputs) {
    Impl& s = *impl_;
    s.eventCount = 0;
    for (const UiInput& in : inputs) s.handle(in);
    return {s.events.data(), s.eventCount};
}

std::size_t Screen::droppedEvents() const { return impl_->droppedEvents; }

void Screen::rotateRing(std::string_view id, int steps) {
    static_cast<Ring&>(impl_->find(id, "Ring")).rotate(steps);
}

int Screen::ringSelection(std::string_view id) const {
    return static_cast<Ring&>(impl_->find(id, "Ring")).selection();
}

std::string_view Screen::ringSelectedItem(std::string_view id) const {
    return static_cast<Ring&>(impl_->find(id, "Ring")).selectedText();
}

void Screen::showDialog(std::string_view name, Values values) { impl_->openDialog(name, values); }

void Screen::closeDialog() { impl_->closeDialog(); }

bool Screen::dialogOpen() const { return !impl_->dialog.empty(); }

void Screen::update(std::span<const Detection> detections) {
    for (MarkerFrame* frame : impl_->layout.frames) frame->update(detections);
}

void Screen::addProfile(std::int64_t nowNs, std::span<const StageTime> stages) {
    if (impl_->profiler) impl_->profiler->add(nowNs, stages);
}

void Screen::setSceneTexts(std::span<const scene::SceneText> texts) {
    impl_->sceneTexts->set(texts);
}

LayerView Screen::draw() { return impl_->draw(); }

const Layer& Screen::layer() const { return impl_->layer; }

std::size_t Screen::lateGlyphs() const { return impl_->fonts->lateGlyphs(); }

}  // namespace marq::gfx::ui
