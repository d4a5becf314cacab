#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <fstream>
#include <map>
#include <pugixml.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/gfx/ui.h"
#include "widgets/widgets.h"
#include "xml/line_table.h"

namespace marq::gfx::ui {
namespace {

constexpr int kMaxCoordinate = 16384;
constexpr std::size_t kMaxDamage = 32;
constexpr int kMaxFontSize = 256;

using xml::LineTable;

std::string join(std::span<const std::string_view> names) {
    std::string out;
    for (const std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
    return out;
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

using Values = std::span<const std::pair<std::string_view, std::string_view>>;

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

}  // namespace

struct Template {
    pugi::xml_node node;
    int line = 0;
    std::vector<std::string> placeholders;
};

struct Screen::Impl {
    explicit Impl(const ScreenOptions& o)
        : options(o), layer(o.width, o.height), area{0, 0, o.width, o.height} {
        order.reserve(256);
    }

    // ---- loading --------------------------------------------------------

    [[noreturn]] void fail(const pugi::xml_node& node, const std::string& what) const {
        throw Error::atLine(file, lines ? lines->lineAt(node.offset_debug()) : 0, what);
    }
    int lineOf(const pugi::xml_node& node) const {
        return lines ? lines->lineAt(node.offset_debug()) : 0;
    }

    void checkAttributes(const pugi::xml_node& node,
                         std::span<const std::string_view> known) const {
        for (const pugi::xml_attribute a : node.attributes()) {
            if (std::find(known.begin(), known.end(), std::string_view(a.name())) == known.end()) {
                fail(node, "<" + std::string(node.name()) + "> has no attribute \"" + a.name() +
                               "\" (known: " + join(known) + ")");
            }
        }
    }

    int integer(const pugi::xml_node& node, const char* name, int fallback, int min, int max,
                bool required = false) const {
        const pugi::xml_attribute a = node.attribute(name);
        if (!a) {
            if (required) {
                fail(node, "<" + std::string(node.name()) + "> needs " + name + "=\"...\"");
            }
            return fallback;
        }
        const std::string_view text = a.value();
        int value = 0;
        const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
        if (result.ec != std::errc() || result.ptr != text.data() + text.size() || value < min ||
            value > max) {
            fail(node, std::string(name) + "=\"" + std::string(text) + "\": expected an integer " +
                           std::to_string(min) + ".." + std::to_string(max));
        }
        return value;
    }

    double number(const pugi::xml_node& node, const char* name, double fallback, double min,
                  double max) const {
        const pugi::xml_attribute a = node.attribute(name);
        if (!a) return fallback;
        const std::string_view text = a.value();
        double value = 0;
        const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
        if (result.ec != std::errc() || result.ptr != text.data() + text.size() ||
            !(value >= min) || !(value <= max)) {
            fail(node, std::string(name) + "=\"" + std::string(text) + "\": expected a number " +
                           std::to_string(min) + ".." + std::to_string(max));
        }
        return value;
    }

    Argb32 color(const pugi::xml_node& node, const char* name, Argb32 fallback) const {
        const pugi::xml_attribute a = node.attribute(name);
        if (!a) return fallback;
        const std::string_view text = a.value();
        std::uint32_t value = 0;
        const bool shape = (text.size() == 7 || text.size() == 9) && text[0] == '#';
        const auto result =
            shape ? std::from_chars(text.data() + 1, text.data() + text.size(), value, 16)
                  : std::from_chars_result{text.data(), std::errc::invalid_argument};
        if (!shape || result.ec != std::errc() || result.ptr != text.data() + text.size()) {
            fail(node, std::string(name) + "=\"" + std::string(text) +
                           "\": expected a colour #rrggbb or #rrggbbaa");
        }
        // #rrggbbaa: alpha last, as CSS writes it.
        return text.size() == 7 ? (0xFF000000U | value) : ((value >> 8) | (value << 24));
    }

    Align align(const pugi::xml_node& node) const {
        const std::string_view text = node.attribute("align").as_string("left");
        if (text == "left") return Align::Left;
        if (text == "center") return Align::Center;
        if (text == "right") return Align::Right;
        fail(node, "align=\"" + std::string(text) + "\": expected left, center or right");
    }

    FontFace& face(const pugi::xml_node& node, int fallback) {
        return fonts->at(integer(node, "size", fallback, 4, kMaxFontSize));
    }

    std::shared_ptr<const Image> image(const pugi::xml_node& node, const char* name) {
        const std::string_view src = node.attribute(name).as_string();
        const std::filesystem::path path = file.parent_path() / std::string(src);
        const auto found = images.find(path.string());
        if (found != images.end()) return found->second;
        try {
            auto loaded = std::make_shared<const Image>(loadPng(path));
            images.emplace(path.string(), loaded);
            return loaded;
        } catch (const Error& e) {
            fail(node, std::string(name) + "=\"" + std::string(src) + "\": " + e.what());
        }
    }

    Rect rect(const pugi::xml_node& node, int ox, int oy) const {
        return {ox + integer(node, "x", 0, -kMaxCoordinate, kMaxCoordinate, true),
                oy + integer(node, "y", 0, -kMaxCoordinate, kMaxCoordinate, true),
                integer(node, "width", 0, 1, kMaxCoordinate, true),
                integer(node, "height", 0, 1, kMaxCoordinate, true)};
    }

    std::string text(const pugi::xml_node& node, Values values) const {
        const std::string_view raw = node.attribute("text").as_string();
        return values.empty() ? std::string(raw) : fillPlaceholders(raw, values);
    }

    /// A Button's action="..." list: words separated by spaces, each a
    /// built-in (dialog:NAME, close, show:ID, hide:ID, toggle:ID) or the
    /// name of an application action. Targets are checked per layout
    /// (checkActions), when every id and template is known.
    std::vector<ButtonAction> actionsOf(const pugi::xml_node& node) const {
        std::vector<ButtonAction> out;
        const std::string_view all = node.attribute("action").as_string();
        std::size_t pos = 0;
        while (pos < all.size()) {
            if (all[pos] == ' ') {
                ++pos;
                continue;
            }
            const std::size_t end = std::min(all.find(' ', pos), all.size());
            const std::string_view word = all.substr(pos, end - pos);
            pos = end;
            const std::size_t colon = word.find(':');
            const std::string_view kind = word.substr(0, colon);
            const std::string_view target =
                colon == std::string_view::npos ? std::string_view() : word.substr(colon + 1);
            ButtonAction action{ButtonAction::Op::App, word};
            if (colon == std::string_view::npos) {
                if (word == "close") action = {ButtonAction::Op::Close, {}};
                const bool plain = std::all_of(word.begin(), word.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' ||
                           c == '-' || c == '.';
                });
                if (!plain) {
                    fail(node, "action \"" + std::string(word) +
                                   "\": an application action's name is letters, digits, "
                                   "'_', '-' and '.'");
                }
            } else if (target.empty()) {
                fail(node, "action \"" + std::string(word) + "\": nothing after the ':'");
            } else if (kind == "dialog") {
                action = {ButtonAction::Op::OpenDialog, target};
            } else if (kind == "show") {
                action = {ButtonAction::Op::Show, target};
            } else if (kind == "hide") {
                action = {ButtonAction::Op::Hide, target};
            } else if (kind == "toggle") {
                action = {ButtonAction::Op::Toggle, target};
            } else {
                fail(node, "action \"" + std::string(word) +
                               "\": expected dialog:NAME, close, show:ID, hide:ID, toggle:ID "
                               "or an application action's name");
            }
            out.push_back(action);
        }
        if (out.empty() && node.attribute("action")) fail(node, "action=\"\": no action given");
        return out;
    }

    UiKey keyBinding(const pugi::xml_node& node) const {
        const std::string_view name = node.attribute("key").as_string();
        // The cursor cross moves the focus and turns rings; it binds nothing.
        static constexpr std::array<UiKey, 14> kBindable = {
            UiKey::Select, UiKey::Cancel, UiKey::Confirm, UiKey::Home,   UiKey::Digit0,
            UiKey::Digit1, UiKey::Digit2, UiKey::Digit3,  UiKey::Digit4, UiKey::Digit5,
            UiKey::Digit6, UiKey::Digit7, UiKey::Digit8,  UiKey::Digit9};
        for (const UiKey k : kBindable) {
            if (uiKeyName(k) == name) return k;
        }
        fail(node, "key=\"" + std::string(name) +
                       "\": expected select, cancel, confirm, home or digit0..digit9 (the "
                       "cursor cross moves the focus)");
    }

    /// Every button's targets in one layout: dialog:NAME a template of this
    /// layout without placeholders (a key cannot fill them); show/hide/
    /// toggle an id of the layout, or of the button's own dialog; close
    /// only inside a dialog.
    void checkActions(const pugi::xml_node& layout) const {
        std::vector<std::string_view> layoutIds;
        std::map<std::string_view, const pugi::xml_node> dialogs;
        for (const pugi::xml_node child : layout.children()) {
            if (child.type() != pugi::node_element) continue;
            if (std::string_view(child.name()) == "Dialog") {
                dialogs.emplace(child.attribute("name").as_string(), child);
            } else if (child.attribute("id")) {
                layoutIds.emplace_back(child.attribute("id").value());
            }
        }
        const auto check = [&](const pugi::xml_node& button, const pugi::xml_node* owner) {
            std::vector<std::string_view> known = layoutIds;
            if (owner != nullptr) {
                for (const pugi::xml_node w : owner->children()) {
                    if (w.attribute("id")) known.emplace_back(w.attribute("id").value());
                }
            }
            for (const ButtonAction& a : actionsOf(button)) {
                switch (a.op) {
                    case ButtonAction::Op::App: break;
                    case ButtonAction::Op::Close:
                        if (owner == nullptr) {
                            fail(button, "action \"close\": only a button in a <Dialog> closes it");
                        }
                        break;
                    case ButtonAction::Op::OpenDialog: {
                        const auto found = dialogs.find(a.target);
                        if (found == dialogs.end()) {
                            fail(button, "action \"dialog:" + std::string(a.target) +
                                             "\": this layout has no <Dialog name=\"" +
                                             std::string(a.target) + "\">");
                        }
                        for (const pugi::xml_node w : found->second.children()) {
                            const auto names = placeholdersIn(w.attribute("text").as_string());
                            if (!names.empty()) {
                                fail(button, "action \"dialog:" + std::string(a.target) +
                                                 "\": the dialog needs a value for {" +
                                                 names.front() +
                                                 "}, which only the application can give");
                            }
                        }
                        break;
                    }
                    case ButtonAction::Op::Show:
                    case ButtonAction::Op::Hide:
                    case ButtonAction::Op::Toggle:
                        if (std::find(known.begin(), known.end(), a.target) == known.end()) {
                            fail(button, "action targets id \"" + std::string(a.target) +
                                             "\", which " +
                                             (owner != nullptr ? "neither this dialog nor "
                                                               : std::string()) +
                                             "this layout has");
                        }
                        break;
                }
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

    /// One widget element at origin (ox, oy); `values` fill a template's
    /// placeholders.
    std::unique_ptr<Widget> build(const pugi::xml_node& node, int ox, int oy, Values values,
                                  bool inDialog) {
        const std::string_view kind = node.name();
        std::unique_ptr<Widget> widget;
        if (kind == "Panel") {
            static constexpr std::array<std::string_view, 8> kKnown = {
                "id", "visible", "x", "y", "width", "height", "color", "border"};
            checkAttributes(node, kKnown);
            auto panel = std::make_unique<Panel>();
            panel->rect = rect(node, ox, oy);
            panel->color = color(node, "color", panel->color);
            panel->border = color(node, "border", 0);
            panel->borderWidth = node.attribute("border") ? 1 : 0;
            widget = std::move(panel);
        } else if (kind == "Label") {
            static constexpr std::array<std::string_view, 9> kKnown = {
                "id", "visible", "x", "y", "width", "size", "color", "align", "text"};
            checkAttributes(node, kKnown);
            auto label = std::make_unique<Label>(
                face(node, 14), ox + integer(node, "x", 0, -kMaxCoordinate, kMaxCoordinate, true),
                oy + integer(node, "y", 0, -kMaxCoordinate, kMaxCoordinate, true),
                integer(node, "width", 0, 0, kMaxCoordinate), align(node),
                color(node, "color", argb(0xFF, 0xFF, 0xFF, 0xFF)));
            const std::string content = text(node, values);
            face(node, 14).warm(content);
            label->setText(content);
            widget = std::move(label);
        } else if (kind == "Button") {
            static constexpr std::array<std::string_view, 14> kKnown = {
                "id",   "visible", "x",          "y",      "width",   "height", "size",
                "text", "color",   "background", "border", "focused", "action", "key"};
            checkAttributes(node, kKnown);
            auto button = std::make_unique<Button>(face(node, 14), rect(node, ox, oy));
            for (const ButtonAction& a : actionsOf(node)) {
                if (!button->addAction(a)) {
                    fail(node, "action=\"" + std::string(node.attribute("action").value()) +
                                   "\": at most " + std::to_string(Button::kMaxActions) +
                                   " actions per button");
                }
            }
            if (node.attribute("key")) button->key = keyBinding(node);
            button->color = color(node, "color", button->color);
            button->background = color(node, "background", button->background);
            button->border = color(node, "border", button->border);
            const std::string content = text(node, values);
            face(node, 14).warm(content);
            button->setText(content);
            button->setFocused(node.attribute("focused").as_bool(false));
            widget = std::move(button);
        } else if (kind == "Progress") {
            static constexpr std::array<std::string_view, 10> kKnown = {
                "id",     "visible", "x",    "y",          "width",
                "height", "value",   "fill", "background", "border"};
            checkAttributes(node, kKnown);
            auto bar = std::make_unique<ProgressBar>(rect(node, ox, oy));
            bar->setValue(number(node, "value", 0, 0, 1));
            bar->fill = color(node, "fill", bar->fill);
            bar->background = color(node, "background", bar->background);
            bar->border = color(node, "border", bar->border);
            widget = std::move(bar);
        } else if (kind == "Image") {
            static constexpr std::array<std::string_view, 5> kKnown = {"id", "visible", "x", "y",
                                                                       "src"};
            checkAttributes(node, kKnown);
            if (!node.attribute("src")) fail(node, "<Image> needs src=\"file.png\"");
            widget = std::make_unique<ImageWidget>(
                image(node, "src"),
                ox + integer(node, "x", 0, -kMaxCoordinate, kMaxCoordinate, true),
                oy + integer(node, "y", 0, -kMaxCoordinate, kMaxCoordinate, true));
        } else if (kind == "MarkerFrame" && !inDialog) {
            static constexpr std::array<std::string_view, 5> kKnown = {"id", "visible", "thickness",
                                                                       "color", "markers"};
            checkAttributes(node, kKnown);
            auto frame = std::make_unique<MarkerFrame>(area);
            frame->thickness = integer(node, "thickness", 4, 1, 256);
            frame->color = color(node, "color", frame->color);
            std::istringstream markerIds(node.attribute("markers").as_string());
            std::string id;
            while (markerIds >> id) {
                int value = 0;
                const auto result = std::from_chars(id.data(), id.data() + id.size(), value);
                if (result.ec != std::errc() || result.ptr != id.data() + id.size() || value < 0) {
                    fail(node, "markers=\"" + std::string(node.attribute("markers").value()) +
                                   "\": expected marker ids (integers >= 0) separated by spaces");
                }
                frame->markers.push_back(value);
            }
            frames.push_back(frame.get());
            widget = std::move(frame);
        } else if (kind == "Ring") {
            static constexpr std::array<std::string_view, 12> kKnown = {
                "id",     "visible", "x",     "y",      "rx",        "ry",
                "radius", "size",    "slots", "bubble", "highlight", "color"};
            checkAttributes(node, kKnown);
            std::vector<Ring::Item> items;
            FontFace& itemFace = face(node, 10);
            for (const pugi::xml_node child : node.children()) {
                if (child.type() != pugi::node_element) continue;
                if (std::string_view(child.name()) != "Item") {
                    fail(child, "<Ring> holds <Item text=\"...\" image=\"...\"/> elements, not <" +
                                    std::string(child.name()) + ">");
                }
                static constexpr std::array<std::string_view, 2> kItem = {"text", "image"};
                checkAttributes(child, kItem);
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
                fail(node, "a ring holds at most " + std::to_string(Ring::kMaxSlots) + " items");
            }
            auto ring = std::make_unique<Ring>(
                itemFace,
                static_cast<float>(ox +
                                   integer(node, "x", 0, -kMaxCoordinate, kMaxCoordinate, true)),
                static_cast<float>(oy +
                                   integer(node, "y", 0, -kMaxCoordinate, kMaxCoordinate, true)),
                static_cast<float>(number(node, "rx", 60, 0, kMaxCoordinate)),
                static_cast<float>(number(node, "ry", 12, 0, kMaxCoordinate)),
                static_cast<float>(number(node, "radius", 10, 1, kMaxCoordinate)), std::move(items),
                integer(node, "slots", 0, 0, static_cast<int>(Ring::kMaxSlots)));
            ring->bubble = color(node, "bubble", ring->bubble);
            ring->highlight = color(node, "highlight", ring->highlight);
            ring->textColor = color(node, "color", ring->textColor);
            widget = std::move(ring);
        } else {
            static constexpr std::array<std::string_view, 7> kLayout = {
                "Panel", "Label", "Button", "Progress", "Image", "MarkerFrame", "Ring"};
            static constexpr std::array<std::string_view, 6> kDialog = {
                "Panel", "Label", "Button", "Progress", "Image", "Ring"};
            fail(node, "unknown widget <" + std::string(kind) + "> (" +
                           (inDialog ? "a dialog holds " + join(kDialog)
                                     : "a layout holds " + join(kLayout) + ", Dialog, Profiler") +
                           ")");
        }
        widget->sourceLine = lineOf(node);
        widget->id = node.attribute("id").as_string();
        widget->fileId = node.attribute("id").as_string();
        widget->visible = node.attribute("visible").as_bool(true);
        return widget;
    }

    void buildLayout(const pugi::xml_node& layout, bool keep) {
        for (const pugi::xml_node child : layout.children()) {
            if (child.type() != pugi::node_element) continue;
            const std::string_view kind = child.name();
            if (kind == "Dialog") {
                static constexpr std::array<std::string_view, 6> kKnown = {
                    "name", "x", "y", "width", "height", "color"};
                checkAttributes(child, kKnown);
                const std::string name = child.attribute("name").as_string();
                if (name.empty()) fail(child, "<Dialog> needs name=\"...\"");
                Template t{child, lineOf(child), {}};
                for (const pugi::xml_node w : child.children()) {
                    for (std::string& p : placeholdersIn(w.attribute("text").as_string())) {
                        if (std::find(t.placeholders.begin(), t.placeholders.end(), p) ==
                            t.placeholders.end()) {
                            t.placeholders.push_back(std::move(p));
                        }
                    }
                }
                // Built once now so mistakes show at load, not when the
                // dialog first opens.
                instantiate(t, {}, false);
                if (keep && !templates.emplace(name, std::move(t)).second) {
                    fail(child, "a second dialog named \"" + name + "\" in this layout");
                }
            } else if (kind == "Profiler") {
                static constexpr std::array<std::string_view, 3> kKnown = {"x", "y", "size"};
                checkAttributes(child, kKnown);
                const int x = integer(child, "x", 4, -kMaxCoordinate, kMaxCoordinate);
                const int y = integer(child, "y", 4, -kMaxCoordinate, kMaxCoordinate);
                const int size = integer(child, "size", 0, 4, kMaxFontSize);
                if (keep) {
                    profilerX = area.x + x;
                    profilerY = area.y + y;
                    if (size > 0) profilerSize = size;
                }
            } else {
                auto widget = build(child, area.x, area.y, {}, false);
                if (keep) {
                    registerId(*widget, child);
                    widgets.push_back(std::move(widget));
                }
            }
        }
        checkActions(layout);
        if (!keep) frames.clear();
    }

    std::vector<std::unique_ptr<Widget>> instantiate(const Template& t, Values values,
                                                     bool registerIds) {
        std::vector<std::unique_ptr<Widget>> made;
        const pugi::xml_node& node = t.node;
        auto panel = std::make_unique<Panel>();
        panel->rect = rect(node, area.x, area.y);
        panel->color = color(node, "color", panel->color);
        panel->sourceLine = t.line;
        const int ox = panel->rect.x;
        const int oy = panel->rect.y;
        made.push_back(std::move(panel));
        for (const pugi::xml_node child : node.children()) {
            if (child.type() != pugi::node_element) continue;
            auto widget = build(child, ox, oy, values, true);
            if (registerIds) registerId(*widget, child);
            made.push_back(std::move(widget));
        }
        return made;
    }

    void registerId(Widget& widget, const pugi::xml_node& node) {
        if (widget.id.empty()) return;
        if (!ids.emplace(widget.id, &widget).second) {
            fail(node, "a second widget with id \"" + widget.id + "\"");
        }
    }

    void load(const std::filesystem::path& path) {
        file = path;
        std::ifstream in(path, std::ios::binary);
        if (!in) throw Error::inFile(path, "cannot open the UI file");
        std::ostringstream content;
        content << in.rdbuf();
        source = content.str();
        lines.emplace(source);
        const pugi::xml_parse_result parsed =
            doc.load_buffer(source.data(), source.size(), pugi::parse_default, pugi::encoding_utf8);
        if (!parsed) {
            throw Error::atLine(file, lines->lineAt(parsed.offset),
                                std::string("not well-formed XML: ") + parsed.description());
        }
        const pugi::xml_node top = doc.document_element();
        if (!top || std::string_view(top.name()) != "Ui") {
            throw Error::atLine(file, top ? lineOf(top) : 1,
                                "the root element must be <Ui>, found <" +
                                    std::string(top ? top.name() : "") + ">");
        }
        static constexpr std::array<std::string_view, 1> kUi = {"font"};
        checkAttributes(top, kUi);
        std::filesystem::path font = options.font;
        if (font.empty() && top.attribute("font")) {
            font = file.parent_path() / std::string(top.attribute("font").value());
        }
        if (font.empty()) font = std::string(kDefaultFont);
        try {
            fonts = std::make_unique<Fonts>(font);
        } catch (const Error& e) {
            if (top.attribute("font") && options.font.empty()) fail(top, e.what());
            throw;
        }
        std::vector<LayoutSize> sizes;
        std::vector<pugi::xml_node> layouts;
        for (const pugi::xml_node child : top.children()) {
            if (child.type() != pugi::node_element) continue;
            if (std::string_view(child.name()) != "Layout") {
                fail(child, "<Ui> holds <Layout width=\"W\" height=\"H\"> elements, not <" +
                                std::string(child.name()) + ">");
            }
            static constexpr std::array<std::string_view, 2> kLayout = {"width", "height"};
            checkAttributes(child, kLayout);
            const LayoutSize size{integer(child, "width", 0, 1, kMaxCoordinate, true),
                                  integer(child, "height", 0, 1, kMaxCoordinate, true)};
            for (std::size_t i = 0; i < sizes.size(); ++i) {
                if (sizes[i].width == size.width && sizes[i].height == size.height) {
                    fail(child, "a second " + std::to_string(size.width) + "x" +
                                    std::to_string(size.height) + " layout (the first is at line " +
                                    std::to_string(lineOf(layouts[i])) + ")");
                }
            }
            sizes.push_back(size);
            layouts.push_back(child);
        }
        if (layouts.empty()) fail(top, "no <Layout> in the UI file");
        const std::optional<std::size_t> chosen =
            chooseLayout(sizes, options.width, options.height);
        if (!chosen) {
            std::string known;
            for (std::size_t i = 0; i < sizes.size(); ++i) {
                known += (known.empty() ? "" : ", ") + std::to_string(sizes[i].width) + "x" +
                         std::to_string(sizes[i].height) + " (line " +
                         std::to_string(lineOf(layouts[i])) + ")";
            }
            throw Error::inFile(file, "no layout fits the " + std::to_string(options.width) + "x" +
                                          std::to_string(options.height) +
                                          " output; the layouts are " + known);
        }
        // Every layout is built, so a mistake in one for another screen shows
        // here too; only the chosen one is kept.
        for (std::size_t i = 0; i < layouts.size(); ++i) {
            const LayoutSize& s = sizes[i];
            area = {(options.width - s.width) / 2, (options.height - s.height) / 2, s.width,
                    s.height};
            if (i != *chosen) buildLayout(layouts[i], false);
        }
        const LayoutSize& s = sizes[*chosen];
        area = {(options.width - s.width) / 2, (options.height - s.height) / 2, s.width, s.height};
        buildLayout(layouts[*chosen], true);
        MARQ_LOG(Info) << file.string() << ": layout " << s.width << "x" << s.height << " (line "
                       << lineOf(layouts[*chosen]) << ") for the " << options.width << "x"
                       << options.height << " output, font " << fonts->file().string();
    }

    void finishSetup() {
        if (!fonts)
            fonts = std::make_unique<Fonts>(options.font.empty()
                                                ? std::filesystem::path(std::string(kDefaultFont))
                                                : options.font);
        sceneTexts = std::make_unique<SceneTexts>(*fonts);
        if (options.profiling) {
            const int size =
                profilerSize > 0 ? profilerSize : std::clamp(options.height / 30, 9, kMaxFontSize);
            profiler = std::make_unique<Profiler>(fonts->at(size), profilerX, profilerY,
                                                  options.profilingRefreshS);
        }
        rebuildOrder();
        focus = markedFocus(widgets);
    }

    // ---- running --------------------------------------------------------

    void rebuildOrder() {
        order.clear();
        order.push_back(sceneTexts.get());
        for (auto& w : widgets) order.push_back(w.get());
        for (auto& w : dialog) order.push_back(w.get());
        if (profiler) order.push_back(profiler.get());
    }

    void addDamage(const Rect& rect) {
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

    LayerView draw() {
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

    // ---- input ----------------------------------------------------------

    /// The widgets keys reach: an open dialog's (it is modal), else the layout's.
    const std::vector<std::unique_ptr<Widget>>& scope() const {
        return dialog.empty() ? widgets : dialog;
    }
    static bool focusable(Widget& w) { return w.visible && w.focusable(); }
    static void highlight(Widget* w, bool on) {
        if (w != nullptr) w->setFocused(on);
    }
    void focusOn(Widget* w) {
        if (w == focus) return;
        highlight(focus, false);
        focus = w;
        highlight(focus, true);
    }
    /// The first button of `list` marked focused="true" takes the focus;
    /// the others lose their mark (there is one focus).
    Widget* markedFocus(const std::vector<std::unique_ptr<Widget>>& list) const {
        Widget* marked = nullptr;
        for (const auto& w : list) {
            auto* button = dynamic_cast<Button*>(w.get());
            if (button == nullptr || !button->focused()) continue;
            if (marked == nullptr) {
                marked = button;
            } else {
                button->setFocused(false);
            }
        }
        return marked;
    }

    void moveFocus(int direction) {
        const auto& list = scope();
        const int n = static_cast<int>(list.size());
        int at = direction > 0 ? -1 : n;
        for (int i = 0; i < n; ++i) {
            if (list[static_cast<std::size_t>(i)].get() == focus) at = i;
        }
        for (int step = 1; step <= n; ++step) {
            const int i = (((at + direction * step) % n) + n) % n;
            Widget* w = list[static_cast<std::size_t>(i)].get();
            if (focusable(*w)) {
                focusOn(w);
                return;
            }
        }
    }

    /// Left and right turn the focused ring, else the first one in scope.
    Ring* ringForTurns() const {
        if (auto* ring = dynamic_cast<Ring*>(focus); ring != nullptr && ring->visible) return ring;
        for (const auto& w : scope()) {
            auto* ring = dynamic_cast<Ring*>(w.get());
            if (ring != nullptr && ring->visible) return ring;
        }
        return nullptr;
    }

    void emit(const UiEvent& event) {
        if (eventCount == events.size()) {
            ++droppedEvents;
            return;
        }
        events[eventCount++] = event;
    }

    void activate(Widget* w) {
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
                    // Checked at load; a dialog's ids are gone once an
                    // earlier action closed it.
                    const auto found = ids.find(a.target);
                    if (found == ids.end()) break;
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

    void setVisible(Widget& w, bool visible) {
        if (w.visible == visible) return;
        w.visible = visible;
        w.dirty = true;
    }

    void closeDialogByUser() {
        if (dialog.empty()) return;
        const std::string_view name = openDialogName;
        closeDialog();
        emit({UiEvent::Kind::Closed, name, {}, -1});
    }

    bool tap(int x, int y) {
        const auto& list = scope();
        for (auto it = list.rbegin(); it != list.rend(); ++it) {
            Widget* w = it->get();
            if (!focusable(*w)) continue;
            if (auto* ring = dynamic_cast<Ring*>(w)) {
                const int slot = ring->slotAt(static_cast<float>(x), static_cast<float>(y));
                if (slot < 0) continue;
                ring->rotate(slot - ring->selection());
                focusOn(ring);
                activate(ring);
                return true;
            }
            const Rect r = w->bounds();
            if (x >= r.x && x < r.right() && y >= r.y && y < r.bottom()) {
                focusOn(w);
                activate(w);
                return true;
            }
        }
        return false;
    }

    void handle(const UiInput& in) {
        switch (in.key) {
            case UiKey::Up: moveFocus(-1); return;
            case UiKey::Down: moveFocus(1); return;
            case UiKey::Left:
            case UiKey::Right: {
                const int step = in.key == UiKey::Right ? 1 : -1;
                if (Ring* ring = ringForTurns()) {
                    ring->rotate(step);
                } else {
                    moveFocus(step);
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
                focusOn(button);
                activate(button);
                return;
            }
        }
        if (in.key == UiKey::Select || in.key == UiKey::Confirm) {
            activate(focus);
        } else if (in.key == UiKey::Cancel) {
            closeDialogByUser();
        }
    }

    // ---- dialogs --------------------------------------------------------

    void openDialog(std::string_view name, Values values) {
        const auto found = templates.find(name);
        if (found == templates.end()) {
            std::string known;
            for (const auto& [n, t] : templates) known += (known.empty() ? "" : ", ") + n;
            throw Error(
                "ui: no dialog template \"" + std::string(name) + "\" in the chosen layout" +
                (known.empty() ? std::string(" (it has none)") : " (it has " + known + ")"));
        }
        const Template& t = found->second;
        const std::string where = file.string() + ":" + std::to_string(t.line);
        for (const std::string& p : t.placeholders) {
            const bool given = std::any_of(values.begin(), values.end(),
                                           [&](const auto& v) { return v.first == p; });
            if (!given) {
                throw Error(where + ": dialog \"" + std::string(name) + "\" needs a value for {" +
                            p + "}");
            }
        }
        for (const auto& [key, value] : values) {
            if (std::find(t.placeholders.begin(), t.placeholders.end(), key) ==
                t.placeholders.end()) {
                throw Error(where + ": dialog \"" + std::string(name) + "\" has no placeholder {" +
                            std::string(key) + "}");
            }
        }
        closeDialog();
        dialog = instantiate(t, values, true);
        openDialogName = found->first;
        rebuildOrder();
        // The layout's focus waits under the dialog and comes back at close.
        layoutFocus = focus;
        highlight(focus, false);
        focus = markedFocus(dialog);
    }

    void closeDialog() {
        if (dialog.empty()) return;
        for (auto& w : dialog) {
            addDamage(w->drawn);
            if (!w->id.empty()) ids.erase(w->id);
        }
        dialog.clear();
        openDialogName = {};
        rebuildOrder();
        focus = layoutFocus;
        layoutFocus = nullptr;
        highlight(focus, true);
    }

    Widget& find(std::string_view id, std::string_view wanted) const {
        const auto found = ids.find(id);
        if (found == ids.end()) {
            throw Error("ui: no widget with id \"" + std::string(id) + "\"" +
                        (file.empty() ? "" : " in " + file.string()));
        }
        if (!wanted.empty() && found->second->kind() != wanted) {
            throw Error("ui: widget \"" + std::string(id) + "\" is a " +
                        std::string(found->second->kind()) + ", not a " + std::string(wanted));
        }
        return *found->second;
    }

    ScreenOptions options;
    std::filesystem::path file;
    std::string source;
    std::optional<LineTable> lines;
    pugi::xml_document doc;
    std::unique_ptr<Fonts> fonts;
    std::map<std::string, std::shared_ptr<const Image>> images;
    Layer layer;
    Rect area;
    std::vector<std::unique_ptr<Widget>> widgets;
    std::vector<std::unique_ptr<Widget>> dialog;
    std::vector<MarkerFrame*> frames;
    std::unique_ptr<Profiler> profiler;
    int profilerX = 4, profilerY = 4, profilerSize = 0;
    std::unique_ptr<SceneTexts> sceneTexts;
    std::map<std::string, Widget*, std::less<>> ids;
    std::map<std::string, Template, std::less<>> templates;
    std::vector<Widget*> order;
    std::array<Rect, kMaxDamage> damage{};
    std::size_t damageCount = 0;
    Widget* focus = nullptr;        ///< a Button or Ring of the scope
    Widget* layoutFocus = nullptr;  ///< the layout's, while a dialog is open
    std::string_view openDialogName;
    std::array<UiEvent, Screen::kMaxEvents> events{};
    std::size_t eventCount = 0;
    std::size_t droppedEvents = 0;
};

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

Rect Screen::layoutArea() const { return impl_->area; }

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
        s.focusOn(&w);
    } else if (s.focus == &w) {
        s.focusOn(nullptr);
    }
}

std::string_view Screen::focusedId() const {
    return impl_->focus != nullptr ? impl_->focus->fileId : std::string_view();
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
    for (MarkerFrame* frame : impl_->frames) frame->update(detections);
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
