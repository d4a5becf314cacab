#pragma once
/// \file
/// The UI file reader (docs/widgets.md): a <Ui> of <Layout>s, each a list
/// of widgets, dialog templates and the profiler's place, read through the
/// room's attribute reader (xml/reader.h) so every mistake is marq::Error
/// "FILE:LINE: reason". Every layout is built at load, so a mistake in one
/// meant for another screen shows too; the one fitting the output is kept.
/// The reader lives as long as its Screen: dialog templates point into its
/// document and are built again at each opening. Not thread-safe; it
/// allocates (load and dialog opening, never per frame).

#include <filesystem>
#include <map>
#include <memory>
#include <pugixml.hpp>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "marq/gfx/ui.h"
#include "widgets/widgets.h"
#include "xml/reader.h"

namespace marq::gfx::ui {

/// Values for a template's {placeholders}: name, text.
using Values = std::span<const std::pair<std::string_view, std::string_view>>;
/// Widgets by id; the ids are views of the file's (Widget::id).
using IdMap = std::map<std::string, Widget*, std::less<>>;

/// A <Dialog> of the chosen layout, built when it opens.
struct Template {
    pugi::xml_node node;
    int line = 0;
    std::vector<std::string> placeholders;  ///< {names} of its texts, in order
};

/// The chosen layout, built.
struct UiLayout {
    /// Where the layout lies on the output (centred when smaller).
    Rect area;
    std::vector<std::unique_ptr<Widget>> widgets;  ///< in file order (drawing order)
    std::vector<MarkerFrame*> frames;              ///< the MarkerFrames among `widgets`
    IdMap ids;
    std::map<std::string, Template, std::less<>> templates;
    /// The profiler's text: top left on the output and size (0: the
    /// Screen's default); <Profiler x= y= size=> places it.
    int profilerX = 4, profilerY = 4, profilerSize = 0;
};

class UiFile {
public:
    /// Reads and parses `file` and checks its root element <Ui font=...>.
    /// Throws marq::Error "FILE:LINE: reason" (FILE: reason when it cannot
    /// be read).
    explicit UiFile(const std::filesystem::path& file);

    const std::filesystem::path& path() const { return xml_.file(); }

    /// The fonts: `override` when set, else the file's font="..." (relative
    /// to the file; a missing one fails at the <Ui> line), else kDefaultFont.
    std::unique_ptr<Fonts> openFonts(const std::filesystem::path& override) const;

    /// Builds every layout and keeps the one chooseLayout picks for a
    /// width x height output. `fonts` must outlive the widgets.
    UiLayout build(Fonts& fonts, int width, int height);

    /// A dialog's widgets: its panel, then its children at the panel's
    /// origin, with `values` in their {placeholders}. Ids go into `ids`
    /// when given (a second one fails at its line).
    std::vector<std::unique_ptr<Widget>> instantiate(const Template& dialog, Values values,
                                                     Fonts& fonts, Rect area, IdMap* ids);

private:
    /// What building one layout needs besides the element.
    struct BuildContext {
        Fonts& fonts;
        Rect area;
        UiLayout* keep;  ///< the chosen layout; null: built only to check it
    };

    void buildLayout(const pugi::xml_node& layout, const BuildContext& build);
    void addTemplate(const pugi::xml_node& dialog, const BuildContext& build);
    void placeProfiler(const pugi::xml_node& profiler, const BuildContext& build);
    /// One widget element at origin (ox, oy); `frames` collects MarkerFrames
    /// (null inside a dialog, which holds none).
    std::unique_ptr<Widget> widget(const pugi::xml_node& node, Fonts& fonts, Rect area, int ox,
                                   int oy, Values values, std::vector<MarkerFrame*>* frames);
    std::unique_ptr<Widget> panel(const pugi::xml_node& node, int ox, int oy) const;
    std::unique_ptr<Widget> label(const pugi::xml_node& node, Fonts& fonts, int ox, int oy,
                                  Values values) const;
    std::unique_ptr<Widget> button(const pugi::xml_node& node, Fonts& fonts, int ox, int oy,
                                   Values values) const;
    std::unique_ptr<Widget> progress(const pugi::xml_node& node, int ox, int oy) const;
    std::unique_ptr<Widget> imageWidget(const pugi::xml_node& node, int ox, int oy);
    std::unique_ptr<MarkerFrame> markerFrame(const pugi::xml_node& node, Rect area) const;
    std::unique_ptr<Widget> ring(const pugi::xml_node& node, Fonts& fonts, int ox, int oy);

    FontFace& face(const pugi::xml_node& node, Fonts& fonts, int fallback) const;
    std::shared_ptr<const Image> image(const pugi::xml_node& node, const char* name);
    Rect rect(const pugi::xml_node& node, int ox, int oy) const;
    std::string text(const pugi::xml_node& node, Values values) const;
    std::vector<ButtonAction> actionsOf(const pugi::xml_node& node) const;
    ButtonAction action(const pugi::xml_node& node, std::string_view word) const;
    UiKey keyBinding(const pugi::xml_node& node) const;
    /// Every button's targets in one layout, once all its ids and dialogs
    /// are known.
    void checkActions(const pugi::xml_node& layout) const;
    void checkAction(const pugi::xml_node& button, const ButtonAction& action,
                     const pugi::xml_node* dialog, std::span<const std::string_view> known,
                     const std::map<std::string_view, pugi::xml_node>& dialogs) const;
    void registerId(Widget& widget, const pugi::xml_node& node, IdMap& ids) const;

    xml::Reader xml_;
    /// Decoded once per file name: rings and dialogs show the same images.
    std::map<std::string, std::shared_ptr<const Image>> images_;
};

}  // namespace marq::gfx::ui
