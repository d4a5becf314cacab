#include "widgets/ui_file.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <optional>
#include <sstream>

#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::gfx::ui {
namespace {

constexpr int kMaxCoordinate = 16384;
constexpr int kMaxFontSize = 256;

using xml::joinNames;

std::string readUiFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error::inFile(path, "cannot open the UI file");
    std::ostringstream content;
    content << in.rdbuf();
    return content.str();
}

/// Placeholder names ({name}) in a text, in order.
std::vector<std::string> placeholdersIn(std::string_view text) {
    std::vector<std::string> names;
    for (std::size_t open = text.find('{'); open != std::string_view::npos;
         open = text.find('{', open + 1)) {
        const std::size_t close = text.find('}', open);
        if (close == std::string_view::npos) break;
        names.emplace_back(text.substr(open + 1, close - open - 1));
    }
    return names;
}

std::string fillPlaceholders(std::string_view text, Values values) {
    std::string out;
    std::size_t pos = 0;
    while (pos < text.size()) {
        const std::size_t open = text.find('{', pos);
        const std::size_t close = open == std::string_view::npos ? open : text.find('}', open);
        if (close == std::string_view::npos) break;
        out += text.substr(pos, open - pos);
        const std::string_view name = text.substr(open + 1, close - open - 1);
        for (const auto& [key, value] : values) {
            if (key == name) out += value;
        }
        pos = close + 1;
    }
    if (pos < text.size()) out += text.substr(pos);
    return out;
}

Rect centred(const LayoutSize& size, int width, int height) {
    return {(width - size.width) / 2, (height - size.height) / 2, size.width, size.height};
}

}  // namespace

UiFile::UiFile(const std::filesystem::path& file) : xml_(readUiFile(file), file) {
    const pugi::xml_node top = xml_.root();
    if (!top || std::string_view(top.name()) != "Ui") {
        throw Error::atLine(
            path(), top ? xml_.lineOf(top) : 1,
            "the root element must be <Ui>, found <" + std::string(top ? top.name() : "") + ">");
    }
    static constexpr std::array<std::string_view, 1> kUi = {"font"};
    xml_.checkAttributes(top, kUi);
}

std::unique_ptr<Fonts> UiFile::openFonts(const std::filesystem::path& override) const {
    const pugi::xml_node top = xml_.root();
    std::filesystem::path font = override;
    if (font.empty() && top.attribute("font")) {
        font = path().parent_path() / std::string(top.attribute("font").value());
    }
    if (font.empty()) font = std::string(kDefaultFont);
    try {
        return std::make_unique<Fonts>(font);
    } catch (const Error& e) {
        if (top.attribute("font") && override.empty()) xml_.fail(top, e.what());
        throw;
    }
}

UiLayout UiFile::build(Fonts& fonts, int width, int height) {
    std::vector<LayoutSize> sizes;
    std::vector<pugi::xml_node> layouts;
    const pugi::xml_node top = xml_.root();
    for (const pugi::xml_node child : top.children()) {
        if (child.type() != pugi::node_element) continue;
        if (std::string_view(child.name()) != "Layout") {
            xml_.fail(child, "<Ui> holds <Layout width=\"W\" height=\"H\"> elements, not <" +
                                 std::string(child.name()) + ">");
        }
        static constexpr std::array<std::string_view, 2> kLayout = {"width", "height"};
        xml_.checkAttributes(child, kLayout);
        const LayoutSize size{xml_.integer(child, "width", 0, 1, kMaxCoordinate, true),
                              xml_.integer(child, "height", 0, 1, kMaxCoordinate, true)};
        for (std::size_t i = 0; i < sizes.size(); ++i) {
            if (sizes[i].width == size.width && sizes[i].height == size.height) {
                xml_.fail(child, "a second " + std::to_string(size.width) + "x" +
                                     std::to_string(size.height) +
                                     " layout (the first is at line " +
                                     std::to_string(xml_.lineOf(layouts[i])) + ")");
            }
        }
        sizes.push_back(size);
        layouts.push_back(child);
    }
    if (layouts.empty()) xml_.fail(top, "no <Layout> in the UI file");
    const std::optional<std::size_t> chosen = chooseLayout(sizes, width, height);
    if (!chosen) {
        std::string known;
        for (std::size_t i = 0; i < sizes.size(); ++i) {
            known += (known.empty() ? "" : ", ") + std::to_string(sizes[i].width) + "x" +
                     std::to_string(sizes[i].height) + " (line " +
                     std::to_string(xml_.lineOf(layouts[i])) + ")";
        }
        throw Error::inFile(path(), "no layout fits the " + std::to_string(width) + "x" +
                                        std::to_string(height) + " output; the layouts are " +
                                        known);
    }
    // Every layout is built, so a mistake in one for another screen shows
    // here too; only the chosen one is kept.
    for (std::size_t i = 0; i < layouts.size(); ++i) {
        if (i != *chosen)
            buildLayout(layouts[i], {fonts, centred(sizes[i], width, height), nullptr});
    }
    UiLayout kept;
    const LayoutSize& s = sizes[*chosen];
    kept.area = centred(s, width, height);
    buildLayout(layouts[*chosen], {fonts, kept.area, &kept});
    MARQ_LOG(Info) << path().string() << ": layout " << s.width << "x" << s.height << " (line "
                   << xml_.lineOf(layouts[*chosen]) << ") for the " << width << "x" << height
                   << " output, font " << fonts.file().string();
    return kept;
}

void UiFile::buildLayout(const pugi::xml_node& layout, const BuildContext& build) {
    // Widgets of a layout only checked are dropped as they are made.
    std::vector<MarkerFrame*> checkedFrames;
    for (const pugi::xml_node child : layout.children()) {
        if (child.type() != pugi::node_element) continue;
        const std::string_view kind = child.name();
        if (kind == "Dialog") {
            addTemplate(child, build);
        } else if (kind == "Profiler") {
            placeProfiler(child, build);
        } else {
            std::vector<MarkerFrame*>& frames =
                build.keep != nullptr ? build.keep->frames : checkedFrames;
            auto made =
                widget(child, build.fonts, build.area, build.area.x, build.area.y, {}, &frames);
            if (build.keep != nullptr) {
                registerId(*made, child, build.keep->ids);
                build.keep->widgets.push_back(std::move(made));
            }
        }
    }
    checkActions(layout);
}

void UiFile::addTemplate(const pugi::xml_node& dialog, const BuildContext& build) {
    static constexpr std::array<std::string_view, 6> kKnown = {"name",  "x",      "y",
                                                               "width", "height", "color"};
    xml_.checkAttributes(dialog, kKnown);
    const std::string name = dialog.attribute("name").as_string();
    if (name.empty()) xml_.fail(dialog, "<Dialog> needs name=\"...\"");
    Template t{dialog, xml_.lineOf(dialog), {}};
    for (const pugi::xml_node w : dialog.children()) {
        for (std::string& p : placeholdersIn(w.attribute("text").as_string())) {
            if (std::find(t.placeholders.begin(), t.placeholders.end(), p) ==
                t.placeholders.end()) {
                t.placeholders.push_back(std::move(p));
            }
        }
    }
    // Built once now so mistakes show at load, not when the dialog first
    // opens.
    instantiate(t, {}, build.fonts, build.area, nullptr);
    if (build.keep != nullptr && !build.keep->templates.emplace(name, std::move(t)).second) {
        xml_.fail(dialog, "a second dialog named \"" + name + "\" in this layout");
    }
}

void UiFile::placeProfiler(const pugi::xml_node& profiler, const BuildContext& build) {
    static constexpr std::array<std::string_view, 3> kKnown = {"x", "y", "size"};
    xml_.checkAttributes(profiler, kKnown);
    const int x = xml_.integer(profiler, "x", 4, -kMaxCoordinate, kMaxCoordinate);
    const int y = xml_.integer(profiler, "y", 4, -kMaxCoordinate, kMaxCoordinate);
    const int size = xml_.integer(profiler, "size", 0, 4, kMaxFontSize);
    if (build.keep == nullptr) return;
    build.keep->profilerX = build.area.x + x;
    build.keep->profilerY = build.area.y + y;
    if (size > 0) build.keep->profilerSize = size;
}

std::vector<std::unique_ptr<Widget>> UiFile::instantiate(const Template& dialog, Values values,
                                                         Fonts& fonts, Rect area, IdMap* ids) {
    std::vector<std::unique_ptr<Widget>> made;
    const pugi::xml_node& node = dialog.node;
    auto back = std::make_unique<Panel>();
    back->rect = rect(node, area.x, area.y);
    back->color = xml_.color(node, "color", back->color);
    back->sourceLine = dialog.line;
    const int ox = back->rect.x;
    const int oy = back->rect.y;
    made.push_back(std::move(back));
    for (const pugi::xml_node child : node.children()) {
        if (child.type() != pugi::node_element) continue;
        auto w = widget(child, fonts, area, ox, oy, values, nullptr);
        if (ids != nullptr) registerId(*w, child, *ids);
        made.push_back(std::move(w));
    }
    return made;
}

void UiFile::registerId(Widget& widget, const pugi::xml_node& node, IdMap& ids) const {
    if (widget.id.empty()) return;
    if (!ids.emplace(widget.id, &widget).second) {
        xml_.fail(node, "a second widget with id \"" + widget.id + "\"");
    }
}

// ---- widgets ---------------------------------------------------------------

std::unique_ptr<Widget> UiFile::widget(const pugi::xml_node& node, Fonts& fonts, Rect area, int ox,
                                       int oy, Values values, std::vector<MarkerFrame*>* frames) {
    const std::string_view kind = node.name();
    const bool inDialog = frames == nullptr;
    std::unique_ptr<Widget> made;
    if (kind == "Panel") {
        made = panel(node, ox, oy);
    } else if (kind == "Label") {
        made = label(node, fonts, ox, oy, values);
    } else if (kind == "Button") {
        made = button(node, fonts, ox, oy, values);
    } else if (kind == "Progress") {
        made = progress(node, ox, oy);
    } else if (kind == "Image") {
        made = imageWidget(node, ox, oy);
    } else if (kind == "MarkerFrame" && !inDialog) {
        auto frame = markerFrame(node, area);
        frames->push_back(frame.get());
        made = std::move(frame);
    } else if (kind == "Ring") {
        made = ring(node, fonts, ox, oy);
    } else {
        static constexpr std::array<std::string_view, 7> kLayout = {
            "Panel", "Label", "Button", "Progress", "Image", "MarkerFrame", "Ring"};
        static constexpr std::array<std::string_view, 6> kDialog = {"Panel",    "Label", "Button",
                                                                    "Progress", "Image", "Ring"};
        xml_.fail(node,
                  "unknown widget <" + std::string(kind) + "> (" +
                      (inDialog ? "a dialog holds " + joinNames(kDialog)
                                : "a layout holds " + joinNames(kLayout) + ", Dialog, Profiler") +
                      ")");
    }
    made->sourceLine = xml_.lineOf(node);
    made->id = node.attribute("id").as_string();
    made->fileId = node.attribute("id").as_string();
    made->visible = node.attribute("visible").as_bool(true);
    return made;
}

std::unique_ptr<Widget> UiFile::panel(const pugi::xml_node& node, int ox, int oy) const {
    static constexpr std::array<std::string_view, 8> kKnown = {
        "id", "visible", "x", "y", "width", "height", "color", "border"};
    xml_.checkAttributes(node, kKnown);
    auto made = std::make_unique<Panel>();
    made->rect = rect(node, ox, oy);
    made->color = xml_.color(node, "color", made->color);
    made->border = xml_.color(node, "border", 0);
    made->borderWidth = node.attribute("border") ? 1 : 0;
    return made;
}

std::unique_ptr<Widget> UiFile::label(const pugi::xml_node& node, Fonts& fonts, int ox, int oy,
                                      Values values) const {
    static constexpr std::array<std::string_view, 9> kKnown = {
        "id", "visible", "x", "y", "width", "size", "color", "align", "text"};
    xml_.checkAttributes(node, kKnown);
    static constexpr std::pair<std::string_view, Align> kAlign[] = {
        {"left", Align::Left}, {"center", Align::Center}, {"right", Align::Right}};
    auto made = std::make_unique<Label>(
        face(node, fonts, 14),
        ox + xml_.integer(node, "x", 0, -kMaxCoordinate, kMaxCoordinate, true),
        oy + xml_.integer(node, "y", 0, -kMaxCoordinate, kMaxCoordinate, true),
        xml_.integer(node, "width", 0, 0, kMaxCoordinate),
        xml_.choice(node, "align", Align::Left, kAlign),
        xml_.color(node, "color", argb(0xFF, 0xFF, 0xFF, 0xFF)));
    const std::string content = text(node, values);
    face(node, fonts, 14).warm(content);
    made->setText(content);
    return made;
}

std::unique_ptr<Widget> UiFile::button(const pugi::xml_node& node, Fonts& fonts, int ox, int oy,
                                       Values values) const {
    static constexpr std::array<std::string_view, 14> kKnown = {
        "id",   "visible", "x",          "y",      "width",   "height", "size",
        "text", "color",   "background", "border", "focused", "action", "key"};
    xml_.checkAttributes(node, kKnown);
    auto made = std::make_unique<Button>(face(node, fonts, 14), rect(node, ox, oy));
    for (const ButtonAction& a : actionsOf(node)) {
        if (!made->addAction(a)) {
            xml_.fail(node, "action=\"" + std::string(node.attribute("action").value()) +
                                "\": at most " + std::to_string(Button::kMaxActions) +
                                " actions per button");
        }
    }
    if (node.attribute("key")) made->key = keyBinding(node);
    made->color = xml_.color(node, "color", made->color);
    made->background = xml_.color(node, "background", made->background);
    made->border = xml_.color(node, "border", made->border);
    const std::string content = text(node, values);
    face(node, fonts, 14).warm(content);
    made->setText(content);
    made->setFocused(node.attribute("focused").as_bool(false));
    return made;
}

std::unique_ptr<Widget> UiFile::progress(const pugi::xml_node& node, int ox, int oy) const {
    static constexpr std::array<std::string_view, 10> kKnown = {
        "id", "visible", "x", "y", "width", "height", "value", "fill", "background", "border"};
    xml_.checkAttributes(node, kKnown);
    auto made = std::make_unique<ProgressBar>(rect(node, ox, oy));
    made->setValue(xml_.number(node, "value", 0, 0, 1));
    made->fill = xml_.color(node, "fill", made->fill);
    made->background = xml_.color(node, "background", made->background);
    made->border = xml_.color(node, "border", made->border);
    return made;
}

std::unique_ptr<Widget> UiFile::imageWidget(const pugi::xml_node& node, int ox, int oy) {
    static constexpr std::array<std::string_view, 5> kKnown = {"id", "visible", "x", "y", "src"};
    xml_.checkAttributes(node, kKnown);
    if (!node.attribute("src")) xml_.fail(node, "<Image> needs src=\"file.png\"");
    return std::make_unique<ImageWidget>(
        image(node, "src"), ox + xml_.integer(node, "x", 0, -kMaxCoordinate, kMaxCoordinate, true),
        oy + xml_.integer(node, "y", 0, -kMaxCoordinate, kMaxCoordinate, true));
}

std::unique_ptr<MarkerFrame> UiFile::markerFrame(const pugi::xml_node& node, Rect area) const {
    static constexpr std::array<std::string_view, 5> kKnown = {"id", "visible", "thickness",
                                                               "color", "markers"};
    xml_.checkAttributes(node, kKnown);
    auto made = std::make_unique<MarkerFrame>(area);
    made->thickness = xml_.integer(node, "thickness", 4, 1, 256);
    made->color = xml_.color(node, "color", made->color);
    std::istringstream markerIds(node.attribute("markers").as_string());
    std::string id;
    while (markerIds >> id) {
        const std::optional<int> value = xml::parseScalar<int>(id);
        if (!value || *value < 0) {
            xml_.fail(node, "markers=\"" + std::string(node.attribute("markers").value()) +
                                "\": expected marker ids (integers >= 0) separated by spaces");
        }
        made->markers.push_back(*value);
    }
    return made;
}

std::unique_ptr<Widget> UiFile::ring(const pugi::xml_node& node, Fonts& fonts, int ox, int oy) {
    static constexpr std::array<std::string_view, 12> kKnown = {
        "id",     "visible", "x",     "y",      "rx",        "ry",
        "radius", "size",    "slots", "bubble", "highlight", "color"};
    xml_.checkAttributes(node, kKnown);
    std::vector<Ring::Item> items;
    FontFace& itemFace = face(node, fonts, 10);
    for (const pugi::xml_node child : node.children()) {
        if (child.type() != pugi::node_element) continue;
        if (std::string_view(child.name()) != "Item") {
            xml_.fail(child, "<Ring> holds <Item text=\"...\" image=\"...\"/> elements, not <" +
                                 std::string(child.name()) + ">");
        }
        static constexpr std::array<std::string_view, 2> kItem = {"text", "image"};
        xml_.checkAttributes(child, kItem);
        Ring::Item item;
        item.text = child.attribute("text").as_string();
        item.fileName = child.attribute("text")
                            ? std::string_view(child.attribute("text").value())
                            : std::string_view(child.attribute("image").as_string());
        itemFace.warm(item.text);
        if (child.attribute("image")) item.image = image(child, "image");
        items.push_back(std::move(item));
    }
    if (items.size() > Ring::kMaxSlots) {
        xml_.fail(node, "a ring holds at most " + std::to_string(Ring::kMaxSlots) + " items");
    }
    const auto at = [&](const char* name) {
        return static_cast<float>(
            xml_.integer(node, name, 0, -kMaxCoordinate, kMaxCoordinate, true));
    };
    const auto size = [&](const char* name, double fallback, double min) {
        return static_cast<float>(xml_.number(node, name, fallback, min, kMaxCoordinate));
    };
    const float x = static_cast<float>(ox) + at("x");
    const float y = static_cast<float>(oy) + at("y");
    const float rx = size("rx", 60, 0);
    const float ry = size("ry", 12, 0);
    const float radius = size("radius", 10, 1);
    const int slots = xml_.integer(node, "slots", 0, 0, static_cast<int>(Ring::kMaxSlots));
    auto made = std::make_unique<Ring>(itemFace, x, y, rx, ry, radius, std::move(items), slots);
    made->bubble = xml_.color(node, "bubble", made->bubble);
    made->highlight = xml_.color(node, "highlight", made->highlight);
    made->textColor = xml_.color(node, "color", made->textColor);
    return made;
}

// ---- attributes ------------------------------------------------------------

FontFace& UiFile::face(const pugi::xml_node& node, Fonts& fonts, int fallback) const {
    return fonts.at(xml_.integer(node, "size", fallback, 4, kMaxFontSize));
}

std::shared_ptr<const Image> UiFile::image(const pugi::xml_node& node, const char* name) {
    const std::string_view src = node.attribute(name).as_string();
    const std::filesystem::path file = path().parent_path() / std::string(src);
    const auto found = images_.find(file.string());
    if (found != images_.end()) return found->second;
    try {
        auto loaded = std::make_shared<const Image>(loadPng(file));
        images_.emplace(file.string(), loaded);
        return loaded;
    } catch (const Error& e) {
        xml_.fail(node, std::string(name) + "=\"" + std::string(src) + "\": " + e.what());
    }
}

Rect UiFile::rect(const pugi::xml_node& node, int ox, int oy) const {
    return {ox + xml_.integer(node, "x", 0, -kMaxCoordinate, kMaxCoordinate, true),
            oy + xml_.integer(node, "y", 0, -kMaxCoordinate, kMaxCoordinate, true),
            xml_.integer(node, "width", 0, 1, kMaxCoordinate, true),
            xml_.integer(node, "height", 0, 1, kMaxCoordinate, true)};
}

std::string UiFile::text(const pugi::xml_node& node, Values values) const {
    const std::string_view raw = node.attribute("text").as_string();
    return values.empty() ? std::string(raw) : fillPlaceholders(raw, values);
}

/// A Button's action="..." list: words separated by spaces, each a built-in
/// (dialog:NAME, close, show:ID, hide:ID, toggle:ID) or the name of an
/// application action. Targets are checked per layout (checkActions), when
/// every id and template is known.
std::vector<ButtonAction> UiFile::actionsOf(const pugi::xml_node& node) const {
    std::vector<ButtonAction> out;
    const std::string_view all = node.attribute("action").as_string();
    std::size_t pos = 0;
    while (pos < all.size()) {
        if (all[pos] == ' ') {
            ++pos;
            continue;
        }
        const std::size_t end = std::min(all.find(' ', pos), all.size());
        out.push_back(action(node, all.substr(pos, end - pos)));
        pos = end;
    }
    if (out.empty() && node.attribute("action")) xml_.fail(node, "action=\"\": no action given");
    return out;
}

ButtonAction UiFile::action(const pugi::xml_node& node, std::string_view word) const {
    const std::size_t colon = word.find(':');
    if (colon == std::string_view::npos) {
        if (word == "close") return {ButtonAction::Op::Close, {}};
        const bool plain = std::all_of(word.begin(), word.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' ||
                   c == '.';
        });
        if (!plain) {
            xml_.fail(node, "action \"" + std::string(word) +
                                "\": an application action's name is letters, digits, "
                                "'_', '-' and '.'");
        }
        return {ButtonAction::Op::App, word};
    }
    const std::string_view kind = word.substr(0, colon);
    const std::string_view target = word.substr(colon + 1);
    if (target.empty()) {
        xml_.fail(node, "action \"" + std::string(word) + "\": nothing after the ':'");
    }
    if (kind == "dialog") return {ButtonAction::Op::OpenDialog, target};
    if (kind == "show") return {ButtonAction::Op::Show, target};
    if (kind == "hide") return {ButtonAction::Op::Hide, target};
    if (kind == "toggle") return {ButtonAction::Op::Toggle, target};
    xml_.fail(node, "action \"" + std::string(word) +
                        "\": expected dialog:NAME, close, show:ID, hide:ID, toggle:ID "
                        "or an application action's name");
}

UiKey UiFile::keyBinding(const pugi::xml_node& node) const {
    const std::string_view name = node.attribute("key").as_string();
    // The cursor cross moves the focus and turns rings; it binds nothing.
    static constexpr std::array<UiKey, 14> kBindable = {
        UiKey::Select, UiKey::Cancel, UiKey::Confirm, UiKey::Home,   UiKey::Digit0,
        UiKey::Digit1, UiKey::Digit2, UiKey::Digit3,  UiKey::Digit4, UiKey::Digit5,
        UiKey::Digit6, UiKey::Digit7, UiKey::Digit8,  UiKey::Digit9};
    for (const UiKey k : kBindable) {
        if (uiKeyName(k) == name) return k;
    }
    xml_.fail(node, "key=\"" + std::string(name) +
                        "\": expected select, cancel, confirm, home or digit0..digit9 (the "
                        "cursor cross moves the focus)");
}

// ---- action targets --------------------------------------------------------

/// dialog:NAME a template of this layout without placeholders (a key cannot
/// fill them); show/hide/toggle an id of the layout, or of the button's own
/// dialog; close only inside a dialog.
void UiFile::checkActions(const pugi::xml_node& layout) const {
    std::vector<std::string_view> layoutIds;
    std::map<std::string_view, pugi::xml_node> dialogs;
    for (const pugi::xml_node child : layout.children()) {
        if (child.type() != pugi::node_element) continue;
        if (std::string_view(child.name()) == "Dialog") {
            dialogs.emplace(child.attribute("name").as_string(), child);
        } else if (child.attribute("id")) {
            layoutIds.emplace_back(child.attribute("id").value());
        }
    }
    const auto check = [&](const pugi::xml_node& button, const pugi::xml_node* dialog) {
        std::vector<std::string_view> known = layoutIds;
        if (dialog != nullptr) {
            for (const pugi::xml_node w : dialog->children()) {
                if (w.attribute("id")) known.emplace_back(w.attribute("id").value());
            }
        }
        for (const ButtonAction& a : actionsOf(button)) {
            checkAction(button, a, dialog, known, dialogs);
        }
    };
    for (const pugi::xml_node child : layout.children()) {
        if (child.type() != pugi::node_element) continue;
        if (std::string_view(child.name()) == "Dialog") {
            for (const pugi::xml_node w : child.children()) {
                if (std::string_view(w.name()) == "Button") check(w, &child);
            }
        } else if (std::string_view(child.name()) == "Button") {
            check(child, nullptr);
        }
    }
}

void UiFile::checkAction(const pugi::xml_node& button, const ButtonAction& action,
                         const pugi::xml_node* dialog, std::span<const std::string_view> known,
                         const std::map<std::string_view, pugi::xml_node>& dialogs) const {
    switch (action.op) {
        case ButtonAction::Op::App: return;
        case ButtonAction::Op::Close:
            if (dialog == nullptr) {
                xml_.fail(button, "action \"close\": only a button in a <Dialog> closes it");
            }
            return;
        case ButtonAction::Op::OpenDialog: {
            const auto found = dialogs.find(action.target);
            if (found == dialogs.end()) {
                xml_.fail(button, "action \"dialog:" + std::string(action.target) +
                                      "\": this layout has no <Dialog name=\"" +
                                      std::string(action.target) + "\">");
            }
            for (const pugi::xml_node w : found->second.children()) {
                const auto names = placeholdersIn(w.attribute("text").as_string());
                if (!names.empty()) {
                    xml_.fail(button, "action \"dialog:" + std::string(action.target) +
                                          "\": the dialog needs a value for {" + names.front() +
                                          "}, which only the application can give");
                }
            }
            return;
        }
        case ButtonAction::Op::Show:
        case ButtonAction::Op::Hide:
        case ButtonAction::Op::Toggle:
            if (std::find(known.begin(), known.end(), action.target) == known.end()) {
                xml_.fail(button,
                          "action targets id \"" + std::string(action.target) + "\", which " +
                              (dialog != nullptr ? "neither this dialog nor " : std::string()) +
                              "this layout has");
            }
            return;
    }
}

}  // namespace marq::gfx::ui
