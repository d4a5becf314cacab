#pragma once
/// \file
/// The graphics room's one XML attribute reader, shared by the scene file
/// reader (scene/scene_file.cpp) and the UI file reader
/// (widgets/ui_file.cpp). It owns the parsed document and its line table, so
/// every failure is marq::Error "FILE:LINE: reason" at the element that
/// caused it, and it reads attribute values against what an element allows:
/// the attribute names, integers and numbers in a range, colours and names
/// from a list. Private to gfx. Not thread-safe; reading allocates (it runs
/// at load, never per frame).

#include <cstddef>
#include <filesystem>
#include <pugixml.hpp>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "marq/gfx/canvas.h"
#include "xml/line_table.h"
#include "xml/scalar.h"

namespace marq::gfx::xml {

/// "a, b, c".
std::string joinNames(std::span<const std::string_view> names);

class Reader {
public:
    /// Parses `text` (pugixml keeps its own copy). Throws marq::Error
    /// "FILE:LINE: not well-formed XML: ..." at the first mistake.
    Reader(std::string_view text, std::filesystem::path file);
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;

    const std::filesystem::path& file() const { return file_; }
    /// The root element; null for a document without one.
    pugi::xml_node root() const { return doc_.document_element(); }

    /// 1-based line of an element (or of a byte offset of the text).
    int lineOf(const pugi::xml_node& node) const;
    int lineAt(std::ptrdiff_t offset) const { return lines_.lineAt(offset); }
    [[noreturn]] void fail(const pugi::xml_node& node, const std::string& what) const;
    [[noreturn]] void failAt(std::ptrdiff_t offset, const std::string& what) const;

    /// Fails at the first attribute of `node` not in `known`:
    /// `<Label> has no attribute "colour" (known: id, x, ...)`.
    void checkAttributes(const pugi::xml_node& node, std::span<const std::string_view> known) const;

    /// An integer in [min, max]; `fallback` when absent, unless `required`.
    int integer(const pugi::xml_node& node, const char* name, int fallback, int min, int max,
                bool required = false) const;
    /// A number in [min, max]; `fallback` when absent.
    double number(const pugi::xml_node& node, const char* name, double fallback, double min,
                  double max) const;
    /// A colour #rrggbb or #rrggbbaa (alpha last, as CSS writes it);
    /// `fallback` when absent.
    Argb32 color(const pugi::xml_node& node, const char* name, Argb32 fallback) const;

    /// One of `names` (value i of `names[i]`): `fallback` when absent.
    template <typename T, std::size_t N>
    T choice(const pugi::xml_node& node, const char* name, T fallback,
             const std::pair<std::string_view, T> (&names)[N]) const {
        const pugi::xml_attribute a = node.attribute(name);
        if (!a) return fallback;
        const std::string_view text = a.value();
        for (const auto& [word, value] : names) {
            if (word == text) return value;
        }
        std::string expected;
        for (std::size_t i = 0; i < N; ++i) {
            expected += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i].first);
        }
        fail(node, std::string(name) + "=\"" + std::string(text) + "\": expected " + expected);
    }

private:
    std::filesystem::path file_;
    LineTable lines_;
    pugi::xml_document doc_;
};

}  // namespace marq::gfx::xml
