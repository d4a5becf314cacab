#include "marq/gfx/display_config.h"

#include "marq/base/config_table.h"

namespace marq::gfx {

const config::Section<CompositorSettings>& compositorSection() {
    using K = config::Keys<CompositorSettings>;
    static const config::Section<CompositorSettings> section(
        "compositor", "Drawing the picture: video, scene and overlay (docs/gfx.md).",
        {K::text("backend", &CompositorSettings::backend,
                 "software, kms, egl or egl-kms, as built (`marq --version` lists them)."),
         K::text("device", &CompositorSettings::device,
                 "kms, egl-kms: the DRM device; none: the first card with a connected display."),
         K::choice("planes", &CompositorSettings::planes,
                   {{"auto", std::string("auto")}, {"one", std::string("one")}},
                   "kms: auto puts video and scene on two planes when the display has an "
                   "overlay plane; one draws everything into the primary plane."),
         K::boolean("enabled", &CompositorSettings::enabled, "false: tracking only.")});
    return section;
}

const config::Section<DisplaySettings>& displaySection() {
    using K = config::Keys<DisplaySettings>;
    static const config::Section<DisplaySettings> section(
        "display", "What the widget layer adds to the picture (docs/widgets.md).",
        {K::boolean("profiling", &DisplaySettings::profiling,
                    "fps and per-stage milliseconds drawn on the picture."),
         K::path("font", &DisplaySettings::font,
                 "The widget font; none: the UI file's, else DejaVu Sans.")});
    return section;
}

}  // namespace marq::gfx
