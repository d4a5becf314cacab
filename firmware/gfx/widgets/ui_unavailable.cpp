// Built with MARQ_WITH_FREETYPE=OFF: the widget layer needs FreeType for
// every text it draws, so a Screen cannot be made; the error says how to
// get one.
#include "marq/base/error.h"
#include "marq/gfx/ui.h"

namespace marq::gfx::ui {
namespace {

[[noreturn]] void unavailable() {
    throw Error(
        "the widget layer (UI files, the profiling overlay) needs FreeType: this marq was built "
        "with MARQ_WITH_FREETYPE=OFF (install libfreetype-dev and reconfigure)");
}

}  // namespace

struct Screen::Impl {};

Screen::Screen(const ScreenOptions& /*options*/) { unavailable(); }
Screen::Screen(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) { unavailable(); }
std::unique_ptr<Screen> Screen::load(const std::filesystem::path& /*file*/,
                                     const ScreenOptions& /*options*/) {
    unavailable();
}
Screen::~Screen() = default;
// No Screen can exist, so nothing below is reachable; each says why anyway.
Rect Screen::layoutArea() const { unavailable(); }
void Screen::setText(std::string_view /*id*/, std::string_view /*text*/) { unavailable(); }
void Screen::setProgress(std::string_view /*id*/, double /*fraction*/) { unavailable(); }
void Screen::setVisible(std::string_view /*id*/, bool /*visible*/) { unavailable(); }
void Screen::setFocused(std::string_view /*id*/, bool /*focused*/) { unavailable(); }
std::string_view Screen::focusedId() const { unavailable(); }
std::span<const UiEvent> Screen::handleInput(std::span<const UiInput> /*inputs*/) { unavailable(); }
std::size_t Screen::droppedEvents() const { unavailable(); }
void Screen::rotateRing(std::string_view /*id*/, int /*steps*/) { unavailable(); }
int Screen::ringSelection(std::string_view /*id*/) const { unavailable(); }
std::string_view Screen::ringSelectedItem(std::string_view /*id*/) const { unavailable(); }
void Screen::showDialog(std::string_view /*name*/,
                        std::span<const std::pair<std::string_view, std::string_view>> /*values*/) {
    unavailable();
}
void Screen::closeDialog() { unavailable(); }
bool Screen::dialogOpen() const { unavailable(); }
void Screen::update(std::span<const Detection> /*detections*/) { unavailable(); }
void Screen::addProfile(std::int64_t /*nowNs*/, std::span<const StageTime> /*stages*/) {
    unavailable();
}
void Screen::setSceneTexts(std::span<const scene::SceneText> /*texts*/) { unavailable(); }
LayerView Screen::draw() { unavailable(); }
const Layer& Screen::layer() const { unavailable(); }
std::size_t Screen::lateGlyphs() const { unavailable(); }

}  // namespace marq::gfx::ui
