// UI files of the widget layer (gfx/widgets, docs/widgets.md): layouts,
// widgets and their attributes, with the default font.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/gfx/ui.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("ui.xml", marq::fuzz::asText(data, size));
    marq::gfx::ui::ScreenOptions options;
    options.width = 160;
    options.height = 120;
    try {
        (void)marq::gfx::ui::Screen::load(file, options);
    } catch (const marq::Error&) {
    }
    return 0;
}
