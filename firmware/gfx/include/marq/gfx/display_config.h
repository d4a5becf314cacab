#pragma once
/// \file
/// The pipeline configuration's `compositor:` and `display:` sections, each
/// read from its table (keys, allowed names and docs of docs/config.md).

#include <filesystem>
#include <optional>
#include <string>

namespace marq::config {
template <typename S>
class Section;
}  // namespace marq::config

namespace marq::gfx {

/// `compositor:`: which backend draws, and where (CompositorConfig gets these).
struct CompositorSettings {
    /// Checked by createCompositor against the backends this build has
    /// (compositorBackends()), so a file naming one still loads elsewhere.
    std::string backend = "software";
    std::string device;           ///< kms: /dev/dri/cardN; empty = first connected display
    std::string planes = "auto";  ///< kms: auto (overlay plane when offered) or one
    bool enabled = true;          ///< false: tracking only
};

/// `display:`: what the widget layer adds to the picture.
struct DisplaySettings {
    bool profiling = false;  ///< fps and per-stage milliseconds drawn on the picture
    /// The widget layer's font; none: the UI file's or DejaVu Sans.
    std::optional<std::filesystem::path> font;
};

/// Built on first use; immutable after.
const config::Section<CompositorSettings>& compositorSection();
const config::Section<DisplaySettings>& displaySection();

}  // namespace marq::gfx
