#include "xml/reader.h"

#include <algorithm>
#include <cstdint>

#include "marq/base/error.h"

namespace marq::gfx::xml {

std::string joinNames(std::span<const std::string_view> names) {
    std::string out;
    for (const std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
    return out;
}

Reader::Reader(std::string_view text, std::filesystem::path file)
    : file_(std::move(file)), lines_(text) {
    const pugi::xml_parse_result parsed =
        doc_.load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!parsed) failAt(parsed.offset, std::string("not well-formed XML: ") + parsed.description());
}

int Reader::lineOf(const pugi::xml_node& node) const { return lines_.lineAt(node.offset_debug()); }

void Reader::fail(const pugi::xml_node& node, const std::string& what) const {
    failAt(node.offset_debug(), what);
}

void Reader::failAt(std::ptrdiff_t offset, const std::string& what) const {
    throw Error::atLine(file_, lines_.lineAt(offset), what);
}

void Reader::checkAttributes(const pugi::xml_node& node,
                             std::span<const std::string_view> known) const {
    for (const pugi::xml_attribute a : node.attributes()) {
        if (std::find(known.begin(), known.end(), std::string_view(a.name())) == known.end()) {
            fail(node, "<" + std::string(node.name()) + "> has no attribute \"" + a.name() +
                           "\" (known: " + joinNames(known) + ")");
        }
    }
}

int Reader::integer(const pugi::xml_node& node, const char* name, int fallback, int min, int max,
                    bool required) const {
    const pugi::xml_attribute a = node.attribute(name);
    if (!a) {
        if (required) fail(node, "<" + std::string(node.name()) + "> needs " + name + "=\"...\"");
        return fallback;
    }
    const std::string_view text = a.value();
    const std::optional<int> value = parseScalar<int>(text);
    if (!value || *value < min || *value > max) {
        fail(node, std::string(name) + "=\"" + std::string(text) + "\": expected an integer " +
                       std::to_string(min) + ".." + std::to_string(max));
    }
    return *value;
}

double Reader::number(const pugi::xml_node& node, const char* name, double fallback, double min,
                      double max) const {
    const pugi::xml_attribute a = node.attribute(name);
    if (!a) return fallback;
    const std::string_view text = a.value();
    const std::optional<double> value = parseScalar<double>(text);
    // Written as !(in range) so that a NaN fails too.
    if (!value || !(*value >= min) || !(*value <= max)) {
        fail(node, std::string(name) + "=\"" + std::string(text) + "\": expected a number " +
                       std::to_string(min) + ".." + std::to_string(max));
    }
    return *value;
}

Argb32 Reader::color(const pugi::xml_node& node, const char* name, Argb32 fallback) const {
    const pugi::xml_attribute a = node.attribute(name);
    if (!a) return fallback;
    const std::string_view text = a.value();
    const bool shape = (text.size() == 7 || text.size() == 9) && text[0] == '#';
    std::uint32_t value = 0;
    const auto result = shape
                            ? std::from_chars(text.data() + 1, text.data() + text.size(), value, 16)
                            : std::from_chars_result{text.data(), std::errc::invalid_argument};
    if (!shape || result.ec != std::errc() || result.ptr != text.data() + text.size()) {
        fail(node, std::string(name) + "=\"" + std::string(text) +
                       "\": expected a colour #rrggbb or #rrggbbaa");
    }
    // #rrggbbaa: alpha last, as CSS writes it.
    return text.size() == 7 ? (0xFF000000U | value) : ((value >> 8) | (value << 24));
}

}  // namespace marq::gfx::xml
