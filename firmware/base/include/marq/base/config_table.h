#pragma once
/// \file
/// Declarative configuration sections: one table per YAML section lists each
/// key with the member it fills, its type, range, unit and a line of
/// documentation (PX4's module.yaml, kept in C++ beside the struct). The
/// same table
///   - reads the section (Section::read), in table order, so a key may
///     depend on one above it (source.type before the camera keys);
///   - rejects unknown keys with "did you mean ...?" and the key's line;
///   - checks ranges, enum names and keys that need another key's value,
///     with messages that carry the range, the unit and the allowed names;
///   - writes the reference tables of docs/config.md (Section::markdown).
///
/// Errors are marq::Error "FILE:LINE: ..." (YamlReader). Tables are built
/// once (function-local statics in the rooms) and are immutable afterwards:
/// reading from several threads at once is safe. Reading allocates; it runs
/// at start, never per frame. Header-only templates over yaml-cpp: a room
/// that defines a table links yaml-cpp itself; config_table.cpp has the
/// parts that do not depend on the struct.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "marq/base/error.h"
#include "marq/base/spelling.h"
#include "marq/base/yaml_reader.h"

namespace marq::config {

/// A closed or open interval of numbers. Integers use the same type: the
/// bounds of every marq key are exact in a double.
struct Range {
    std::optional<double> min, max;
    bool minExclusive = false;
    bool maxExclusive = false;

    static Range any() { return {}; }
    static Range between(double low, double high) { return {low, high, false, false}; }
    static Range positive() { return {0.0, std::nullopt, true, false}; }
    static Range atLeast(double low) { return {low, std::nullopt, false, false}; }
    /// (low, high]: for factors and rates where 0 means nothing.
    static Range aboveUpTo(double low, double high) { return {low, high, true, false}; }

    bool contains(double value) const;
    bool unbounded() const { return !min && !max; }
    /// "2..32", "positive", "1 or more", "in (0, 1]"; empty when unbounded.
    std::string text() const;
};

/// Shortest text that reads back as `value` ("0.001", "2.5", "30").
std::string formatNumber(double value);

/// "a, b, c".
std::string joinNames(const std::vector<std::string>& names);

/// One key being read: where it is, what it is called, and the section
/// mapping around it (for keys that read a sibling above them).
struct Field {
    const YamlReader& reader;
    YAML::Node node;     ///< the value
    std::string name;    ///< dotted, as errors print it: "source.width"
    YAML::Node section;  ///< the mapping holding the key
    [[noreturn]] void fail(const std::string& message) const { reader.fail(node, message); }
};

/// Errors of a room's own parsers (parsePixelFormat, parseLogLevel...) get
/// the value's file and line; ones that have them already pass unchanged.
[[noreturn]] void rethrowAt(const Field& field, const Error& error);

/// A key that is only meaningful when another has a certain value.
template <typename S>
struct Condition {
    std::function<bool(const S&)> holds;
    std::string needs;  ///< "source.type: v4l2 or libcamera"
};

template <typename S>
class Section;

/// One row of a table. Built with Keys<S>; the functions are type-erased so
/// that one table holds keys of every type.
template <typename S>
struct Key {
    std::string name;
    std::string type;  ///< "integer", "number", "true or false", "one of a, b"...
    Range range;
    std::string rangeText;  ///< overrides range.text() (e.g. "0, 90, 180 or 270")
    std::string unit;
    std::string doc;
    std::function<void(const Field&, S&)> read;
    /// The value of a default-constructed S, for the docs; null: no default shown.
    std::function<std::string(const S&)> defaultText;
    std::optional<Condition<S>> condition;
    /// Checks a value set in code (not read from a file) against the range;
    /// null for keys without one.
    std::function<void(const S&, const std::string& dotted)> check;
    /// The nested section's docs (tracker.pose_filter); null for plain keys.
    std::function<std::string(const std::string& where)> nestedMarkdown;

    /// Only meaningful with `condition`; elsewhere an error naming it.
    Key onlyWhen(Condition<S> c) && {
        condition = std::move(c);
        return std::move(*this);
    }
    std::string describeValue() const;
};

/// A named mapping of keys. `before` runs when the section is present (before
/// its keys), `after` once its keys are read (checks across keys).
template <typename S>
class Section {
public:
    using Hook = std::function<void(const YamlReader&, const YAML::Node&, S&)>;

    Section(std::string name, std::string doc, std::vector<Key<S>> keys, Hook before = {},
            Hook after = {})
        : name_(std::move(name)),
          doc_(std::move(doc)),
          keys_(std::move(keys)),
          before_(std::move(before)),
          after_(std::move(after)) {}

    const std::string& name() const { return name_; }
    const std::vector<Key<S>>& keys() const { return keys_; }

    /// Reads `node` (a mapping) into `out`; keys not in the file keep their
    /// value. `where` is the dotted name errors use (default: the section's).
    void read(const YamlReader& reader, const YAML::Node& node, S& out,
              const std::string& where = {}) const {
        const std::string at = where.empty() ? name_ : where;
        checkKeys(reader, node, at);
        if (before_) before_(reader, node, out);
        for (const Key<S>& key : keys_) {
            const YAML::Node value = node[key.name];
            if (!value) continue;
            const std::string dotted = at.empty() ? key.name : at + "." + key.name;
            if (key.condition && !key.condition->holds(out))
                reader.fail(value, dotted + " needs " + key.condition->needs);
            const Field field{reader, value, dotted, node};
            try {
                key.read(field, out);
            } catch (const Error& e) {
                rethrowAt(field, e);
            }
        }
        if (after_) after_(reader, node, out);
    }

    /// Checks a struct filled in code against the table's ranges, so a room
    /// that takes the struct directly (track::createTracker) enforces the
    /// same ranges as the file; throws marq::Error "tracker.threads must be
    /// 1..64, got 0" without a line.
    void check(const S& settings, const std::string& where = {}) const {
        const std::string at = where.empty() ? name_ : where;
        for (const Key<S>& key : keys_)
            if (key.check) key.check(settings, at.empty() ? key.name : at + "." + key.name);
    }

    /// The reference of this section (and its nested ones) as Markdown:
    /// a heading, the doc line and one table row per key.
    std::string markdown(const std::string& where = {}) const {
        const std::string at = where.empty() ? name_ : where;
        const S defaults{};
        std::ostringstream out;
        out << "### " << (at.empty() ? "Top level" : "`" + at + "`") << "\n\n" << doc_ << "\n\n";
        out << "| key | value | default | meaning |\n|---|---|---|---|\n";
        std::string nested;
        for (const Key<S>& key : keys_) {
            std::string meaning = key.doc;
            if (key.condition) meaning += " Needs " + key.condition->needs + ".";
            out << "| `" << key.name << "` | " << escape(key.describeValue()) << " | "
                << (key.defaultText ? "`" + key.defaultText(defaults) + "`" : "") << " | "
                << escape(meaning) << " |\n";
            if (key.nestedMarkdown)
                nested += "\n" + key.nestedMarkdown(at.empty() ? key.name : at + "." + key.name);
        }
        return out.str() + nested;
    }

private:
    void checkKeys(const YamlReader& reader, const YAML::Node& node, const std::string& at) const {
        const std::string where = at.empty() ? "the configuration" : at;
        if (!node.IsMap()) reader.fail(node, "'" + where + "' must be a mapping");
        std::vector<std::string> known;
        known.reserve(keys_.size());
        for (const Key<S>& key : keys_) known.push_back(key.name);
        std::vector<std::string> seen;
        for (const auto& entry : node) {
            const std::string key = reader.key(entry.first, where);
            if (std::find(seen.begin(), seen.end(), key) != seen.end())
                reader.fail(entry.first, "'" + key + "' appears twice in " + where);
            seen.push_back(key);
            if (std::find(known.begin(), known.end(), key) != known.end()) continue;
            const std::string suggestion = closestSpelling(key, known).value_or("");
            reader.fail(entry.first,
                        "unknown key '" + key + "' in " + where +
                            (suggestion.empty() ? "" : ", did you mean '" + suggestion + "'?") +
                            " (known: " + joinNames(known) + ")");
        }
    }
    static std::string escape(const std::string& text) {
        std::string out;
        for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
        return out;
    }

    std::string name_;
    std::string doc_;
    std::vector<Key<S>> keys_;
    Hook before_, after_;
};

template <typename S>
std::string Key<S>::describeValue() const {
    std::string text = type;
    const std::string r = rangeText.empty() ? range.text() : rangeText;
    if (!r.empty()) text += " " + r;
    if (!unit.empty()) text += ", " + unit;
    return text;
}

namespace detail {

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {
    using type = T;
};

/// The value type a member reference yields, without optional<>.
template <typename T>
using ValueOf =
    typename std::conditional_t<IsOptional<T>::value, IsOptional<T>, std::type_identity<T>>::type;

template <typename S, typename Ref>
using MemberType = std::remove_cvref_t<std::invoke_result_t<Ref, S&>>;

}  // namespace detail

/// A member inside a member: nested(&SourceConfig::camera, &CameraConfig::width).
template <typename Outer, typename Inner>
struct Nested {
    Outer outer;
    Inner inner;
    template <typename S>
    decltype(auto) operator()(S& s) const {
        return std::invoke(inner, std::invoke(outer, s));
    }
};
template <typename Outer, typename Inner>
Nested<Outer, Inner> nested(Outer outer, Inner inner) {
    return {outer, inner};
}

/// The struct itself, for a section stored in the same struct as its parent.
struct Self {
    template <typename S>
    S& operator()(S& s) const {
        return s;
    }
};

/// An allowed name of an enumerated key and the value it stands for.
template <typename T>
struct Choice {
    std::string name;
    T value;
};

template <typename T>
std::vector<std::string> choiceNames(const std::vector<Choice<T>>& choices) {
    std::vector<std::string> names;
    names.reserve(choices.size());
    for (const auto& c : choices) names.push_back(c.name);
    return names;
}

/// Value of an enumerated key; an unknown name is an error listing the
/// allowed ones (and the closest one, if it looks like a typo).
template <typename T>
T parseChoice(const Field& field, const std::vector<Choice<T>>& choices) {
    const auto text = field.reader.scalar<std::string>(field.node, field.name, "a name");
    for (const auto& c : choices)
        if (c.name == text) return c.value;
    const std::vector<std::string> names = choiceNames(choices);
    const std::string suggestion = closestSpelling(text, names).value_or("");
    field.fail(field.name + " '" + text + "' is not known" +
               (suggestion.empty() ? "" : ", did you mean '" + suggestion + "'?") +
               " (known: " + joinNames(names) + ")");
}

template <typename T>
std::string choiceName(const std::vector<Choice<T>>& choices, const T& value) {
    for (const auto& c : choices)
        if (c.value == value) return c.name;
    return "?";
}

/// Builders of the rows of a table over S. `ref` is a member pointer, a
/// nested(...) or any callable returning a reference into S.
template <typename S>
struct Keys {
    template <typename Ref>
    static Key<S> integer(const std::string& name, Ref ref, Range range, const std::string& unit,
                          const std::string& doc) {
        using M = detail::MemberType<S, Ref>;
        using T = detail::ValueOf<M>;
        static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
        Key<S> key = make(name, "integer", range, {}, unit, doc);
        key.read = [ref, range, unit = key.unit](const Field& f, S& s) {
            const auto value = f.reader.scalar<T>(f.node, f.name, expected("an integer", unit));
            checkRange(f, static_cast<double>(value), range, unit);
            std::invoke(ref, s) = value;
        };
        key.defaultText = [ref](const S& s) { return valueText(std::invoke(ref, s)); };
        key.check = rangeCheck(ref, range, key.unit);
        return key;
    }

    template <typename Ref>
    static Key<S> number(const std::string& name, Ref ref, Range range, const std::string& unit,
                         const std::string& doc) {
        using M = detail::MemberType<S, Ref>;
        using T = detail::ValueOf<M>;
        static_assert(std::is_floating_point_v<T>);
        Key<S> key = make(name, "number", range, {}, unit, doc);
        key.read = [ref, range, unit = key.unit](const Field& f, S& s) {
            const auto value = f.reader.scalar<double>(f.node, f.name, expected("a number", unit));
            checkRange(f, value, range, unit);
            std::invoke(ref, s) = static_cast<T>(value);
        };
        key.defaultText = [ref](const S& s) { return valueText(std::invoke(ref, s)); };
        key.check = rangeCheck(ref, range, key.unit);
        return key;
    }

    template <typename Ref>
    static Key<S> boolean(const std::string& name, Ref ref, const std::string& doc) {
        Key<S> key = make(name, "true or false", {}, {}, {}, doc);
        key.read = [ref](const Field& f, S& s) {
            std::invoke(ref, s) = f.reader.scalar<bool>(f.node, f.name, "true or false");
        };
        key.defaultText = [ref](const S& s) { return std::invoke(ref, s) ? "true" : "false"; };
        return key;
    }

    /// A string; `problem` (optional) returns why a value is refused, or
    /// empty when it is fine.
    template <typename Ref>
    static Key<S> text(const std::string& name, Ref ref, const std::string& doc,
                       std::function<std::string(const std::string&)> problem = {}) {
        Key<S> key = make(name, "string", {}, {}, {}, doc);
        key.read = [ref, problem = std::move(problem)](const Field& f, S& s) {
            auto value = f.reader.scalar<std::string>(f.node, f.name, "a string");
            if (problem) {
                const std::string why = problem(value);
                if (!why.empty()) f.fail(f.name + " " + why);
            }
            std::invoke(ref, s) = std::move(value);
        };
        key.defaultText = [ref](const S& s) {
            const auto& value = std::invoke(ref, s);
            return value.empty() ? std::string("none") : std::string(value);
        };
        return key;
    }

    /// A file or directory; relative to the configuration file's directory.
    template <typename Ref>
    static Key<S> path(const std::string& name, Ref ref, const std::string& doc) {
        Key<S> key = make(name, "path", {}, {}, {}, doc);
        key.read = [ref](const Field& f, S& s) {
            using M = detail::MemberType<S, Ref>;
            const std::filesystem::path p = f.reader.path(f.node, f.name);
            if constexpr (std::is_same_v<M, std::string>)
                std::invoke(ref, s) = p.string();
            else
                std::invoke(ref, s) = p;
        };
        key.defaultText = [ref](const S& s) { return pathText(std::invoke(ref, s)); };
        return key;
    }

    /// One of `choices`, by name.
    template <typename Ref, typename T = detail::MemberType<S, Ref>>
    static Key<S> choice(const std::string& name, Ref ref, std::vector<Choice<T>> choices,
                         const std::string& doc) {
        Key<S> key = make(name, "one of " + joinNames(choiceNames(choices)), {}, {}, {}, doc);
        key.read = [ref, choices](const Field& f, S& s) {
            std::invoke(ref, s) = parseChoice(f, choices);
        };
        key.defaultText = [ref, choices](const S& s) {
            return choiceName(choices, std::invoke(ref, s));
        };
        return key;
    }

    /// A list whose items `parseItem` reads (it may throw marq::Error, which
    /// gets the item's line); `itemText` prints the default list (optional).
    template <typename Ref, typename Item = typename detail::MemberType<S, Ref>::value_type>
    static Key<S> list(
        const std::string& name, Ref ref, std::string itemType,
        std::function<std::type_identity_t<Item>(const Field&)> parseItem, const std::string& doc,
        std::function<std::string(const std::type_identity_t<Item>&)> itemText = {}) {
        Key<S> key = make(name, "list of " + itemType, {}, {}, {}, doc);
        key.read = [ref, parseItem, itemType = std::move(itemType)](const Field& f, S& s) {
            if (!f.node.IsSequence()) f.fail(f.name + " must be a list of " + itemType);
            std::vector<Item> items;
            for (const auto& entry : f.node) {
                // The entry is a node and a (key, value) pair; a list item is the node.
                const Field item{f.reader, static_cast<const YAML::Node&>(entry), f.name,
                                 f.section};
                try {
                    items.push_back(parseItem(item));
                } catch (const Error& e) {
                    rethrowAt(item, e);
                }
            }
            std::invoke(ref, s) = std::move(items);
        };
        if (itemText) {
            key.defaultText = [ref, itemText](const S& s) {
                std::vector<std::string> names;
                const auto& items = std::invoke(ref, s);
                names.reserve(items.size());
                for (const auto& item : items) names.push_back(itemText(item));
                return names.empty() ? std::string("[]") : "[" + joinNames(names) + "]";
            };
        }
        return key;
    }

    /// A key whose reading is particular (a value split over two members, a
    /// file loaded as it is read); `type`, `rangeText` and `unit` are for the
    /// docs and the reader's messages.
    static Key<S> custom(const std::string& name, const std::string& type,
                         const std::string& rangeText, const std::string& unit,
                         const std::string& doc, std::function<void(const Field&, S&)> read,
                         std::function<std::string(const S&)> defaultText = {}) {
        Key<S> key = make(name, type, {}, rangeText, unit, doc);
        key.read = std::move(read);
        key.defaultText = std::move(defaultText);
        return key;
    }

    /// A nested mapping read by its own table (tracker.pose_filter).
    template <typename Ref, typename T = detail::MemberType<S, Ref>>
    static Key<S> section(const std::string& name, Ref ref, const Section<T>& table) {
        Key<S> key = make(name, "mapping", {}, {}, {}, "See below.");
        key.read = [ref, &table](const Field& f, S& s) {
            table.read(f.reader, f.node, std::invoke(ref, s), f.name);
        };
        key.nestedMarkdown = [&table](const std::string& where) { return table.markdown(where); };
        key.check = [ref, &table](const S& s, const std::string& dotted) {
            table.check(std::invoke(ref, s), dotted);
        };
        return key;
    }

    static Key<S> make(const std::string& name, const std::string& type, Range range,
                       const std::string& rangeText, const std::string& unit,
                       const std::string& doc) {
        Key<S> key;
        key.name = name;
        key.type = type;
        key.range = range;
        key.rangeText = rangeText;
        key.unit = unit;
        key.doc = doc;
        return key;
    }

    /// "an integer (pixels)".
    static std::string expected(const std::string& what, const std::string& unit) {
        return unit.empty() ? what : what + " (" + unit + ")";
    }

    static void checkRange(const Field& f, double value, const Range& range,
                           const std::string& unit) {
        if (range.contains(value)) return;
        f.fail(f.name + " must be " + range.text() + unitText(unit) + ", got " + f.node.Scalar());
    }

private:
    static std::string unitText(const std::string& unit) {
        return unit.empty() ? std::string() : " (" + unit + ")";
    }

    template <typename Ref>
    static std::function<void(const S&, const std::string&)> rangeCheck(Ref ref, Range range,
                                                                        const std::string& unit) {
        if (range.unbounded()) return {};
        return [ref, range, unit](const S& s, const std::string& dotted) {
            const auto& value = std::invoke(ref, s);
            double number = 0;
            if constexpr (detail::IsOptional<std::remove_cvref_t<decltype(value)>>::value) {
                if (!value) return;
                number = static_cast<double>(*value);
            } else {
                number = static_cast<double>(value);
            }
            if (!range.contains(number))
                throw Error(dotted + " must be " + range.text() + unitText(unit) + ", got " +
                            formatNumber(number));
        };
    }

    template <typename T>
    static std::string valueText(const T& value) {
        if constexpr (detail::IsOptional<T>::value) {
            return value ? valueText(*value) : std::string("none");
        } else {
            return formatNumber(static_cast<double>(value));
        }
    }
    template <typename T>
    static std::string pathText(const T& value) {
        if constexpr (detail::IsOptional<T>::value) {
            return value ? pathText(*value) : std::string("none");
        } else {
            const std::string s = std::filesystem::path(value).string();
            return s.empty() ? std::string("none") : s;
        }
    }
};

}  // namespace marq::config
